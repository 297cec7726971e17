//! The C kernel of `kernel.c` (the networks and laws of one closed-loop RK4
//! step, 256 + 256 nodes), and the thread's CPU clock, behind a safe
//! interface for `benches/core.rs`.
#![allow(unsafe_code)]

extern "C" {
    fn heli_kernel_init();
    fn heli_kernel_rk4_steps(steps: std::ffi::c_ulong, h: f64) -> f64;
    fn heli_thread_cpu_seconds() -> f64;
}

/// Set the kernel's centres and weights (once, before [`rk4_steps`]).
pub fn init() {
    // SAFETY: the C side only writes its own static buffers.
    unsafe { heli_kernel_init() }
}

/// `steps` RK4 steps of `h`; returns a checksum (to keep the work alive).
pub fn rk4_steps(steps: u64, h: f64) -> f64 {
    // SAFETY: the C side reads and writes only its own static buffers.
    unsafe { heli_kernel_rk4_steps(steps as std::ffi::c_ulong, h) }
}

/// The CPU time (s) of the calling thread: a clock that other processes
/// sharing the cores do not advance.
pub fn thread_cpu_seconds() -> f64 {
    // SAFETY: clock_gettime on a local timespec.
    unsafe { heli_thread_cpu_seconds() }
}
