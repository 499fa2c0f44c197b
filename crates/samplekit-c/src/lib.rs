//! samplekit's C ABI: the renderer-facing samplers, point sets and filters for C and C++
//! programs. The header `include/samplekit.h` is generated from this file by cbindgen (the
//! build script; a test checks the checked-in copy is current); `include/samplekit.hpp` wraps
//! it in C++17 RAII types.
//!
//! Conventions of every function:
//! * the return value is an [`SkStatus`]; [`SkStatus::Ok`] is 0. On any other status
//!   the outputs are unchanged and [`samplekit_last_error`] gives the message (naming the
//!   value and what is allowed), per thread;
//! * every pointer is checked for null and every buffer length against what will be written
//!   before anything is written; strings are NUL-terminated UTF-8;
//! * no Rust panic crosses the boundary: one would be reported as
//!   [`SkStatus::Internal`];
//! * ownership: an object made by a `*_new` function belongs to the caller, who releases it
//!   with the matching `*_free` (null is accepted there and ignored). A [`SkSampler`] and a
//!   [`SkFilter`] are immutable and may be shared by any number of threads; a [`SkCursor`]
//!   (a position in a sampler's samples) belongs to one thread at a time, and making one per
//!   thread is cheap (it shares its sampler's tables).
//!
//! Values are bit-identical to the Rust crate's and Python's for the same name, options and
//! seed.

use samplekit::filter::{filter_info, Filter};
use samplekit::options::OptionSpec;
use samplekit::sampler::{self, Cursor, Sampler, SamplerRequest, StatelessSampler};
use samplekit::{Error, GenerateRequest, Options};
use std::cell::RefCell;
use std::ffi::{c_char, c_int, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::{Arc, OnceLock};

/// What a call returned.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SkStatus {
    /// Success.
    Ok = 0,
    /// An unknown name, an option or value out of range, text that is not UTF-8.
    InvalidArgument = 1,
    /// A required pointer was null.
    NullPointer = 2,
    /// An output buffer is shorter than what the call writes.
    BufferTooSmall = 3,
    /// The request exceeds the memory limit, or the system could not give the memory.
    OutOfMemory = 4,
    /// A fault inside samplekit (a bug: please report it with the message).
    Internal = 5,
}

/// A sampler: a pure function of (pixel, sample index, dimension) for an image size, spp and
/// seed. Immutable; share it between threads and give each thread a [`SkCursor`].
pub struct SkSampler {
    pattern: Arc<dyn StatelessSampler>,
    resolution: [u32; 2],
}

/// A position in a sampler's samples (pbrt's `Sampler` interface): start a pixel sample, then
/// read its dimensions in order. One thread at a time.
pub struct SkCursor {
    cursor: Cursor,
}

/// A reconstruction filter. Immutable; share it between threads.
pub struct SkFilter {
    filter: Filter,
}

/// A sample of a filter's importance sampling: the offset from the pixel centre (pixels) and
/// the weight f/p (negative on a negative lobe).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SkFilterSample {
    /// Offset along x, in pixels.
    pub x: f64,
    /// Offset along y, in pixels.
    pub y: f64,
    /// f(x, y) / p(x, y).
    pub weight: f64,
}

/// Why a call failed: its status and message.
struct Failure {
    status: SkStatus,
    message: String,
}

impl From<Error> for Failure {
    fn from(e: Error) -> Self {
        let status = match e {
            Error::MemoryLimit { .. } | Error::OutOfMemory { .. } => SkStatus::OutOfMemory,
            Error::Cancelled => SkStatus::Internal,
            _ => SkStatus::InvalidArgument,
        };
        Failure {
            status,
            message: e.to_string(),
        }
    }
}

fn fail(status: SkStatus, message: String) -> Failure {
    Failure { status, message }
}

