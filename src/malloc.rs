//! glibc's malloc arenas under an address-space limit.
//!
//! glibc gives threads their own malloc arenas (up to 8 per core), each reserving 64 MiB of
//! address space (128 MiB while it is being aligned). Under `ulimit -v` (`RLIMIT_AS`) these
//! reservations fail, and glibc retries one on nearly every allocation of a worker thread: a
//! sweep under `ulimit -v 100000` spent most of its time in failed `mmap` calls. So when the
//! address space is limited, and `MALLOC_ARENA_MAX` is not set (it is honoured as given),
//! the arena count is capped at start-up, before any thread exists, to one per 256 MiB of
//! the limit (at least 1: every thread then shares the main heap). Without a limit nothing
//! changes. See docs/sweeps.md, "Memory limits".

/// Address space per arena allowed under a limit (bytes): two arena reservations of 128 MiB.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
const BYTES_PER_ARENA: u64 = 256 << 20;

/// The arena cap for an address-space limit of `limit` bytes.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
fn arenas_for(limit: u64) -> i32 {
    i32::try_from((limit / BYTES_PER_ARENA).max(1)).unwrap_or(i32::MAX)
}

/// Caps glibc's arena count when `RLIMIT_AS` is finite (see the module docs). Call first in
/// `main`.
pub fn cap_arenas() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        if std::env::var_os("MALLOC_ARENA_MAX").is_some() {
            return;
        }
        let mut lim = libc::rlimit {
            rlim_cur: 0,
            rlim_max: 0,
        };
        // SAFETY: getrlimit writes one `rlimit` into the valid, exclusively borrowed `lim`.
        let ok = unsafe { libc::getrlimit(libc::RLIMIT_AS, &mut lim) } == 0;
        if !ok || lim.rlim_cur == libc::RLIM_INFINITY {
            return;
        }
        // SAFETY: mallopt only sets a malloc parameter; called before any thread exists.
        unsafe {
            libc::mallopt(libc::M_ARENA_MAX, arenas_for(lim.rlim_cur));
        }
    }
}

#[cfg(all(test, target_os = "linux", target_env = "gnu"))]
mod tests {
    use super::*;

    #[test]
    fn a_tight_limit_leaves_one_arena_and_a_loose_one_several() {
        assert_eq!(arenas_for(100_000 * 1024), 1, "ulimit -v 100000");
        assert_eq!(arenas_for(255 << 20), 1);
        assert_eq!(arenas_for(1 << 30), 4, "1 GiB");
        assert_eq!(arenas_for(u64::MAX), i32::MAX);
    }
}
