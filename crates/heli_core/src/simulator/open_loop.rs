//! The plant alone, open loop: (1)-(7) with its rotors under a voltage
//! sequence applied directly, stepped by RK4.

use crate::integrate::ode::Rk4;
use crate::linalg::{Vec2, Vec4};
use crate::model::plant::{PlantParams, PlantState};

/// The plant alone (with its rotors, `[plant.rotor]`) under a voltage
/// sequence applied directly (no actuator):
/// `u` holds n rows of 2, each held over one RK4 step of `dt`; `out` receives
/// n + 1 rows of 4, starting with `x0`. `rotor`, when given, receives n + 1
/// rows of 4: the two rotor speeds (rad/s) and the two armature currents (A)
/// of [`crate::model::rotor::RotorConfig::speed`] and `current`, each row
/// under the voltage of the step that starts there (the last under the last
/// voltage). Returns the number of rows written: n + 1, or the row of the
/// first non-finite state (whose row is still written), where the run stops.
pub fn open_loop(
    plant: &PlantParams,
    x0: &Vec4,
    u: &[f64],
    dt: f64,
    out: &mut [f64],
    mut rotor: Option<&mut [f64]>,
) -> usize {
    let n = u.len() / 2;
    assert_eq!(out.len(), 4 * (n + 1), "open_loop: out must hold n + 1 rows of 4");
    if let Some(r) = rotor.as_deref() {
        assert_eq!(r.len(), 4 * (n + 1), "open_loop: rotor must hold n + 1 rows of 4");
    }
    // The rotors of [plant.rotor] start at rest (constant when off).
    let mut p = PlantState::at_rest(*x0);
    let mut rk = Rk4::new(&p);
    out[..4].copy_from_slice(p.x.as_slice());
    let voltage = |i: usize| Vec2::new(u[2 * i], u[2 * i + 1]);
    for i in 0..n {
        let o = voltage(i);
        if let Some(r) = rotor.as_deref_mut() {
            write_rotor(plant, &p, &o, &mut r[4 * i..4 * (i + 1)]);
        }
        rk.step(
            |_, y: &PlantState, dy: &mut PlantState| *dy = y.derivative(plant, &o),
            i as f64 * dt,
            &mut p,
            dt,
            false,
        );
        out[4 * (i + 1)..4 * (i + 2)].copy_from_slice(p.x.as_slice());
        if !(p.x.iter().all(|v| v.is_finite()) && p.r.iter().all(|v| v.is_finite())) {
            return i + 2;
        }
    }
    if let Some(r) = rotor {
        let o = if n == 0 { Vec2::zeros() } else { voltage(n - 1) };
        write_rotor(plant, &p, &o, &mut r[4 * n..4 * (n + 1)]);
    }
    n + 1
}

/// One row of the rotors' speeds and currents at `p` under `o`.
fn write_rotor(plant: &PlantParams, p: &PlantState, o: &Vec2, row: &mut [f64]) {
    let r = &plant.rotor;
    let w = r.speed(&p.r, &r.output(&p.r, o));
    let i = r.current(&p.r);
    row.copy_from_slice(&[w[0], w[1], i[0], i[1]]);
}