thread_local! {
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

fn set_last_error(message: &str) {
    // a message never holds NUL; were one there, it would end the C string
    let text = CString::new(message.replace('\0', " ")).unwrap_or_default();
    LAST_ERROR.with(|e| *e.borrow_mut() = text);
}

/// Runs `body`, turning its failure or a panic into a status and the thread's message.
#[inline]
fn guard(body: impl FnOnce() -> Result<(), Failure>) -> SkStatus {
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(Ok(())) => SkStatus::Ok,
        Ok(Err(f)) => {
            set_last_error(&f.message);
            f.status
        }
        Err(panic) => {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            set_last_error(&format!("internal error in samplekit: {what}"));
            SkStatus::Internal
        }
    }
}

/// `p` as a reference, or the null-pointer failure naming `what`.
///
/// # Safety
/// `p` is null or points to a live `T`.
#[inline]
unsafe fn arg<'a, T>(p: *const T, what: &str) -> Result<&'a T, Failure> {
    // SAFETY: the caller's contract: null or a live T
    unsafe { p.as_ref() }.ok_or_else(|| null(what))
}

/// `p` as a mutable reference, or the null-pointer failure naming `what`.
///
/// # Safety
/// `p` is null or points to a live `T` no one else uses during the call.
#[inline]
unsafe fn arg_mut<'a, T>(p: *mut T, what: &str) -> Result<&'a mut T, Failure> {
    // SAFETY: the caller's contract: null or a live, unaliased T
    unsafe { p.as_mut() }.ok_or_else(|| null(what))
}

#[cold]
fn null(what: &str) -> Failure {
    fail(SkStatus::NullPointer, format!("{what} is a null pointer"))
}

/// A NUL-terminated UTF-8 string.
///
/// # Safety
/// `p` is null or a NUL-terminated string.
unsafe fn text<'a>(p: *const c_char, what: &str) -> Result<&'a str, Failure> {
    if p.is_null() {
        return Err(null(what));
    }
    // SAFETY: non-null and NUL-terminated by the caller's contract
    unsafe { CStr::from_ptr(p) }.to_str().map_err(|_| {
        fail(
            SkStatus::InvalidArgument,
            format!("{what} is not valid UTF-8"),
        )
    })
}

/// `count` key/value option strings read against `specs`.
///
/// # Safety
/// With `count` > 0, `keys` and `values` are null or point to `count` strings each.
unsafe fn options(
    owner: &str,
    specs: &[OptionSpec],
    keys: *const *const c_char,
    values: *const *const c_char,
    count: usize,
) -> Result<Options, Failure> {
    let mut texts = Vec::new();
    if count > 0 {
        if keys.is_null() {
            return Err(null("keys"));
        }
        if values.is_null() {
            return Err(null("values"));
        }
        for i in 0..count {
            // SAFETY: `count` pointers each, by the caller's contract
            let (k, v) = unsafe { (*keys.add(i), *values.add(i)) };
            // SAFETY: each a NUL-terminated string or null (reported)
            let (k, v) = unsafe { (text(k, "an option key")?, text(v, "an option value")?) };
            texts.push((k.to_string(), v.to_string()));
        }
    }
    Ok(Options::from_texts(owner, specs, &texts)?)
}

/// A registry's entry: its canonical name and its options' specs.
type Entry = (&'static str, &'static [OptionSpec]);

fn sampler_entry(name: &str) -> samplekit::Result<Entry> {
    sampler::sampler_info(name).map(|i| (i.name, i.options))
}

fn pattern_entry(name: &str) -> samplekit::Result<Entry> {
    samplekit::points::pattern(name).map(|i| (i.name, i.options))
}

fn filter_entry(name: &str) -> samplekit::Result<Entry> {
    filter_info(name).map(|i| (i.name, i.options))
}

/// The `what` (sampler, pattern, filter) called `name` in its registry: its canonical name and
/// the `count` key/value options read against its specs.
///
/// # Safety
/// `name` is null or NUL-terminated; the option arrays as in [`options`].
unsafe fn named(
    what: &str,
    name: *const c_char,
    lookup: fn(&str) -> samplekit::Result<Entry>,
    keys: *const *const c_char,
    values: *const *const c_char,
    count: usize,
) -> Result<(&'static str, Options), Failure> {
    // SAFETY: the caller's contract (null is reported)
    let (canonical, specs) = lookup(unsafe { text(name, "name")? })?;
    // SAFETY: the caller's contract on the option arrays
    let options = unsafe { options(&format!("{what} '{canonical}'"), specs, keys, values, count)? };
    Ok((canonical, options))
}

