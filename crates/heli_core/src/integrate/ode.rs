//! Fixed-step classical RK4 over any state that supports `y = a + h k`.
//! Stage buffers live in the integrator, so a step never allocates.

use crate::linalg::Vec4;

/// A state an ODE solver can combine linearly, in place.
pub trait OdeState: Clone {
    /// `self = base + h k`.
    fn set_axpy(&mut self, base: &Self, h: f64, k: &Self);
    /// `self += h k`.
    fn add_scaled(&mut self, h: f64, k: &Self);
    /// The RK4 update `self += h/6 (k1 + 2 k2 + 2 k3 + k4)`; states with large
    /// parts override it with a single pass.
    fn add_rk4(&mut self, h: f64, k: [&Self; 4]) {
        self.add_scaled(h / 6.0, k[0]);
        self.add_scaled(h / 3.0, k[1]);
        self.add_scaled(h / 3.0, k[2]);
        self.add_scaled(h / 6.0, k[3]);
    }
}

impl OdeState for Vec4 {
    #[inline]
    fn set_axpy(&mut self, base: &Self, h: f64, k: &Self) {
        *self = base + k * h;
    }
    #[inline]
    fn add_scaled(&mut self, h: f64, k: &Self) {
        *self += k * h;
    }
}

/// Classical fourth-order Runge-Kutta with preallocated stages. The buffers
/// are boxed (allocated once, in [`Rk4::new`]) so that a spare one can take
/// the first stage's place by a pointer swap ([`Rk4::adopt_spare`]).
#[derive(Debug, Clone)]
pub struct Rk4<S: OdeState> {
    k: [Box<S>; 4],
    spare: Box<S>,
    tmp: Box<S>,
}

impl<S: OdeState> Rk4<S> {
    /// `like` only gives the shape of the buffers.
    pub fn new(like: &S) -> Self {
        let b = || Box::new(like.clone());
        Self { k: [b(), b(), b(), b()], spare: b(), tmp: b() }
    }

    /// The first stage's buffer, for callers that evaluate `f(t, y)` themselves
    /// (to record it) before calling [`Rk4::step`] with `k1_ready = true`.
    pub fn k1_mut(&mut self) -> &mut S {
        &mut self.k[0]
    }

    /// A buffer outside the step's stages: for `f(t + h, y1)` after a step,
    /// which [`Rk4::adopt_spare`] makes the next step's first stage.
    pub fn spare_mut(&mut self) -> &mut S {
        &mut self.spare
    }

    /// The spare buffer becomes the first stage (a pointer swap).
    pub fn adopt_spare(&mut self) {
        std::mem::swap(&mut self.k[0], &mut self.spare);
    }

    /// Advance `y` from `t` to `t + h`; `f(t, y, dy)` writes the derivative.
    pub fn step<F: FnMut(f64, &S, &mut S)>(&mut self, mut f: F, t: f64, y: &mut S, h: f64, k1_ready: bool) {
        let [k1, k2, k3, k4] = &mut self.k;
        let tmp = &mut *self.tmp;
        if !k1_ready {
            f(t, y, k1);
        }
        tmp.set_axpy(y, 0.5 * h, k1);
        f(t + 0.5 * h, tmp, k2);
        tmp.set_axpy(y, 0.5 * h, k2);
        f(t + 0.5 * h, tmp, k3);
        tmp.set_axpy(y, h, k3);
        f(t + h, tmp, k4);
        y.add_rk4(h, [&**k1, &**k2, &**k3, &**k4]);
    }

    /// After a [`Rk4::step`] of `h` that ended at `y1`, with `f(t + h, y1)` in
    /// the spare buffer: the cubic Hermite interpolant of the step at
    /// `t + theta h` (theta in [0, 1]; fourth-order accurate) into `out`. The
    /// step's start is rebuilt from y1 and the stages.
    pub fn hermite(&mut self, y1: &S, h: f64, theta: f64, out: &mut S) {
        let y0 = &mut *self.tmp;
        y0.set_axpy(y1, -h / 6.0, &self.k[0]);
        y0.add_scaled(-h / 3.0, &self.k[1]);
        y0.add_scaled(-h / 3.0, &self.k[2]);
        y0.add_scaled(-h / 6.0, &self.k[3]);
        let (t2, t3) = (theta * theta, theta * theta * theta);
        let h01 = 3.0 * t2 - 2.0 * t3;
        let h10 = t3 - 2.0 * t2 + theta;
        let h11 = t3 - t2;
        // h00 y0 + h01 y1 with h00 = 1 - h01.
        out.set_axpy(y0, h01, y1);
        out.add_scaled(-h01, y0);
        out.add_scaled(h * h10, &self.k[0]);
        out.add_scaled(h * h11, &self.spare);
    }
}
