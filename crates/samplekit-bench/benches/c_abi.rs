//! The C ABI's cost over the Rust calls, one thread:
//! * `c_abi_get_2d`: ns per `get_2d` (each iteration starts a pixel sample and draws 8 pairs,
//!   as `samplers`' `get_2d` does), through the Rust `Cursor` and through the C functions
//!   (called through pointers the optimiser cannot see through, as a C program calls them);
//! * `c_abi_fill`: a 128×128 image at 16 spp and 8 dimensions, by `render_samples` on a
//!   one-thread pool and by `samplekit_fill` of the whole image.

use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};
use samplekit::sampler::{render_samples, sampler, samplers, SamplerRequest};
use samplekit_c::*;
use std::ffi::CString;
use std::ptr::null;

type Start = unsafe extern "C" fn(*mut SkCursor, u32, u32, u32, u32) -> SkStatus;
type Get2d = unsafe extern "C" fn(*mut SkCursor, *mut f32) -> SkStatus;

fn c_sampler(name: &str, side: u32) -> *mut SkSampler {
    let name = CString::new(name).expect("a name");
    let mut s = std::ptr::null_mut();
    // SAFETY: a valid name, no options, a writable out
    let st = unsafe {
        samplekit_sampler_new(
            name.as_ptr(),
            side,
            side,
            16,
            1,
            null(),
            null(),
            0,
            1,
            &mut s,
        )
    };
    assert_eq!(st, SkStatus::Ok);
    s
}

fn get_2d(c: &mut Criterion) {
    let mut g = c.benchmark_group("c_abi_get_2d");
    g.sample_size(20);
    g.throughput(Throughput::Elements(8 * 1024));
    for info in samplers() {
        let req = SamplerRequest::new(info.name, 16)
            .resolution([1024, 1024])
            .seed(1)
            .round_spp(true);
        let mut s = sampler(&req).expect("sampler");
        g.bench_function(format!("rust/{}", info.name), |b| {
            let mut k = 0u32;
            b.iter(|| black_box(samplekit_bench::draw_pairs(&mut s, &mut k)))
        });
        let cs = c_sampler(info.name, 1024);
        let mut cursor = std::ptr::null_mut();
        // SAFETY: a live sampler, a writable out
        assert_eq!(
            unsafe { samplekit_cursor_new(cs, &mut cursor) },
            SkStatus::Ok
        );
        let start: Start = black_box(samplekit_start_pixel_sample);
        let get: Get2d = black_box(samplekit_get_2d);
        g.bench_function(format!("c/{}", info.name), |b| {
            let mut k = 0u32;
            b.iter(|| {
                let mut acc = 0.0f32;
                let mut v = [0f32; 2];
                for _ in 0..1024 {
                    k = k.wrapping_add(1);
                    // SAFETY: this thread's live cursor, a two-float buffer
                    unsafe {
                        let st = start(cursor, k % 1024, (k / 1024) % 1024, k % 16, 2);
                        debug_assert_eq!(st, SkStatus::Ok);
                        for _ in 0..8 {
                            get(cursor, v.as_mut_ptr());
                            acc += v[0] + v[1];
                        }
                    }
                }
                black_box(acc)
            })
        });
        // SAFETY: made above, released once
        unsafe {
            samplekit_cursor_free(cursor);
            samplekit_sampler_free(cs);
        }
    }
    g.finish();
}

fn fill(c: &mut Criterion) {
    let mut g = c.benchmark_group("c_abi_fill");
    g.sample_size(10);
    let side = 128u32;
    g.throughput(Throughput::Elements(side as u64 * side as u64 * 16 * 8));
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a pool");
    for info in samplers() {
        let req = SamplerRequest::new(info.name, 16)
            .resolution([side, side])
            .seed(1)
            .round_spp(true);
        g.bench_function(format!("render_samples/{}", info.name), |b| {
            b.iter(|| {
                one.install(|| black_box(render_samples(&req, 8, 1 << 32).expect("samples").len()))
            })
        });
        let cs = c_sampler(info.name, side);
        let mut out = vec![0f32; side as usize * side as usize * 16 * 8];
        g.bench_function(format!("samplekit_fill/{}", info.name), |b| {
            b.iter(|| {
                // SAFETY: a live sampler, a buffer of the length given
                let st =
                    unsafe { samplekit_fill(cs, 0, 0, side, side, 8, out.as_mut_ptr(), out.len()) };
                assert_eq!(st, SkStatus::Ok);
                black_box(out[0])
            })
        });
        // SAFETY: made above, released once
        unsafe { samplekit_sampler_free(cs) };
    }
    g.finish();
}

criterion_group!(benches, get_2d, fill);
criterion_main!(benches);