/// `len` ≥ `needed`, or the short-buffer failure.
fn room(len: usize, needed: u128, what: &str) -> Result<(), Failure> {
    if (len as u128) < needed {
        return Err(fail(
            SkStatus::BufferTooSmall,
            format!("{what} holds {len} values, fewer than the {needed} the call writes"),
        ));
    }
    Ok(())
}

/// The message of the last call on this thread that failed (empty when none has): a
/// NUL-terminated UTF-8 string owned by samplekit, valid until the next failing call on this
/// thread.
#[no_mangle]
pub extern "C" fn samplekit_last_error() -> *const c_char {
    LAST_ERROR.with(|e| e.borrow().as_ptr())
}

/// The library's version, e.g. "0.1.0" (a static string).
#[no_mangle]
pub extern "C" fn samplekit_version() -> *const c_char {
    static VERSION: OnceLock<CString> = OnceLock::new();
    VERSION
        .get_or_init(|| CString::new(env!("CARGO_PKG_VERSION")).unwrap_or_default())
        .as_ptr()
}

/// Static NUL-terminated copies of `names`.
fn c_names(
    cell: &'static OnceLock<Vec<CString>>,
    names: impl Iterator<Item = &'static str>,
) -> &'static [CString] {
    cell.get_or_init(|| names.map(|n| CString::new(n).unwrap_or_default()).collect())
}

fn samplers_c() -> &'static [CString] {
    static NAMES: OnceLock<Vec<CString>> = OnceLock::new();
    c_names(&NAMES, sampler::samplers().iter().map(|s| s.name))
}

fn filters_c() -> &'static [CString] {
    static NAMES: OnceLock<Vec<CString>> = OnceLock::new();
    c_names(&NAMES, samplekit::filter::filters().iter().map(|s| s.name))
}

/// The number of samplers in the registry.
#[no_mangle]
pub extern "C" fn samplekit_sampler_count() -> usize {
    samplers_c().len()
}

/// The name of sampler `i` (0..samplekit_sampler_count()), a static string; null past the end.
#[no_mangle]
pub extern "C" fn samplekit_sampler_name(i: usize) -> *const c_char {
    samplers_c().get(i).map_or(std::ptr::null(), |n| n.as_ptr())
}

/// The number of filters in the registry.
#[no_mangle]
pub extern "C" fn samplekit_filter_count() -> usize {
    filters_c().len()
}

/// The name of filter `i` (0..samplekit_filter_count()), a static string; null past the end.
#[no_mangle]
pub extern "C" fn samplekit_filter_name(i: usize) -> *const c_char {
    filters_c().get(i).map_or(std::ptr::null(), |n| n.as_ptr())
}

/// Makes sampler `name` for an image of `width` × `height` pixels (1..=65536 each) with `spp`
/// samples per pixel (1..=2^24) and `seed`, with `option_count` options as key/value strings
/// (the registry's names: `samplekit samplers` lists them; `keys` and `values` may be null
/// when the count is 0). A sampler that needs a power-of-two spp rounds it up when
/// `round_spp` is nonzero and refuses it otherwise ([`samplekit_sampler_spp`] gives the spp
/// used). On success `*out` is the new sampler, to release with [`samplekit_sampler_free`].
///
/// # Safety
/// `name` is a NUL-terminated string; `keys` and `values` point to `option_count` strings
/// each; `out` points to writable storage for a pointer. Null pointers are reported.
#[no_mangle]
#[allow(clippy::too_many_arguments)] // the C signature: one argument per setting
pub unsafe extern "C" fn samplekit_sampler_new(
    name: *const c_char,
    width: u32,
    height: u32,
    spp: u32,
    seed: u64,
    keys: *const *const c_char,
    values: *const *const c_char,
    option_count: usize,
    round_spp: c_int,
    out: *mut *mut SkSampler,
) -> SkStatus {
    guard(|| {
        // SAFETY: the caller's contract (null is reported)
        let out = unsafe { arg_mut(out, "out")? };
        // SAFETY: the caller's contract on the option arrays
        let (canonical, options) =
            unsafe { named("sampler", name, sampler_entry, keys, values, option_count)? };
        let req = SamplerRequest::new(canonical, spp)
            .resolution([width, height])
            .seed(seed)
            .options(options)
            .round_spp(round_spp != 0);
        let pattern = sampler::build(&req)?;
        *out = Box::into_raw(Box::new(SkSampler {
            pattern,
            resolution: req.resolution,
        }));
        Ok(())
    })
}

