//! Memory: the default limit of one operation, and allocations that fail with an error
//! instead of aborting the process. Every buffer whose size a caller chooses is checked against
//! the limit before it is made ([`check`]), then allocated with these functions.

use crate::error::{Error, Result};

/// The default memory limit of one operation: half of the memory this process may use, the
/// least of the physical memory, the address-space limit (`ulimit -v`, RLIMIT_AS) and the
/// cgroup's `memory.max` (containers). Where none can be read (not Linux): 8 GiB. Read once.
pub fn default_memory_limit() -> u64 {
    static LIMIT: std::sync::OnceLock<u64> = std::sync::OnceLock::new();
    *LIMIT.get_or_init(|| usable_memory().map_or(8 << 30, |m| m / 2))
}

#[cfg(target_os = "linux")]
fn usable_memory() -> Option<u64> {
    // SAFETY: sysconf and getrlimit only read process-wide values into the locals given
    let (pages, page, rlimit) = unsafe {
        let mut r = libc::rlimit {
            rlim_cur: 0,
            rlim_max: 0,
        };
        let rl =
            if libc::getrlimit(libc::RLIMIT_AS, &mut r) == 0 && r.rlim_cur != libc::RLIM_INFINITY {
                Some(r.rlim_cur)
            } else {
                None
            };
        (
            libc::sysconf(libc::_SC_PHYS_PAGES),
            libc::sysconf(libc::_SC_PAGESIZE),
            rl,
        )
    };
    let physical = (pages > 0 && page > 0).then(|| pages as u64 * page as u64);
    let cgroup = std::fs::read_to_string("/sys/fs/cgroup/memory.max")
        .ok()
        .and_then(|t| t.trim().parse::<u64>().ok());
    [physical, rlimit, cgroup].into_iter().flatten().min()
}

#[cfg(not(target_os = "linux"))]
fn usable_memory() -> Option<u64> {
    None
}

/// `Ok` if the output's `needed` bytes fit in `limit`, else [`Error::MemoryLimit`].
pub fn check(needed: u128, limit: u64) -> Result<()> {
    check_for("the output", needed, limit, ASK_LESS)
}

/// The hint of an operation whose caller sets the limit.
pub const ASK_LESS: &str = "raise memory_limit or ask for less";

/// `Ok` if `needed` bytes (for `what`, named in the error with `hint`) fit in `limit`, else
/// [`Error::MemoryLimit`].
pub fn check_for(what: &str, needed: u128, limit: u64, hint: &'static str) -> Result<()> {
    if needed > limit as u128 || needed > isize::MAX as u128 {
        return Err(Error::MemoryLimit {
            what: what.to_string(),
            hint,
            needed,
            limit,
        });
    }
    Ok(())
}

/// [`check_for`] of a byte count computed in floating point (an estimate, possibly huge or
/// infinite).
pub fn check_estimate(what: &str, needed: f64, limit: u64, hint: &'static str) -> Result<()> {
    let needed = if needed.is_finite() {
        needed.max(0.0).ceil().min(u128::MAX as f64) as u128
    } else {
        u128::MAX
    };
    check_for(what, needed, limit, hint)
}

fn out_of_memory<T>(len: usize) -> Error {
    Error::OutOfMemory {
        needed: len as u128 * std::mem::size_of::<T>() as u128,
    }
}

/// An empty vector with room for `len` values, or [`Error::OutOfMemory`] when the system
/// cannot give it.
pub fn try_vec<T>(len: usize) -> Result<Vec<T>> {
    let mut v = Vec::new();
    v.try_reserve_exact(len)
        .map_err(|_| out_of_memory::<T>(len))?;
    Ok(v)
}

/// Numbers whose all-zero bit pattern is zero.
pub trait Zero: Copy {}
impl Zero for f64 {}
impl Zero for f32 {}
impl Zero for u16 {}
impl Zero for u32 {}
impl Zero for u64 {}

/// `len` zeros (from the allocator's zeroed pages: no pass over the memory), or
/// [`Error::OutOfMemory`].
pub fn try_zeroed<T: Zero>(len: usize) -> Result<Vec<T>> {
    if len == 0 || std::mem::size_of::<T>() == 0 {
        return Ok(Vec::new());
    }
    let layout = std::alloc::Layout::array::<T>(len).map_err(|_| out_of_memory::<T>(len))?;
    // SAFETY: the layout has a non-zero size (len > 0, T not zero-sized); a null pointer (the
    // system refused) is answered with an error. A non-null one points to `len` zeroed `T`s
    // (all-zero bits are a valid zero of every `Zero` type) allocated by the global allocator
    // with the layout of a `[T; len]`, which is what `Vec::from_raw_parts` requires; the
    // vector takes ownership of it.
    unsafe {
        let ptr = std::alloc::alloc_zeroed(layout) as *mut T;
        if ptr.is_null() {
            return Err(out_of_memory::<T>(len));
        }
        Ok(Vec::from_raw_parts(ptr, len, len))
    }
}
