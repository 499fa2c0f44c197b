#include <samplekit.hpp>

#include <cstdio>

int main() {
    samplekit::Sampler sampler("sobol", 4, 4, 16, 1);
    samplekit::Cursor s(sampler);
    s.start_pixel_sample(1, 2, 3);
    auto u = s.get_2d();
    std::printf("%.9g %.9g %u\n", u[0], u[1], sampler.samples_per_pixel());
    return 0;
}