/// Releases a sampler (null is ignored). Its cursors stay valid.
///
/// # Safety
/// `sampler` is null or was returned by [`samplekit_sampler_new`] and not released yet.
#[no_mangle]
pub unsafe extern "C" fn samplekit_sampler_free(sampler: *mut SkSampler) {
    if !sampler.is_null() {
        // SAFETY: made by Box::into_raw in samplekit_sampler_new, released once
        drop(unsafe { Box::from_raw(sampler) });
    }
}

/// The samples per pixel the sampler uses (after any rounding up to a power of two), into
/// `*out`.
///
/// # Safety
/// `sampler` is null or a live sampler; `out` is null or writable.
#[no_mangle]
pub unsafe extern "C" fn samplekit_sampler_spp(
    sampler: *const SkSampler,
    out: *mut u32,
) -> SkStatus {
    guard(|| {
        // SAFETY: the caller's contract (null is reported)
        let (s, out) = unsafe { (arg(sampler, "sampler")?, arg_mut(out, "out")?) };
        *out = s.pattern.spp();
        Ok(())
    })
}

/// Makes a cursor over `sampler`, at sample 0 of pixel (0, 0), dimension 2; release it with
/// [`samplekit_cursor_free`]. It shares the sampler's tables (the sampler may be released
/// first).
///
/// # Safety
/// `sampler` is null or a live sampler; `out` is null or writable.
#[no_mangle]
pub unsafe extern "C" fn samplekit_cursor_new(
    sampler: *const SkSampler,
    out: *mut *mut SkCursor,
) -> SkStatus {
    guard(|| {
        // SAFETY: the caller's contract (null is reported)
        let (s, out) = unsafe { (arg(sampler, "sampler")?, arg_mut(out, "out")?) };
        *out = Box::into_raw(Box::new(SkCursor {
            cursor: Cursor::new(s.pattern.clone(), s.resolution),
        }));
        Ok(())
    })
}

/// Releases a cursor (null is ignored).
///
/// # Safety
/// `cursor` is null or was returned by [`samplekit_cursor_new`] and not released yet.
#[no_mangle]
pub unsafe extern "C" fn samplekit_cursor_free(cursor: *mut SkCursor) {
    if !cursor.is_null() {
        // SAFETY: made by Box::into_raw in samplekit_cursor_new, released once
        drop(unsafe { Box::from_raw(cursor) });
    }
}

/// Starts sample `index` of pixel (`x`, `y`); the next `get` calls read dimensions from
/// `dimension` on (at least 2: dimensions 0 and 1 are the film position,
/// [`samplekit_get_pixel_2d`]). A pixel outside the image, an index ≥ spp or a dimension below
/// 2 is refused and leaves the cursor unchanged.
///
/// # Safety
/// `cursor` is null or a live cursor used by no other thread during the call.
#[no_mangle]
pub unsafe extern "C" fn samplekit_start_pixel_sample(
    cursor: *mut SkCursor,
    x: u32,
    y: u32,
    index: u32,
    dimension: u32,
) -> SkStatus {
    guard(|| {
        // SAFETY: the caller's contract (null is reported)
        let c = unsafe { arg_mut(cursor, "cursor")? };
        Ok(c.cursor.start_pixel_sample([x, y], index, dimension)?)
    })
}

