//! The plant alone, open loop: (1)-(7) with its rotors under a voltage
//! sequence applied directly, stepped by RK4.

use crate::integrate::ode::Rk4;
use crate::linalg::{Vec2, Vec4};
use crate::model::plant::{PlantParams, PlantState};

/// The plant alone (with its rotors, `[plant.rotor]`) under a voltage
/// sequence applied directly (no actuator):
/// `u` holds n rows of 2, each held over one RK4 step of `dt`; `out` receives
/// n + 1 rows of 4, starting with `x0`.
pub fn open_loop(plant: &PlantParams, x0: &Vec4, u: &[f64], dt: f64, out: &mut [f64]) {
    let n = u.len() / 2;
    assert_eq!(out.len(), 4 * (n + 1), "open_loop: out must hold n + 1 rows of 4");
    // The rotors of [plant.rotor] start at rest (constant when off).
    let mut p = PlantState::at_rest(*x0);
    let mut rk = Rk4::new(&p);
    out[..4].copy_from_slice(p.x.as_slice());
    for i in 0..n {
        let o = Vec2::new(u[2 * i], u[2 * i + 1]);
        rk.step(
            |_, y: &PlantState, dy: &mut PlantState| *dy = y.derivative(plant, &o),
            i as f64 * dt,
            &mut p,
            dt,
            false,
        );
        out[4 * (i + 1)..4 * (i + 2)].copy_from_slice(p.x.as_slice());
    }
}
