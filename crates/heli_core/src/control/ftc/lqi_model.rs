//! The fault-tolerant LQ servo's design model (`docs/ftc-machine.md`, "C2"):
//! the plant linearised at level hover with its rotors and amplifiers,
//! `s = [x1, x2, f, va, d]` (angles, rates, thrusts, amplifier voltages, an
//! acceleration disturbance), input the amplifier command v:
//! `x2' = -k x1 - d x2 + B0 f + d`, `f' = pole (gain va - f)`,
//! `va' = (v - va) / amp_tau`, `d' = 0` (deviations from the operating
//! point). `heli.design.ftlqr` designs on it (the first 8 states, and all 10
//! for the Kalman filter); the core discretises it with a zero-order hold
//! ([`zoh`]) for the filter's time update.

use nalgebra::SMatrix;

use crate::control::ftc::thrust::ThrustModel;
use crate::model::plant::PlantParams;

/// The design model's states.
pub const STATES: usize = 10;
/// A matrix of the design model.
pub type Square = SMatrix<f64, STATES, STATES>;
pub type Input = SMatrix<f64, STATES, 2>;

/// `(A, B)` of the continuous design model (module docs).
pub fn continuous(model: &PlantParams, thrust: &ThrustModel) -> (Square, Input) {
    let hover = model.terms(&nalgebra::Vector4::zeros());
    let (d, k) = model.linear_part();
    let mut a = Square::zeros();
    let mut b = Input::zeros();
    for j in 0..2 {
        a[(j, 2 + j)] = 1.0;
        a[(2 + j, j)] = -k[j];
        a[(2 + j, 2 + j)] = -d[j];
        a[(2 + j, 4)] = hover.b[(j, 0)];
        a[(2 + j, 5)] = hover.b[(j, 1)];
        a[(2 + j, 8 + j)] = 1.0;
        a[(4 + j, 4 + j)] = -thrust.pole[j];
        a[(4 + j, 6 + j)] = thrust.pole[j] * thrust.gain[j];
        a[(6 + j, 6 + j)] = -1.0 / thrust.amp_tau;
        b[(6 + j, j)] = 1.0 / thrust.amp_tau;
    }
    (a, b)
}

/// The zero-order hold of `x' = A x + B u` over `period`: `(Phi, Gamma)`,
/// from the exponential of `[[A, B], [0, 0]] period`.
pub fn zoh(a: &Square, b: &Input, period: f64) -> (Square, Input) {
    let mut m = SMatrix::<f64, 12, 12>::zeros();
    m.fixed_view_mut::<STATES, STATES>(0, 0).copy_from(&(a * period));
    m.fixed_view_mut::<STATES, 2>(0, STATES).copy_from(&(b * period));
    let e = expm(&m);
    (e.fixed_view::<STATES, STATES>(0, 0).into_owned(), e.fixed_view::<STATES, 2>(0, STATES).into_owned())
}

/// The matrix exponential by scaling and squaring: the Taylor series to
/// order 18 of `M / 2^s`, `|M / 2^s|_1 <= 1/2` (truncation below 1e-22),
/// squared s times.
pub fn expm<const D: usize>(m: &SMatrix<f64, D, D>) -> SMatrix<f64, D, D> {
    let norm = (0..D).map(|c| m.column(c).abs().sum()).fold(0.0, f64::max);
    let squarings = if norm > 0.5 { (norm / 0.5).log2().ceil() as i32 } else { 0 };
    let scaled = m / 2f64.powi(squarings);
    let mut sum = SMatrix::<f64, D, D>::identity();
    let mut term = SMatrix::<f64, D, D>::identity();
    for n in 1..=18 {
        term = term * scaled / n as f64;
        sum += term;
    }
    for _ in 0..squarings {
        sum = sum * sum;
    }
    sum
}
