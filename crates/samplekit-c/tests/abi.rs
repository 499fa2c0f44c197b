//! The C ABI called as C calls it: the checked-in header is the generated one, messages are
//! per thread, one sampler serves cursors on many threads with the Rust crate's values.

use samplekit::sampler::{render_samples, SamplerRequest};
use samplekit_c::*;
use std::ffi::{CStr, CString};
use std::ptr::null;

#[test]
fn the_checked_in_header_is_the_generated_one() {
    let generated = include_str!(concat!(env!("OUT_DIR"), "/samplekit.h"));
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../include/samplekit.h");
    let checked_in = std::fs::read_to_string(path).unwrap();
    assert!(
        checked_in == generated,
        "include/samplekit.h is not what cbindgen generates from src/lib.rs: run scripts/c-header.sh"
    );
}

fn last_error() -> String {
    // SAFETY: samplekit_last_error returns a live NUL-terminated string
    unsafe { CStr::from_ptr(samplekit_last_error()) }
        .to_str()
        .unwrap()
        .to_string()
}

fn new_sampler(name: &str, spp: u32) -> (SkStatus, *mut SkSampler) {
    let name = CString::new(name).unwrap();
    let mut s = std::ptr::null_mut();
    // SAFETY: valid name, no options, a writable out
    let st = unsafe {
        samplekit_sampler_new(name.as_ptr(), 16, 8, spp, 3, null(), null(), 0, 1, &mut s)
    };
    (st, s)
}

#[test]
fn each_thread_reads_the_message_of_its_own_last_failure() {
    let a = std::thread::spawn(|| {
        assert_eq!(new_sampler("sobolx", 4).0, SkStatus::InvalidArgument);
        last_error()
    });
    let b = std::thread::spawn(|| {
        assert_eq!(new_sampler("halton", 0).0, SkStatus::InvalidArgument);
        last_error()
    });
    assert!(a.join().unwrap().starts_with("unknown sampler 'sobolx'"));
    assert_eq!(b.join().unwrap(), "spp = 0 is out of range: 1..=16777216");
    // this thread has failed nothing: empty
    assert_eq!(last_error(), "");
}

#[test]
fn one_sampler_serves_cursors_on_two_threads_with_the_crates_values() {
    for name in ["zsobol", "halton", "pmj02bn", "sobol"] {
        let (st, s) = new_sampler(name, 8);
        assert_eq!(st, SkStatus::Ok);
        let want = render_samples(
            &SamplerRequest::new(name, 8).resolution([16, 8]).seed(3),
            6,
            1 << 30,
        )
        .unwrap();
        let shared = s as usize;
        let rows: Vec<Vec<f32>> = std::thread::scope(|scope| {
            let handles: Vec<_> = (0..2u32)
                .map(|t| {
                    scope.spawn(move || {
                        let s = shared as *const SkSampler;
                        let mut c = std::ptr::null_mut();
                        // SAFETY: a live sampler shared read-only, a writable out
                        assert_eq!(unsafe { samplekit_cursor_new(s, &mut c) }, SkStatus::Ok);
                        let mut got = Vec::new();
                        for y in (t..8).step_by(2) {
                            for x in 0..16 {
                                for i in 0..8 {
                                    let mut v = [0f32; 6];
                                    // SAFETY: this thread's cursor, buffers of the lengths given
                                    unsafe {
                                        assert_eq!(
                                            samplekit_start_pixel_sample(c, x, y, i, 2),
                                            SkStatus::Ok
                                        );
                                        assert_eq!(
                                            samplekit_get_pixel_2d(c, v.as_mut_ptr()),
                                            SkStatus::Ok
                                        );
                                        assert_eq!(
                                            samplekit_get_nd(c, 4, v[2..].as_mut_ptr(), 4),
                                            SkStatus::Ok
                                        );
                                    }
                                    got.extend(v);
                                }
                            }
                        }
                        // SAFETY: made above, released once
                        unsafe { samplekit_cursor_free(c) };
                        got
                    })
                })
                .collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        });
        let row = 16 * 8 * 6;
        for y in 0..8 {
            let got = &rows[y % 2][(y / 2) * row..(y / 2 + 1) * row];
            assert_eq!(got, &want[y * row..(y + 1) * row], "{name}, row {y}");
        }
        // SAFETY: made above, released once
        unsafe { samplekit_sampler_free(s) };
    }
}
