// A renderer's own path tracer on samplekit's samplers, through samplekit.hpp: the Cornell box
// (the published geometry as triangles, Lambertian RGB, next-event estimation with MIS, depth
// 5, no Russian roulette), dimensions in pbrt-v4's order as samplekit's `cornell` scene reads
// them (film 0-1, per bounce light choice 1D, light position 2D, BSDF direction 2D).
//
//   cornell SAMPLER SEED THREADS SPP...
//     for each SPP, the RMSE of a 64x64 box-filtered render against the shipped reference:
//     one line "SPP RMSE" each.
#include "samplekit.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <thread>
#include <vector>

namespace {

struct V {
    float x, y, z;
};
V operator+(V a, V b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
V operator-(V a, V b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V operator*(V a, float s) { return {a.x * s, a.y * s, a.z * s}; }
float dot(V a, V b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
V cross(V a, V b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
V normalize(V a) { return a * (1.0f / std::sqrt(dot(a, a))); }

enum Material { WHITE, RED, GREEN, LIGHT };
const V ALBEDO[4] = {{0.725f, 0.71f, 0.68f}, {0.63f, 0.065f, 0.05f}, {0.14f, 0.45f, 0.091f},
                     {0.78f, 0.78f, 0.78f}};
const V EMISSION = {17, 12, 4};

struct Quad {
    V p[4];
    Material m;
};
// the Cornell University measurements (mm); the light 0.1 mm below the ceiling
const Quad QUADS[] = {
    {{{552.8f, 0, 0}, {0, 0, 0}, {0, 0, 559.2f}, {549.6f, 0, 559.2f}}, WHITE},
    {{{556, 548.8f, 0}, {556, 548.8f, 559.2f}, {0, 548.8f, 559.2f}, {0, 548.8f, 0}}, WHITE},
    {{{549.6f, 0, 559.2f}, {0, 0, 559.2f}, {0, 548.8f, 559.2f}, {556, 548.8f, 559.2f}}, WHITE},
    {{{0, 0, 559.2f}, {0, 0, 0}, {0, 548.8f, 0}, {0, 548.8f, 559.2f}}, GREEN},
    {{{552.8f, 0, 0}, {549.6f, 0, 559.2f}, {556, 548.8f, 559.2f}, {556, 548.8f, 0}}, RED},
    {{{343, 548.7f, 227}, {343, 548.7f, 332}, {213, 548.7f, 332}, {213, 548.7f, 227}}, LIGHT},
    {{{130, 165, 65}, {82, 165, 225}, {240, 165, 272}, {290, 165, 114}}, WHITE},
    {{{290, 0, 114}, {290, 165, 114}, {240, 165, 272}, {240, 0, 272}}, WHITE},
    {{{130, 0, 65}, {130, 165, 65}, {290, 165, 114}, {290, 0, 114}}, WHITE},
    {{{82, 0, 225}, {82, 165, 225}, {130, 165, 65}, {130, 0, 65}}, WHITE},
    {{{240, 0, 272}, {240, 165, 272}, {82, 165, 225}, {82, 0, 225}}, WHITE},
    {{{423, 330, 247}, {265, 330, 296}, {314, 330, 456}, {472, 330, 406}}, WHITE},
    {{{423, 0, 247}, {423, 330, 247}, {472, 330, 406}, {472, 0, 406}}, WHITE},
    {{{472, 0, 406}, {472, 330, 406}, {314, 330, 456}, {314, 0, 456}}, WHITE},
    {{{314, 0, 456}, {314, 330, 456}, {265, 330, 296}, {265, 0, 296}}, WHITE},
    {{{265, 0, 296}, {265, 330, 296}, {423, 330, 247}, {423, 0, 247}}, WHITE},
};

struct Tri {
    V v0, e1, e2, n;
    Material m;
};

struct Scene {
    std::vector<Tri> tris;
    Scene() {
        for (const Quad& q : QUADS) {
            for (int k = 0; k < 2; k++) {
                V a = q.p[0], b = q.p[1 + k], c = q.p[2 + k];
                tris.push_back({a, b - a, c - a, normalize(cross(b - a, c - a)), q.m});
            }
        }
    }
    // the nearest triangle in (0, tmax): Moller-Trumbore
    const Tri* hit(V o, V d, float tmax, float& t) const {
        const Tri* best = nullptr;
        t = tmax;
        for (const Tri& tr : tris) {
            V p = cross(d, tr.e2);
            float inv = 1.0f / dot(tr.e1, p);
            V s = o - tr.v0;
            float u = dot(s, p) * inv;
            V q = cross(s, tr.e1);
            float v = dot(d, q) * inv;
            float tt = dot(tr.e2, q) * inv;
            if (u >= 0 && v >= 0 && u + v <= 1 && tt > 0 && tt < t) {
                t = tt;
                best = &tr;
            }
        }
        return best;
    }
};

V cosine_hemisphere(float u0, float u1) {
    float x = 2 * u0 - 1, y = 2 * u1 - 1, r, phi;
    if (x == 0 && y == 0) return {0, 0, 1};
    if (std::fabs(x) > std::fabs(y)) {
        r = x;
        phi = float(M_PI / 4) * (y / x);
    } else {
        r = y;
        phi = float(M_PI / 2) - float(M_PI / 4) * (x / y);
    }
    float dx = r * std::cos(phi), dy = r * std::sin(phi);
    return {dx, dy, std::sqrt(std::fmax(0.0f, 1 - dx * dx - dy * dy))};
}

V radiance(const Scene& scene, float px, float py, int w, int h, samplekit::Cursor& s) {
    const float tan_half = 12.5f / 35.0f, area = 130.0f * 105.0f, eps = 1e-2f;
    float sx = px / w * 2 - 1, sy = 1 - py / h * 2;
    V o = {278, 273, -800}, d = normalize({-sx * tan_half * float(w) / h, sy * tan_half, 1});
    V beta = {1, 1, 1}, L = {0, 0, 0};
    float bsdf_pdf = 0;
    for (int depth = 0; depth <= 5; depth++) {
        float t;
        const Tri* tr = scene.hit(o, d, INFINITY, t);
        if (!tr) break;
        V p = o + d * t;
        if (tr->m == LIGHT && d.y > 0) {
            float wgt = 1;
            if (depth > 0) {
                float lp = t * t / (d.y * area);
                wgt = bsdf_pdf * bsdf_pdf / (bsdf_pdf * bsdf_pdf + lp * lp);
            }
            L = L + V{beta.x * EMISSION.x, beta.y * EMISSION.y, beta.z * EMISSION.z} * wgt;
        }
        if (depth == 5) break;
        V n = dot(tr->n, d) > 0 ? tr->n * -1.0f : tr->n;
        V alb = ALBEDO[tr->m];
        V org = p + n * eps;
        s.get_1d();  // the light's choice: one light
        auto ul = s.get_2d();
        V q = V{343, 548.7f, 227} + V{-130, 0, 0} * ul[0] + V{0, 0, 105} * ul[1];
        V to = q - org;
        float dist2 = dot(to, to), dist = std::sqrt(dist2);
        V wi = to * (1 / dist);
        float cos_p = dot(wi, n), cos_l = wi.y;
        float tt;
        if (cos_p > 0 && cos_l > 0 && !scene.hit(org, wi, dist * (1 - 1e-4f), tt)) {
            float lp = dist2 / (cos_l * area), bp = cos_p / float(M_PI);
            float g = cos_p / float(M_PI) * (lp * lp / (lp * lp + bp * bp)) / lp;
            L = L + V{beta.x * alb.x * EMISSION.x, beta.y * alb.y * EMISSION.y,
                      beta.z * alb.z * EMISSION.z} * g;
        }
        auto ub = s.get_2d();
        V local = cosine_hemisphere(ub[0], ub[1]);
        V a = std::fabs(n.x) > 0.9f ? V{0, 1, 0} : V{1, 0, 0};
        V b1 = normalize(cross(n, a)), b2 = cross(n, b1);
        d = normalize(b1 * local.x + b2 * local.y + n * local.z);
        bsdf_pdf = local.z / float(M_PI);
        if (bsdf_pdf <= 0) break;
        beta = {beta.x * alb.x, beta.y * alb.y, beta.z * alb.z};
        o = org;
    }
    return L;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 5) {
        std::fprintf(stderr, "usage: cornell SAMPLER SEED THREADS SPP...\n");
        return 2;
    }
    try {
        uint32_t rw = 0, rh = 0;
        std::vector<float> ref = samplekit::cornell_reference(rw, rh);
        const int w = int(rw), h = int(rh);
        Scene scene;
        unsigned threads = unsigned(std::atoi(argv[3]));
        for (int a = 4; a < argc; a++) {
            samplekit::Sampler sampler(argv[1], rw, rh, uint32_t(std::atoi(argv[a])),
                                       std::strtoull(argv[2], nullptr, 10));
            uint32_t spp = sampler.samples_per_pixel();
            std::vector<float> img(size_t(w) * h * 3);
            std::vector<std::thread> pool;
            for (unsigned k = 0; k < threads; k++) {
                pool.emplace_back([&, k] {
                    samplekit::Cursor s(sampler);
                    for (int y = int(k); y < h; y += int(threads)) {
                        for (int x = 0; x < w; x++) {
                            double sum[3] = {0, 0, 0};
                            for (uint32_t i = 0; i < spp; i++) {
                                s.start_pixel_sample(uint32_t(x), uint32_t(y), i);
                                auto f = s.get_pixel_2d();
                                V l = radiance(scene, float(x) + f[0], float(y) + f[1], w, h, s);
                                sum[0] += l.x;
                                sum[1] += l.y;
                                sum[2] += l.z;
                            }
                            for (int c = 0; c < 3; c++) img[(size_t(y) * w + x) * 3 + c] = float(sum[c] / spp);
                        }
                    }
                });
            }
            for (auto& t : pool) t.join();
            double se = 0;
            for (size_t i = 0; i < img.size(); i++) se += double(img[i] - ref[i]) * (img[i] - ref[i]);
            std::printf("%u %.6e\n", spp, std::sqrt(se / img.size()));
        }
    } catch (const samplekit::Error& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 2;
    }
    return 0;
}
