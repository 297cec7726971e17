//! Where an integration step must end: the time events (the fault instant
//! Tf) and the instants at which the command crosses a corner of the
//! saturation or of the dead zone (8). Between two events the closed loop's
//! vector field is smooth, so a step that ends on each keeps the
//! integrator's order (`docs/model.md`, "Integration events").

/// Corner crossings one step may locate before it gives up locating and
/// takes the rest of the step as it is (a command that chatters on a corner).
pub const MAX_CROSSINGS_PER_STEP: usize = 8;

/// The instant (in [0, 1], a fraction of the step) at which `g` changes sign,
/// by the Illinois variant of regula falsi, given `g(0) = g0 >= 0 > g(1) = g1`.
/// Returns the end of the final bracket on the negative side, so that the
/// state there lies just past the crossing. `tol` is the width of the final
/// bracket.
pub fn crossing(mut g: impl FnMut(f64) -> f64, g0: f64, g1: f64, tol: f64) -> f64 {
    let (mut a, mut fa, mut b, mut fb) = (0.0_f64, g0.max(0.0), 1.0_f64, g1);
    let mut side = 0i8;
    for _ in 0..60 {
        if b - a <= tol {
            break;
        }
        let mut c = b - fb * (b - a) / (fb - fa);
        if !(c > a && c < b) {
            c = 0.5 * (a + b);
        }
        let fc = g(c);
        if fc >= 0.0 {
            a = c;
            fa = fc;
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        } else {
            b = c;
            fb = fc;
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        }
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_root_of_a_smooth_function_from_the_negative_side() {
        let mut calls = 0;
        let root = 0.3_f64.sqrt();
        let t = crossing(
            |x| {
                calls += 1;
                root * root - x * x
            },
            root * root,
            root * root - 1.0,
            1e-13,
        );
        assert!(t >= root && t - root <= 1e-13, "{t} vs {root}");
        assert!(calls <= 12, "{calls} evaluations");
    }

    #[test]
    fn finds_the_kink_of_a_piecewise_linear_function() {
        let t = crossing(|x| (0.7 - x).min(2.0 * (0.7 - x)), 0.7, -0.6, 1e-12);
        assert!(t >= 0.7 && t - 0.7 <= 1e-12, "{t}");
    }
}
