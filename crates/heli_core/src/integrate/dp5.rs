//! The Dormand–Prince 5(4) pair (Dormand & Prince 1980; Hairer, Nørsett &
//! Wanner, *Solving ODEs I*, II.5): seven stages, the last one at the new
//! point (FSAL: it is the next step's first), a fourth-order error estimate,
//! and Shampine's fourth-order continuous extension for dense output. The
//! buffers are boxed and allocated once; a step never allocates.

use crate::linalg::Vec4;

/// A state viewed as `P` contiguous parts of f64, for the pair's
/// one-pass linear combinations (the weights matrices are most of it).
/// Part by part, not as an array of all P: an array of slices rebuilt for
/// every stage and read back at once stalls on its own stores.
pub trait Flat<const P: usize>: Clone {
    /// Part `p` (< P).
    fn part(&self, p: usize) -> &[f64];
    fn part_mut(&mut self, p: usize) -> &mut [f64];
}

impl Flat<1> for Vec4 {
    fn part(&self, _: usize) -> &[f64] {
        self.as_slice()
    }
    fn part_mut(&mut self, _: usize) -> &mut [f64] {
        self.as_mut_slice()
    }
}

/// Nodes c_i of the stages.
pub const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];

/// Stage coefficients a_ij (row i, j < i).
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0],
    [9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0, 0.0],
    [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0],
];

/// b - b_hat: the fifth-order weights less the embedded fourth-order ones.
const E: [f64; 7] =
    [71.0 / 57600.0, 0.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0, 22.0 / 525.0, -1.0 / 40.0];

/// The continuous extension: `y(t + theta h) = y0 + h sum_i b_i(theta) k_i`,
/// `b_i(theta) = sum_j D[i][j] theta^(j+1)` (D as in SciPy's RK45; at
/// theta = 1 it gives the fifth-order weights, tested below).
const D: [[f64; 4]; 7] = [
    [1.0, -8048581381.0 / 2820520608.0, 8663915743.0 / 2820520608.0, -12715105075.0 / 11282082432.0],
    [0.0, 0.0, 0.0, 0.0],
    [0.0, 131558114200.0 / 32700410799.0, -68118460800.0 / 10900136933.0, 87487479700.0 / 32700410799.0],
    [0.0, -1754552775.0 / 470086768.0, 14199869525.0 / 1410260304.0, -10690763975.0 / 1880347072.0],
    [0.0, 127303824393.0 / 49829197408.0, -318862633887.0 / 49829197408.0, 701980252875.0 / 199316789632.0],
    [0.0, -282668133.0 / 205662961.0, 2019193451.0 / 616988883.0, -1453857185.0 / 822651844.0],
    [0.0, 40617522.0 / 29380423.0, -110615467.0 / 29380423.0, 69997945.0 / 29380423.0],
];

/// The stages that the solution (b = A[6], k7 aside), the error estimate
/// and the continuous extension weight: all but k2, whose weight is zero in
/// each (tested below).
const WEIGHTED: [usize; 6] = [0, 2, 3, 4, 5, 6];

/// `y = base + h sum_j c_j k_j` over every part, in one pass.
#[inline]
pub fn lincomb<S: Flat<P>, const P: usize, const K: usize>(y: &mut S, base: &S, h: f64, c: [f64; K], k: [&S; K]) {
    for p in 0..P {
        crate::integrate::kernels::lincomb(y.part_mut(p), base.part(p), h, c, k.map(|s| s.part(p)));
    }
}

/// Tolerances of the step control: a component's error is scaled by
/// `atol + rtol max(|y0|, |y1|)`, and the step's error is the largest
/// scaled error over all components (every state is held to them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    pub rtol: f64,
    pub atol: f64,
}

/// The stages and scratch states of the pair.
#[derive(Debug, Clone)]
pub struct Dp5<S, const P: usize> {
    k: [Box<S>; 7],
    y_new: Box<S>,
    tmp: Box<S>,
}

impl<S: Flat<P>, const P: usize> Dp5<S, P> {
    pub fn new(like: &S) -> Self {
        let b = || Box::new(like.clone());
        Self { k: [b(), b(), b(), b(), b(), b(), b()], y_new: b(), tmp: b() }
    }

    /// The first stage's buffer, f(t, y), filled by the caller before [`Dp5::attempt`].
    pub fn k1_mut(&mut self) -> &mut S {
        &mut self.k[0]
    }

    /// Make the last stage the next step's first (FSAL), a pointer swap.
    pub fn reuse_last_stage(&mut self) {
        self.k.swap(0, 6);
    }

    /// Swap the accepted new point into `y` (the old point goes to scratch).
    pub fn take_y_new(&mut self, y: &mut Box<S>) {
        std::mem::swap(&mut self.y_new, y);
    }

    /// One attempt from (t, y) over h with k1 = f(t, y) in place: the other
    /// stages, the new point and its scaled error (accept when <= 1). Each
    /// combination takes only the stages it weights: stage i the i before it,
    /// the new point and the error all but k2 (its weights are zero).
    pub fn attempt<F: FnMut(f64, &S, &mut S)>(&mut self, mut f: F, t: f64, y: &S, h: f64, tol: Tolerance) -> f64 {
        self.stage::<1, F>(&mut f, t, y, h);
        self.stage::<2, F>(&mut f, t, y, h);
        self.stage::<3, F>(&mut f, t, y, h);
        self.stage::<4, F>(&mut f, t, y, h);
        self.stage::<5, F>(&mut f, t, y, h);
        {
            // WEIGHTED less k7, which is the new point's own derivative.
            let b: [f64; 5] = std::array::from_fn(|j| A[6][WEIGHTED[j]]);
            let ks: [&S; 5] = std::array::from_fn(|j| &*self.k[WEIGHTED[j]]);
            lincomb(&mut *self.y_new, y, h, b, ks);
        }
        f(t + h, &self.y_new, &mut self.k[6]);
        self.error(y, h, tol)
    }

