/* A C client of samplekit.h, run by tests/python/test_c_abi.py.
 *
 *   samples SAMPLER WIDTH HEIGHT SPP DIMS SEED [KEY=VALUE ...]
 *     writes every sample of every pixel as float32 to stdout in render_samples' layout
 *     ([y][x][sample][dim]), drawn through the cursor calls; checks that samplekit_fill gives
 *     the same bits, and that get_1d/get_2d one at a time give get_nd's values (exit 1 if not).
 *   samples --errors
 *     makes every kind of bad call and checks its status and message (exit 1 if one is wrong).
 */
#define _POSIX_C_SOURCE 200809L /* strdup */
#include "samplekit.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int failures = 0;

static void expect(int cond, const char* what) {
    if (!cond) {
        fprintf(stderr, "FAILED: %s (last error: %s)\n", what, samplekit_last_error());
        failures++;
    }
}

/* `status` is `want` and the message contains `needle`. */
static void expect_error(SkStatus status, SkStatus want, const char* needle, const char* what) {
    if (status != want || strstr(samplekit_last_error(), needle) == NULL) {
        fprintf(stderr, "FAILED: %s: status %d (want %d), message '%s' (want '%s')\n", what,
                (int)status, (int)want, samplekit_last_error(), needle);
        failures++;
    }
}

