//! The numerical ground floor: integrators and the hot loops, knowing nothing
//! of the helicopter.
//! - [`ode`]: the fixed-step classical RK4 and the state trait it steps;
//! - [`dp5`]: the Dormand–Prince 5(4) pair with error control and dense output;
//! - [`events`]: where a step must end (a sign change located by regula falsi);
//! - [`kernels`]: the loops compiled per instruction set and chosen at run
//!   time, with their vectorised exponential ([`kernels::fastexp`]).

pub mod dp5;
pub mod events;
pub mod kernels;
pub mod ode;