    /// Stage I (1..=5): its point from the I stages before it, then f there.
    #[inline]
    fn stage<const I: usize, F: FnMut(f64, &S, &mut S)>(&mut self, f: &mut F, t: f64, y: &S, h: f64) {
        let (done, rest) = self.k.split_at_mut(I);
        let ks: [&S; I] = std::array::from_fn(|j| &*done[j]);
        let a: [f64; I] = std::array::from_fn(|j| A[I][j]);
        lincomb(&mut *self.tmp, y, h, a, ks);
        f(t + C[I] * h, &self.tmp, &mut rest[0]);
    }

    fn error(&self, y: &S, h: f64, tol: Tolerance) -> f64 {
        let ks: [&S; 6] = WEIGHTED.map(|j| &*self.k[j]);
        let e: [f64; 6] = WEIGHTED.map(|j| E[j]);
        let tol = [tol.rtol, tol.atol];
        let worst = (0..P)
            .map(|p| {
                let k = ks.map(|s| s.part(p));
                crate::integrate::kernels::scaled_error(y.part(p), self.y_new.part(p), h, e, k, tol)
            })
            .fold(0.0_f64, f64::max);
        if worst.is_nan() {
            f64::INFINITY
        } else {
            worst
        }
    }

    /// The dense output of the last accepted step from `y0` over h at
    /// `t + theta h` into `out` (theta in [0, 1]).
    pub fn dense(&self, y0: &S, h: f64, theta: f64, out: &mut S) {
        let powers = [theta, theta * theta, theta * theta * theta, theta * theta * theta * theta];
        let b: [f64; 6] = WEIGHTED.map(|i| (0..4).map(|j| D[i][j] * powers[j]).sum());
        let ks: [&S; 6] = WEIGHTED.map(|j| &*self.k[j]);
        lincomb(out, y0, h, b, ks);
    }
}

/// The PI step-size controller (Gustafsson; Hairer II.4 with beta = 0.04):
/// the next step from the accepted error `err` and the previous one.
pub fn next_step(h: f64, err: f64, err_prev: f64, rejected_before: bool) -> f64 {
    const BETA: f64 = 0.04;
    const ALPHA: f64 = 0.2 - 0.75 * BETA;
    let err = err.max(1e-10);
    let fac = 0.9 * err.powf(-ALPHA) * err_prev.max(1e-4).powf(BETA);
    let fac = fac.clamp(0.2, if rejected_before { 1.0 } else { 10.0 });
    h * fac
}

/// The smaller step after a rejected attempt with error `err` (> 1).
pub fn retry_step(h: f64, err: f64) -> f64 {
    let fac = if err.is_finite() { (0.9 * err.powf(-0.2)).max(0.2) } else { 0.2 };
    h * fac
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The combinations skip the stages outside WEIGHTED and the zero
    /// entries above the diagonal.
    #[test]
    fn the_skipped_weights_are_zero() {
        for i in (0..7).filter(|i| !WEIGHTED.contains(i)) {
            assert_eq!(A[6].get(i).copied().unwrap_or(0.0), 0.0, "b{i}");
            assert_eq!(E[i], 0.0, "e{i}");
            assert!(D[i].iter().all(|&d| d == 0.0), "d{i}");
        }
        for (i, row) in A.iter().enumerate() {
            assert!(row[i.min(6)..].iter().all(|&a| a == 0.0), "row {i}");
        }
    }

    #[test]
    fn the_dense_output_ends_on_the_fifth_order_weights() {
        for i in 0..7 {
            let b1: f64 = D[i].iter().sum();
            assert!((b1 - A[6].get(i).copied().unwrap_or(0.0)).abs() < 1e-15, "row {i}: {b1}");
        }
        // Each stage row sums to its node.
        for i in 1..7 {
            let s: f64 = A[i].iter().sum();
            assert!((s - C[i]).abs() < 1e-14, "row {i}");
        }
    }

    /// x' = A x, a damped oscillator pair: order 5 on fixed steps.
    #[test]
    fn fifth_order_on_a_linear_system() {
        let f = |_t: f64, y: &Vec4, dy: &mut Vec4| {
            *dy = Vec4::new(y[1], -4.0 * y[0] - 0.3 * y[1], y[3], -y[2] + 0.1 * y[0]);
        };
        let solve = |n: usize| {
            let mut y = Box::new(Vec4::new(1.0, 0.0, 0.5, -0.2));
            let mut dp = Dp5::new(&*y);
            let h = 2.0 / n as f64;
            let tol = Tolerance { rtol: 1.0, atol: 1.0 };
            for i in 0..n {
                let t = i as f64 * h;
                f(t, &y, dp.k1_mut());
                dp.attempt(f, t, &y, h, tol);
                dp.take_y_new(&mut y);
            }
            *y
        };
        let exact = solve(4096);
        let e1 = (solve(32) - exact).norm();
        let e2 = (solve(64) - exact).norm();
        let p = (e1 / e2).log2();
        assert!(p > 4.7 && p < 5.5, "observed order {p:.2} ({e1:.2e}, {e2:.2e})");
    }
}
