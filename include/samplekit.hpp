// samplekit for C++17: RAII types over the C ABI of samplekit.h, errors as exceptions.
//
//     samplekit::Sampler sampler("zsobol", 1920, 1080, 64, /*seed=*/1);
//     samplekit::Cursor s(sampler);                // one per thread; the sampler is shared
//     s.start_pixel_sample(x, y, i);               // dimension 2 next
//     auto [fx, fy] = s.get_pixel_2d();            // where in the pixel
//     auto [u, v] = s.get_2d();                    // dimensions 2 and 3 ...
//
// Every failure of the C ABI throws samplekit::Error (a std::runtime_error with the library's
// message, which names the value and what is allowed, and the status code).
#ifndef SAMPLEKIT_HPP
#define SAMPLEKIT_HPP

#include "samplekit.h"

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace samplekit {

/// A failed call: the C status and the library's message.
class Error : public std::runtime_error {
public:
    Error(SkStatus status, const std::string& message)
        : std::runtime_error(message), status_(status) {}
    SkStatus status() const noexcept { return status_; }

private:
    SkStatus status_;
};

/// Options by name, as text ("scramble" -> "owen", "radius" -> "2").
using Options = std::map<std::string, std::string>;

namespace detail {
inline void check(SkStatus status) {
    if (status != SK_STATUS_OK) {
        throw Error(status, samplekit_last_error());
    }
}

/// The options as the two parallel arrays of C strings the C ABI takes.
struct OptionArrays {
    std::vector<const char*> keys, values;
    explicit OptionArrays(const Options& options) {
        for (const auto& kv : options) {
            keys.push_back(kv.first.c_str());
            values.push_back(kv.second.c_str());
        }
    }
};

template <class T, void (*Free)(T*)>
struct Deleter {
    void operator()(T* p) const noexcept { Free(p); }
};
}  // namespace detail

/// A sampler of the registry for an image size, spp and seed: immutable, cheap to copy (copies
/// share one object), safe to share between threads.
class Sampler {
public:
    /// Sampler `name` (see samplers()) for a `width` x `height` image with `spp` samples per
    /// pixel, rounded up to a power of two where the sampler needs one unless `round_spp` is
    /// false (then such an spp throws).
    Sampler(const std::string& name, uint32_t width, uint32_t height, uint32_t spp,
            uint64_t seed = 0, const Options& options = {}, bool round_spp = true)
        : resolution_{width, height} {
        detail::OptionArrays o(options);
        SkSampler* raw = nullptr;
        detail::check(samplekit_sampler_new(name.c_str(), width, height, spp, seed,
                                            o.keys.data(), o.values.data(), o.keys.size(),
                                            round_spp ? 1 : 0, &raw));
        handle_.reset(raw, detail::Deleter<SkSampler, samplekit_sampler_free>());
        detail::check(samplekit_sampler_spp(raw, &spp_));
    }

    /// Samples per pixel in use.
    uint32_t samples_per_pixel() const noexcept { return spp_; }
    /// The image's width and height.
    std::array<uint32_t, 2> resolution() const noexcept { return resolution_; }

    /// Every sample of the `width` x `height` pixels from (x0, y0), `dims` values each, into
    /// `out` (resized): out[((y - y0) * width + x - x0) * spp * dims + sample * dims + dim].
    void fill(uint32_t x0, uint32_t y0, uint32_t width, uint32_t height, uint32_t dims,
              std::vector<float>& out) const {
        out.resize(size_t(width) * height * spp_ * dims);
        detail::check(samplekit_fill(handle_.get(), x0, y0, width, height, dims, out.data(),
                                     out.size()));
    }

    const SkSampler* get() const noexcept { return handle_.get(); }

private:
    std::shared_ptr<SkSampler> handle_;
    std::array<uint32_t, 2> resolution_;
    uint32_t spp_ = 0;
};

/// A position in a sampler's samples, pbrt's Sampler interface: one per thread (movable, not
/// copyable).
class Cursor {
public:
    explicit Cursor(const Sampler& sampler) {
        SkCursor* raw = nullptr;
        detail::check(samplekit_cursor_new(sampler.get(), &raw));
        handle_.reset(raw);
    }

    /// Starts sample `index` of pixel (x, y); get_1d/get_2d continue at `dimension` (>= 2).
    void start_pixel_sample(uint32_t x, uint32_t y, uint32_t index, uint32_t dimension = 2) {
        detail::check(samplekit_start_pixel_sample(handle_.get(), x, y, index, dimension));
    }
    /// The next dimension, in [0, 1).
    float get_1d() {
        float v = 0;
        detail::check(samplekit_get_1d(handle_.get(), &v));
        return v;
    }
    /// The next two dimensions, in [0, 1)^2.
    std::array<float, 2> get_2d() {
        std::array<float, 2> v{};
        detail::check(samplekit_get_2d(handle_.get(), v.data()));
        return v;
    }
    /// The film position inside the pixel (dimensions 0 and 1); consumes no dimension.
    std::array<float, 2> get_pixel_2d() {
        std::array<float, 2> v{};
        detail::check(samplekit_get_pixel_2d(handle_.get(), v.data()));
        return v;
    }
    /// The next `count` dimensions into `out[0..count)`: get_2d pairs, then get_1d if odd.
    void get_nd(float* out, size_t count) {
        detail::check(samplekit_get_nd(handle_.get(), count, out, count));
    }

private:
    std::unique_ptr<SkCursor, detail::Deleter<SkCursor, samplekit_cursor_free>> handle_;
};

/// A filter's importance sample: offset from the pixel centre and weight f/p.
using FilterSample = SkFilterSample;

/// A reconstruction filter of the registry (box, triangle, gaussian, mitchell, lanczos, ...):
/// immutable, cheap to copy, safe to share between threads.
class Filter {
public:
    explicit Filter(const std::string& name, const Options& options = {}) {
        detail::OptionArrays o(options);
        SkFilter* raw = nullptr;
        detail::check(samplekit_filter_new(name.c_str(), o.keys.data(), o.values.data(),
                                           o.keys.size(), &raw));
        handle_.reset(raw, detail::Deleter<SkFilter, samplekit_filter_free>());
    }
    double radius() const { return value(samplekit_filter_radius); }
    double integral() const { return value(samplekit_filter_integral); }
    double evaluate(double x, double y) const {
        double v = 0;
        detail::check(samplekit_filter_evaluate(handle_.get(), x, y, &v));
        return v;
    }
    /// pbrt's Filter::Sample: u in [0, 1)^2.
    FilterSample sample(double u0, double u1) const {
        FilterSample s{};
        detail::check(samplekit_filter_sample(handle_.get(), u0, u1, &s));
        return s;
    }

private:
    double value(SkStatus (*f)(const SkFilter*, double*)) const {
        double v = 0;
        detail::check(f(handle_.get(), &v));
        return v;
    }
    std::shared_ptr<SkFilter> handle_;
};

/// `n` points (at most n for poisson) of pattern `name` in `d` dimensions, row-major.
inline std::vector<double> generate(const std::string& name, uint64_t n, uint32_t d,
                                    uint64_t seed = 0, const Options& options = {}) {
    detail::OptionArrays o(options);
    std::vector<double> out(size_t(n) * d);
    double none = 0;  // a buffer for n·d = 0, which the library refuses with its message
    uint64_t count = 0;
    detail::check(samplekit_generate(name.c_str(), n, d, seed, o.keys.data(), o.values.data(),
                                     o.keys.size(), out.empty() ? &none : out.data(),
                                     out.size(), &count));
    out.resize(size_t(count) * d);
    return out;
}

/// The shipped reference of the path-traced Cornell box: linear RGB, row-major, interleaved;
/// its size into `width` and `height`.
inline std::vector<float> cornell_reference(uint32_t& width, uint32_t& height) {
    std::vector<float> out(64 * 64 * 3);
    detail::check(samplekit_cornell_reference(out.data(), out.size(), &width, &height));
    out.resize(size_t(width) * height * 3);
    return out;
}

/// The names of the registry's samplers.
inline std::vector<std::string> samplers() {
    std::vector<std::string> names;
    for (size_t i = 0; i < samplekit_sampler_count(); ++i) {
        names.emplace_back(samplekit_sampler_name(i));
    }
    return names;
}

/// The names of the registry's filters.
inline std::vector<std::string> filters() {
    std::vector<std::string> names;
    for (size_t i = 0; i < samplekit_filter_count(); ++i) {
        names.emplace_back(samplekit_filter_name(i));
    }
    return names;
}

}  // namespace samplekit

#endif  // SAMPLEKIT_HPP
