// A C++ client of samplekit.hpp, run by tests/python/test_c_abi.py.
//
//   samples SAMPLER WIDTH HEIGHT SPP DIMS SEED THREADS [KEY=VALUE ...]
//     every sample of every pixel as float32 on stdout ([y][x][sample][dim]), drawn by THREADS
//     threads sharing one Sampler, each with its own Cursor (rows y = t, t + THREADS, ...);
//     checks that Sampler::fill gives the same bits (exit 1 if not).
//   samples --errors
//     checks that bad calls throw samplekit::Error with the status and message.
#include "samplekit.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <thread>

static int failures = 0;

static void expect(bool cond, const char* what) {
    if (!cond) {
        std::cerr << "FAILED: " << what << "\n";
        failures++;
    }
}

template <class F>
static void expect_throw(F f, SkStatus status, const char* needle, const char* what) {
    try {
        f();
        std::cerr << "FAILED: " << what << ": no exception\n";
        failures++;
    } catch (const samplekit::Error& e) {
        if (e.status() != status || std::strstr(e.what(), needle) == nullptr) {
            std::cerr << "FAILED: " << what << ": status " << e.status() << ", '" << e.what()
                      << "'\n";
            failures++;
        }
    }
}

static int errors() {
    expect_throw([] { samplekit::Sampler("zsobel", 8, 8, 16); }, SK_STATUS_INVALID_ARGUMENT,
                 "did you mean 'zsobol'", "unknown sampler");
    expect_throw([] { samplekit::Sampler("halton", 8, 8, 16, 0, {{"scramble", "owen-ish"}}); },
                 SK_STATUS_INVALID_ARGUMENT, "owen-ish", "bad option");
    expect_throw([] { samplekit::Sampler("sobol", 8, 8, 12, 0, {}, false); },
                 SK_STATUS_INVALID_ARGUMENT, "power of two", "unrounded spp");
    samplekit::Sampler s("pmj02bn", 8, 8, 12);
    expect(s.samples_per_pixel() == 16, "pmj02bn rounds 12 to 16");
    samplekit::Cursor c(s);
    expect_throw([&] { c.start_pixel_sample(0, 8, 0); }, SK_STATUS_INVALID_ARGUMENT,
                 "inside the 8x8 image", "pixel outside");
    std::vector<float> out;
    expect_throw([&] { s.fill(4, 4, 5, 1, 2, out); }, SK_STATUS_INVALID_ARGUMENT,
                 "inside the 8x8 image", "fill outside");
    expect_throw([] { samplekit::Filter("lanczos", {{"tau", "0"}}); }, SK_STATUS_INVALID_ARGUMENT,
                 "tau", "lanczos tau 0");
    expect_throw([] { samplekit::generate("halton", 4, 0); }, SK_STATUS_INVALID_ARGUMENT, "d = 0",
                 "no dimensions");
    expect(samplekit::generate("halton", 0, 2).empty(), "no points");

    samplekit::Filter box("box");
    expect(box.radius() == 0.5 && box.integral() == 1.0 && box.evaluate(0.1, -0.2) == 1.0,
           "the box filter");
    samplekit::FilterSample fs = box.sample(0.75, 0.25);
    expect(fs.x == 0.25 && fs.y == -0.25 && fs.weight == 1.0, "box importance sample");
    std::vector<double> pts = samplekit::generate("sobol", 8, 2, 0, {{"scramble", "none"}});
    expect(pts.size() == 16 && pts[2] == 0.5 && pts[3] == 0.5, "sobol's second point (1/2, 1/2)");
    std::vector<std::string> names = samplekit::samplers();
    expect(names.size() == 8 && names.front() == "independent" && names.back() == "pmj02bn",
           "the registry's samplers");
    if (failures == 0) {
        std::cout << "errors: all as expected\n";
    }
    return failures == 0 ? 0 : 1;
}

int main(int argc, char** argv) {
    if (argc == 2 && std::strcmp(argv[1], "--errors") == 0) {
        return errors();
    }
    if (argc < 8) {
        std::cerr << "usage: samples SAMPLER WIDTH HEIGHT SPP DIMS SEED THREADS [KEY=VALUE ...]\n";
        return 2;
    }
    uint32_t w = std::atoi(argv[2]), h = std::atoi(argv[3]), spp = std::atoi(argv[4]);
    uint32_t dims = std::atoi(argv[5]), threads = std::atoi(argv[7]);
    uint64_t seed = std::strtoull(argv[6], nullptr, 10);
    samplekit::Options options;
    for (int i = 8; i < argc; i++) {
        const char* eq = std::strchr(argv[i], '=');
        if (eq == nullptr) {
            std::cerr << "option '" << argv[i] << "' is not KEY=VALUE\n";
            return 2;
        }
        options[std::string(argv[i], size_t(eq - argv[i]))] = eq + 1;
    }
    try {
        samplekit::Sampler sampler(argv[1], w, h, spp, seed, options);
        spp = sampler.samples_per_pixel();
        std::vector<float> mine(size_t(w) * h * spp * dims), batch;
        std::vector<std::thread> pool;
        for (uint32_t t = 0; t < threads; t++) {
            pool.emplace_back([&, t] {
                samplekit::Cursor c(sampler);
                for (uint32_t y = t; y < h; y += threads) {
                    for (uint32_t x = 0; x < w; x++) {
                        for (uint32_t i = 0; i < spp; i++) {
                            float* v = &mine[((size_t(y) * w + x) * spp + i) * dims];
                            c.start_pixel_sample(x, y, i);
                            auto p = c.get_pixel_2d();
                            v[0] = p[0];
                            if (dims > 1) v[1] = p[1];
                            for (uint32_t k = 2; k < dims; k += 2) {
                                if (k + 1 < dims) {
                                    auto q = c.get_2d();
                                    v[k] = q[0];
                                    v[k + 1] = q[1];
                                } else {
                                    v[k] = c.get_1d();
                                }
                            }
                        }
                    }
                }
            });
        }
        for (auto& th : pool) th.join();
        sampler.fill(0, 0, w, h, dims, batch);
        expect(std::memcmp(mine.data(), batch.data(), mine.size() * sizeof(float)) == 0,
               "Sampler::fill = the threads' cursors");
        std::fwrite(mine.data(), sizeof(float), mine.size(), stdout);
    } catch (const samplekit::Error& e) {
        std::cerr << e.what() << "\n";
        return 2;
    }
    return failures == 0 ? 0 : 1;
}
