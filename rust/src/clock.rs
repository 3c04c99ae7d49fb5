//! CPU-time clock of the calling thread, for the per-encounter cost figures.
//!
//! Wall time counts whatever else the machine does while an encounter runs: a paused process,
//! another job on the same core. The CPU time of the thread that runs the encounter does not,
//! and equals its wall time on a dedicated core. Monte Carlo encounters run on one thread (their
//! SD solves are sequential), so this clock covers all of their work. Informative only: like
//! the wall time it is not part of the result.

/// Seconds of CPU time consumed by the calling thread so far (`CLOCK_THREAD_CPUTIME_ID`), or NaN
/// where the platform has no such clock.
#[cfg(unix)]
pub fn thread_cpu_seconds() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; the clock id is a constant of the platform.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    if rc != 0 {
        return f64::NAN;
    }
    ts.tv_sec as f64 + 1e-9 * ts.tv_nsec as f64
}

/// Seconds of CPU time consumed by the calling thread so far: NaN (no thread clock here).
#[cfg(not(unix))]
pub fn thread_cpu_seconds() -> f64 {
    f64::NAN
}

/// Measures the CPU time of the calling thread from its creation.
#[derive(Clone, Copy, Debug)]
pub struct CpuTimer(f64);

impl CpuTimer {
    /// Start measuring now.
    pub fn start() -> Self {
        Self(thread_cpu_seconds())
    }

    /// CPU seconds of this thread since [`CpuTimer::start`] (NaN without a thread clock).
    pub fn elapsed(&self) -> f64 {
        thread_cpu_seconds() - self.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::{Duration, Instant};

    #[cfg(unix)]
    #[test]
    fn counts_work_not_sleep() {
        // Busy work is counted; sleeping is not (the sleep is 10x the busy spell, so a clock
        // that counted wall time would read at least 0.2 s).
        let t = CpuTimer::start();
        let w = Instant::now();
        let mut x = 0u64;
        while w.elapsed() < Duration::from_millis(20) {
            x = std::hint::black_box(x.wrapping_mul(6364136223846793005).wrapping_add(1));
        }
        let busy = t.elapsed();
        std::thread::sleep(Duration::from_millis(200));
        let total = t.elapsed();
        assert!(busy > 0.005, "busy spell read {busy} s");
        assert!(total - busy < 0.05, "sleep counted: {} s", total - busy);
        assert!(total < 0.15, "{total} s");
    }
}