static int errors(void) {
    SkSampler* s = NULL;
    SkCursor* c = NULL;
    float v[4];
    const char* keys[] = {"scramble"};
    const char* bad_values[] = {"sideways"};
    const char* wrong_keys[] = {"jitter"};
    const char* on[] = {"true"};

    expect_error(samplekit_sampler_new("sobolx", 8, 8, 16, 0, NULL, NULL, 0, 1, &s),
                 SK_STATUS_INVALID_ARGUMENT, "unknown sampler 'sobolx'", "unknown sampler");
    expect(s == NULL, "a failed call leaves *out alone");
    expect_error(samplekit_sampler_new("sobol", 8, 8, 16, 0, keys, bad_values, 1, 1, &s),
                 SK_STATUS_INVALID_ARGUMENT, "sideways", "bad option value");
    expect_error(samplekit_sampler_new("sobol", 8, 8, 16, 0, wrong_keys, on, 1, 1, &s),
                 SK_STATUS_INVALID_ARGUMENT, "jitter", "option of another sampler");
    expect_error(samplekit_sampler_new("sobol", 8, 8, 16, 0, NULL, NULL, 1, 1, &s),
                 SK_STATUS_NULL_POINTER, "keys", "null option keys");
    expect_error(samplekit_sampler_new("zsobol", 8, 8, 10, 0, NULL, NULL, 0, 0, &s),
                 SK_STATUS_INVALID_ARGUMENT, "power of two", "spp not rounded");
    expect_error(samplekit_sampler_new("halton", 0, 8, 10, 0, NULL, NULL, 0, 0, &s),
                 SK_STATUS_INVALID_ARGUMENT, "width = 0", "zero width");
    expect_error(samplekit_sampler_new("halton", 8, 8, 0, 0, NULL, NULL, 0, 0, &s),
                 SK_STATUS_INVALID_ARGUMENT, "spp = 0", "zero spp");
    expect_error(samplekit_sampler_new(NULL, 8, 8, 16, 0, NULL, NULL, 0, 1, &s),
                 SK_STATUS_NULL_POINTER, "name is a null pointer", "null name");
    expect_error(samplekit_sampler_new("sobol", 8, 8, 16, 0, NULL, NULL, 0, 1, NULL),
                 SK_STATUS_NULL_POINTER, "out is a null pointer", "null out");
    expect_error(samplekit_sampler_new("\xff", 8, 8, 16, 0, NULL, NULL, 0, 1, &s),
                 SK_STATUS_INVALID_ARGUMENT, "UTF-8", "name not UTF-8");

    expect(samplekit_sampler_new("zsobol", 8, 4, 10, 0, NULL, NULL, 0, 1, &s) == SK_STATUS_OK,
           "zsobol with rounding");
    uint32_t spp = 0;
    expect(samplekit_sampler_spp(s, &spp) == SK_STATUS_OK && spp == 16, "spp rounded to 16");
    expect(samplekit_cursor_new(s, &c) == SK_STATUS_OK, "cursor");
    expect_error(samplekit_start_pixel_sample(c, 8, 0, 0, 2), SK_STATUS_INVALID_ARGUMENT,
                 "inside the 8x4 image", "pixel outside");
    expect_error(samplekit_start_pixel_sample(c, 0, 0, 16, 2), SK_STATUS_INVALID_ARGUMENT,
                 "sample index = 16", "index past spp");
    expect_error(samplekit_start_pixel_sample(c, 0, 0, 0, 1), SK_STATUS_INVALID_ARGUMENT,
                 "dimension = 1", "dimension below 2");
    expect_error(samplekit_start_pixel_sample(NULL, 0, 0, 0, 2), SK_STATUS_NULL_POINTER,
                 "cursor is a null pointer", "null cursor");
    expect_error(samplekit_get_1d(c, NULL), SK_STATUS_NULL_POINTER, "out", "null 1d out");
    expect_error(samplekit_get_2d(NULL, v), SK_STATUS_NULL_POINTER, "cursor", "null 2d cursor");
    expect_error(samplekit_get_nd(c, 4, v, 3), SK_STATUS_BUFFER_TOO_SMALL, "holds 3 values",
                 "short get_nd buffer");
    expect_error(samplekit_fill(s, 0, 0, 2, 2, 4, v, 4), SK_STATUS_BUFFER_TOO_SMALL,
                 "fewer than the 256", "short fill buffer");
    float* big = malloc(sizeof(float) * 8 * 4 * 16 * 2);
    expect_error(samplekit_fill(s, 7, 0, 2, 1, 2, big, 8 * 4 * 16 * 2), SK_STATUS_INVALID_ARGUMENT,
                 "inside the 8x4 image", "fill rectangle outside");
    expect_error(samplekit_fill(s, 0, 0, 1, 1, 0, big, 16), SK_STATUS_INVALID_ARGUMENT, "dims = 0",
                 "fill no dims");
    free(big);

    double pts[8];
    uint64_t count = 0;
    expect_error(samplekit_generate("sobol", 4, 2, 0, NULL, NULL, 0, pts, 7, &count),
                 SK_STATUS_BUFFER_TOO_SMALL, "fewer than the 8", "short generate buffer");
    expect_error(samplekit_generate("sobol", 4, 2, 0, NULL, NULL, 0, pts, 8, NULL),
                 SK_STATUS_NULL_POINTER, "count", "null count");
    expect_error(samplekit_generate("sobel", 4, 2, 0, NULL, NULL, 0, pts, 8, &count),
                 SK_STATUS_INVALID_ARGUMENT, "did you mean 'sobol'", "unknown pattern");
    expect(samplekit_generate("sobol", 4, 2, 0, NULL, NULL, 0, pts, 8, &count) == SK_STATUS_OK &&
               count == 4,
           "four sobol points");

    SkFilter* f = NULL;
    const char* radius[] = {"radius"};
    const char* minus[] = {"-1"};
    expect_error(samplekit_filter_new("gaussian", radius, minus, 1, &f), SK_STATUS_INVALID_ARGUMENT,
                 "radius = -1", "negative radius");
    expect_error(samplekit_filter_new("gauss", NULL, NULL, 0, &f), SK_STATUS_INVALID_ARGUMENT,
                 "unknown filter 'gauss'", "unknown filter");
    expect(samplekit_filter_new("mitchell", NULL, NULL, 0, &f) == SK_STATUS_OK, "mitchell");
    SkFilterSample fs;
    expect_error(samplekit_filter_sample(f, 1.0, 0.5, &fs), SK_STATUS_INVALID_ARGUMENT,
                 "u0 = 1 is out of range", "u0 = 1");
    expect_error(samplekit_filter_radius(NULL, pts), SK_STATUS_NULL_POINTER, "filter", "null filter");

    /* the message is per thread and stays until the next failure */
    expect(samplekit_filter_radius(f, pts) == SK_STATUS_OK, "radius");
    expect(strstr(samplekit_last_error(), "filter is a null pointer") != NULL,
           "a success keeps the last message");

    samplekit_filter_free(f);
    samplekit_cursor_free(c);
    samplekit_sampler_free(s);
    samplekit_sampler_free(NULL);
    samplekit_cursor_free(NULL);
    samplekit_filter_free(NULL);
    if (failures == 0) {
        printf("errors: all as expected\n");
    }
    return failures == 0 ? 0 : 1;
}