/// Runs `f` on a cursor and writes its value.
///
/// # Safety
/// `cursor` is null or a live cursor used by no other thread; `out` is null or writable.
#[inline(always)]
unsafe fn cursor_value<T>(
    cursor: *mut SkCursor,
    out: *mut T,
    f: impl FnOnce(&mut Cursor) -> T,
) -> SkStatus {
    guard(|| {
        // SAFETY: the caller's contract (null is reported)
        let (c, out) = unsafe { (arg_mut(cursor, "cursor")?, arg_mut(out, "out")?) };
        *out = f(&mut c.cursor);
        Ok(())
    })
}

/// The next dimension of the current sample, in [0, 1), into `*out`.
///
/// # Safety
/// `cursor` is null or a live cursor used by no other thread; `out` is null or writable.
#[no_mangle]
pub unsafe extern "C" fn samplekit_get_1d(cursor: *mut SkCursor, out: *mut f32) -> SkStatus {
    // SAFETY: forwarded contract
    unsafe { cursor_value(cursor, out, Cursor::get_1d) }
}

/// The next two dimensions of the current sample, in [0, 1)², into `out[0]`, `out[1]`.
///
/// # Safety
/// `cursor` is null or a live cursor used by no other thread; `out` is null or has room for
/// two floats.
#[no_mangle]
pub unsafe extern "C" fn samplekit_get_2d(cursor: *mut SkCursor, out: *mut f32) -> SkStatus {
    // SAFETY: forwarded contract (out has room for two floats)
    unsafe { cursor_value(cursor, out as *mut [f32; 2], Cursor::get_2d) }
}

/// The film position inside the pixel of the current sample (dimensions 0 and 1), in
/// [0, 1)², into `out[0]`, `out[1]`; does not consume dimensions.
///
/// # Safety
/// As [`samplekit_get_2d`].
#[no_mangle]
pub unsafe extern "C" fn samplekit_get_pixel_2d(cursor: *mut SkCursor, out: *mut f32) -> SkStatus {
    // SAFETY: forwarded contract (out has room for two floats)
    unsafe { cursor_value(cursor, out as *mut [f32; 2], Cursor::get_pixel_2d) }
}

/// The next `count` dimensions of the current sample into `out[0..count]`, as successive
/// [`samplekit_get_2d`] calls and, for an odd count, a last [`samplekit_get_1d`] (the values
/// `samplekit_fill` and `render_samples` give from dimension 2 on).
///
/// # Safety
/// `cursor` is null or a live cursor used by no other thread; `out` is null or has room for
/// `count` floats (`out_len` of them, checked).
#[no_mangle]
pub unsafe extern "C" fn samplekit_get_nd(
    cursor: *mut SkCursor,
    count: usize,
    out: *mut f32,
    out_len: usize,
) -> SkStatus {
    guard(|| {
        // SAFETY: the caller's contract (null is reported)
        let (c, out) = unsafe { (arg_mut(cursor, "cursor")?, arg_mut(out, "out")?) };
        room(out_len, count as u128, "out")?;
        // SAFETY: out has out_len ≥ count floats
        let out = unsafe { std::slice::from_raw_parts_mut(out, count) };
        let mut pairs = out.chunks_exact_mut(2);
        for p in &mut pairs {
            p.copy_from_slice(&c.cursor.get_2d());
        }
        if let [last] = pairs.into_remainder() {
            *last = c.cursor.get_1d();
        }
        Ok(())
    })
}

/// Every sample of the `width` × `height` pixels from (`x0`, `y0`), `dims` dimensions each, on
/// the calling thread, into `out` (`out_len` floats, at least width · height · spp · dims):
/// `out[((y − y0)·width + x − x0)·spp·dims + sample·dims + dim]`, dimensions 0–1 the film
/// position and the rest as [`samplekit_get_nd`] from dimension 2. The same values as the
/// cursor calls and as Python's `render_samples`, computed a pixel and a dimension pair at a
/// time (the batch call for a tile).
///
/// # Safety
/// `sampler` is null or a live sampler; `out` is null or has room for `out_len` floats.
#[no_mangle]
#[allow(clippy::too_many_arguments)] // the C signature: a rectangle and a buffer
pub unsafe extern "C" fn samplekit_fill(
    sampler: *const SkSampler,
    x0: u32,
    y0: u32,
    width: u32,
    height: u32,
    dims: u32,
    out: *mut f32,
    out_len: usize,
) -> SkStatus {
    guard(|| {
        // SAFETY: the caller's contract (null is reported)
        let (s, out) = unsafe { (arg(sampler, "sampler")?, arg_mut(out, "out")?) };
        let needed = width as u128 * height as u128 * s.pattern.spp() as u128 * dims as u128;
        room(out_len, needed, "out")?;
        // SAFETY: out has out_len ≥ needed floats (needed fits: out_len is a usize)
        let out = unsafe { std::slice::from_raw_parts_mut(out, needed as usize) };
        Ok(sampler::fill_samples(
            s.pattern.as_ref(),
            s.resolution,
            [x0, y0],
            [width, height],
            dims,
            out,
        )?)
    })
}

