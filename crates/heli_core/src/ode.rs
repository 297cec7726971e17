//! Fixed-step classical RK4 over any state that supports `y = a + h k`.
//! Stage buffers live in the integrator, so a step never allocates.

use crate::Vec4;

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

/// Classical fourth-order Runge-Kutta with preallocated stages.
#[derive(Debug, Clone)]
pub struct Rk4<S: OdeState> {
    k: [S; 4],
    tmp: S,
}

impl<S: OdeState> Rk4<S> {
    /// `like` only gives the shape of the buffers.
    pub fn new(like: &S) -> Self {
        Self { k: [like.clone(), like.clone(), like.clone(), like.clone()], tmp: like.clone() }
    }

    /// The first stage's buffer, for callers that evaluate `f(t, y)` themselves
    /// (to record it) before calling [`Rk4::step`] with `k1_ready = true`.
    pub fn k1_mut(&mut self) -> &mut S {
        &mut self.k[0]
    }

    /// Advance `y` from `t` to `t + h`; `f(t, y, dy)` writes the derivative.
    pub fn step<F: FnMut(f64, &S, &mut S)>(&mut self, mut f: F, t: f64, y: &mut S, h: f64, k1_ready: bool) {
        let [k1, k2, k3, k4] = &mut self.k;
        if !k1_ready {
            f(t, y, k1);
        }
        self.tmp.set_axpy(y, 0.5 * h, k1);
        f(t + 0.5 * h, &self.tmp, k2);
        self.tmp.set_axpy(y, 0.5 * h, k2);
        f(t + 0.5 * h, &self.tmp, k3);
        self.tmp.set_axpy(y, h, k3);
        f(t + h, &self.tmp, k4);
        y.add_rk4(h, [k1, k2, k3, k4]);
    }
}