int main(int argc, char** argv) {
    if (argc == 2 && strcmp(argv[1], "--errors") == 0) {
        return errors();
    }
    if (argc < 7) {
        fprintf(stderr, "usage: samples SAMPLER WIDTH HEIGHT SPP DIMS SEED [KEY=VALUE ...] | --errors\n");
        return 2;
    }
    uint32_t w = (uint32_t)atoi(argv[2]), h = (uint32_t)atoi(argv[3]);
    uint32_t spp = (uint32_t)atoi(argv[4]), dims = (uint32_t)atoi(argv[5]);
    uint64_t seed = strtoull(argv[6], NULL, 10);
    int n_opt = argc - 7;
    const char** keys = calloc((size_t)n_opt + 1, sizeof(char*));
    const char** values = calloc((size_t)n_opt + 1, sizeof(char*));
    char** copies = calloc((size_t)n_opt + 1, sizeof(char*));
    for (int i = 0; i < n_opt; i++) {
        copies[i] = strdup(argv[7 + i]);
        char* eq = strchr(copies[i], '=');
        if (eq == NULL) {
            fprintf(stderr, "option '%s' is not KEY=VALUE\n", argv[7 + i]);
            return 2;
        }
        *eq = 0;
        keys[i] = copies[i];
        values[i] = eq + 1;
    }
    SkSampler* s = NULL;
    if (samplekit_sampler_new(argv[1], w, h, spp, seed, keys, values, (size_t)n_opt, 1, &s) !=
        SK_STATUS_OK) {
        fprintf(stderr, "%s\n", samplekit_last_error());
        return 2;
    }
    samplekit_sampler_spp(s, &spp);
    SkCursor* c = NULL;
    samplekit_cursor_new(s, &c);
    size_t total = (size_t)w * h * spp * dims;
    float* mine = malloc(total * sizeof(float));
    float* batch = malloc(total * sizeof(float));
    float one[2];
    for (uint32_t y = 0; y < h; y++) {
        for (uint32_t x = 0; x < w; x++) {
            for (uint32_t i = 0; i < spp; i++) {
                float* v = mine + (((size_t)y * w + x) * spp + i) * dims;
                expect(samplekit_start_pixel_sample(c, x, y, i, 2) == SK_STATUS_OK, "start");
                samplekit_get_pixel_2d(c, one);
                v[0] = one[0];
                if (dims > 1) {
                    v[1] = one[1];
                }
                if (dims > 2) {
                    expect(samplekit_get_nd(c, dims - 2, v + 2, dims - 2) == SK_STATUS_OK, "get_nd");
                }
                /* one call at a time: get_2d pairs and a last get_1d, as get_nd */
                samplekit_start_pixel_sample(c, x, y, i, 2);
                for (uint32_t k = 2; k + 1 < dims; k += 2) {
                    samplekit_get_2d(c, one);
                    expect(one[0] == v[k] && one[1] == v[k + 1], "get_2d = get_nd");
                }
                if (dims > 2 && dims % 2 == 1) {
                    samplekit_get_1d(c, one);
                    expect(one[0] == v[dims - 1], "get_1d = get_nd");
                }
            }
        }
    }
    expect(samplekit_fill(s, 0, 0, w, h, dims, batch, total) == SK_STATUS_OK, "fill");
    expect(memcmp(mine, batch, total * sizeof(float)) == 0, "fill = the cursor's values");
    /* a sub-rectangle is the same values */
    if (w > 1 && h > 1) {
        size_t sub = (size_t)(w - 1) * (h - 1) * spp * dims;
        float* part = malloc(sub * sizeof(float));
        expect(samplekit_fill(s, 1, 1, w - 1, h - 1, dims, part, sub) == SK_STATUS_OK, "fill part");
        for (uint32_t y = 1; y < h; y++) {
            const float* a = part + (size_t)(y - 1) * (w - 1) * spp * dims;
            const float* b = mine + ((size_t)y * w + 1) * spp * dims;
            expect(memcmp(a, b, (size_t)(w - 1) * spp * dims * sizeof(float)) == 0,
                   "a rectangle's fill = the image's");
        }
        free(part);
    }
    fwrite(mine, sizeof(float), total, stdout);
    free(mine);
    free(batch);
    for (int i = 0; i < n_opt; i++) {
        free(copies[i]);
    }
    free(copies);
    free(keys);
    free(values);
    samplekit_cursor_free(c);
    samplekit_sampler_free(s);
    return failures == 0 ? 0 : 1;
}