/// Generates `n` points (for `poisson`, at most `n`) of pattern `name` in `d` dimensions with
/// `seed` and options as [`samplekit_sampler_new`] takes them, into `out` (`out_len` doubles,
/// at least n · d; point i at `out[i·d .. (i+1)·d]`); `*count` is the number of points written.
///
/// # Safety
/// `name` is a NUL-terminated string; the option arrays as in [`samplekit_sampler_new`];
/// `out` has room for `out_len` doubles; `count` is writable. Null pointers are reported.
#[no_mangle]
#[allow(clippy::too_many_arguments)] // the C signature: one argument per setting
pub unsafe extern "C" fn samplekit_generate(
    name: *const c_char,
    n: u64,
    d: u32,
    seed: u64,
    keys: *const *const c_char,
    values: *const *const c_char,
    option_count: usize,
    out: *mut f64,
    out_len: usize,
    count: *mut u64,
) -> SkStatus {
    guard(|| {
        // SAFETY: the caller's contract (null is reported)
        let (out, count) = unsafe { (arg_mut(out, "out")?, arg_mut(count, "count")?) };
        // SAFETY: the caller's contract on the option arrays
        let (canonical, options) =
            unsafe { named("pattern", name, pattern_entry, keys, values, option_count)? };
        room(out_len, n as u128 * d as u128, "out")?;
        let mut req = GenerateRequest::new(canonical, n, d as usize)
            .seed(seed)
            .options(options);
        // the caller's buffer is already there: the output may be as large
        req.memory_limit = req.memory_limit.max(out_len as u64 * 8);
        let set = samplekit::generate(&req)?;
        // SAFETY: out has out_len ≥ n·d ≥ set.data.len() doubles
        let out = unsafe { std::slice::from_raw_parts_mut(out, set.data.len()) };
        out.copy_from_slice(&set.data);
        *count = set.n as u64;
        Ok(())
    })
}

/// Makes filter `name` with options as [`samplekit_sampler_new`] takes them (e.g. `radius`,
/// `sigma`, `b`, `c`, `tau`); release it with [`samplekit_filter_free`].
///
/// # Safety
/// As [`samplekit_sampler_new`] for `name` and the options; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn samplekit_filter_new(
    name: *const c_char,
    keys: *const *const c_char,
    values: *const *const c_char,
    option_count: usize,
    out: *mut *mut SkFilter,
) -> SkStatus {
    guard(|| {
        // SAFETY: the caller's contract (null is reported)
        let out = unsafe { arg_mut(out, "out")? };
        // SAFETY: the caller's contract on the option arrays
        let (canonical, options) =
            unsafe { named("filter", name, filter_entry, keys, values, option_count)? };
        let filter = Filter::new(canonical, &options)?;
        *out = Box::into_raw(Box::new(SkFilter { filter }));
        Ok(())
    })
}

/// Releases a filter (null is ignored).
///
/// # Safety
/// `filter` is null or was returned by [`samplekit_filter_new`] and not released yet.
#[no_mangle]
pub unsafe extern "C" fn samplekit_filter_free(filter: *mut SkFilter) {
    if !filter.is_null() {
        // SAFETY: made by Box::into_raw in samplekit_filter_new, released once
        drop(unsafe { Box::from_raw(filter) });
    }
}

/// Runs `f` on a filter and writes its value.
///
/// # Safety
/// `filter` is null or live; `out` is null or writable.
unsafe fn filter_value<T>(
    filter: *const SkFilter,
    out: *mut T,
    f: impl FnOnce(&Filter) -> T,
) -> SkStatus {
    guard(|| {
        // SAFETY: the caller's contract (null is reported)
        let (flt, out) = unsafe { (arg(filter, "filter")?, arg_mut(out, "out")?) };
        *out = f(&flt.filter);
        Ok(())
    })
}

/// The filter's radius in pixels (its support is [−r, r]²), into `*out`.
///
/// # Safety
/// `filter` is null or live; `out` is null or writable.
#[no_mangle]
pub unsafe extern "C" fn samplekit_filter_radius(
    filter: *const SkFilter,
    out: *mut f64,
) -> SkStatus {
    // SAFETY: forwarded contract
    unsafe { filter_value(filter, out, Filter::radius) }
}

/// The integral of the filter over its support, into `*out`.
///
/// # Safety
/// `filter` is null or live; `out` is null or writable.
#[no_mangle]
pub unsafe extern "C" fn samplekit_filter_integral(
    filter: *const SkFilter,
    out: *mut f64,
) -> SkStatus {
    // SAFETY: forwarded contract
    unsafe { filter_value(filter, out, Filter::integral) }
}

/// The filter's value at offset (`x`, `y`) pixels from the pixel centre, into `*out`.
///
/// # Safety
/// `filter` is null or live; `out` is null or writable.
#[no_mangle]
pub unsafe extern "C" fn samplekit_filter_evaluate(
    filter: *const SkFilter,
    x: f64,
    y: f64,
    out: *mut f64,
) -> SkStatus {
    // SAFETY: forwarded contract
    unsafe { filter_value(filter, out, |f| f.evaluate(x, y)) }
}

/// Importance-samples the filter with `u0`, `u1` in [0, 1) (pbrt's `Filter::Sample`): the
/// offset and weight f/p, into `*out`.
///
/// # Safety
/// `filter` is null or live; `out` is null or writable.
#[no_mangle]
pub unsafe extern "C" fn samplekit_filter_sample(
    filter: *const SkFilter,
    u0: f64,
    u1: f64,
    out: *mut SkFilterSample,
) -> SkStatus {
    for (name, u) in [("u0", u0), ("u1", u1)] {
        if !(0.0..1.0).contains(&u) {
            set_last_error(&format!("{name} = {u} is out of range: 0 <= u < 1"));
            return SkStatus::InvalidArgument;
        }
    }
    // SAFETY: forwarded contract
    unsafe {
        filter_value(filter, out, |f| {
            let s = f.sample([u0, u1]);
            SkFilterSample {
                x: s.offset[0],
                y: s.offset[1],
                weight: s.weight,
            }
        })
    }
}

/// The shipped reference image of the path-traced Cornell box (samplekit's `cornell` scene:
/// box filter, 2 × 16384 spp, RMS standard error 1.5e-4): linear RGB floats, row-major and
/// interleaved, into `out` (`out_len` ≥ width · height · 3 floats; 64 × 64 × 3), and its size
/// into `*width`, `*height`.
///
/// # Safety
/// `out` has room for `out_len` floats; `width` and `height` are writable. Null pointers are
/// reported.
#[no_mangle]
pub unsafe extern "C" fn samplekit_cornell_reference(
    out: *mut f32,
    out_len: usize,
    width: *mut u32,
    height: *mut u32,
) -> SkStatus {
    guard(|| {
        // SAFETY: the caller's contract (null is reported)
        let (out, width, height) = unsafe {
            (
                arg_mut(out, "out")?,
                arg_mut(width, "width")?,
                arg_mut(height, "height")?,
            )
        };
        let image = samplekit::scene::cornell::reference()?;
        room(out_len, image.data.len() as u128, "out")?;
        // SAFETY: out has out_len ≥ image.data.len() floats
        unsafe { std::slice::from_raw_parts_mut(out, image.data.len()) }
            .copy_from_slice(&image.data);
        (*width, *height) = (image.width, image.height);
        Ok(())
    })
}
