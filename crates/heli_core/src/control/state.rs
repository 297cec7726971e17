//! The controller's integrated states: the observer's and the adaptive
//! parameters', and the filters of the estimator and the baselines.

use nalgebra::SMatrix;

use crate::integrate::kernels;
use crate::integrate::ode::OdeState;
use crate::linalg::{Vec2, Vec4};

/// `y = a + h k`, element-wise over a weight matrix.
#[inline]
fn set_axpy<const N: usize>(y: &mut SMatrix<f64, N, 2>, a: &SMatrix<f64, N, 2>, h: f64, k: &SMatrix<f64, N, 2>) {
    kernels::set_axpy(y.as_mut_slice(), a.as_slice(), h, k.as_slice());
}

/// `y += h k`, element-wise over a weight matrix.
#[inline]
fn add_scaled<const N: usize>(y: &mut SMatrix<f64, N, 2>, h: f64, k: &SMatrix<f64, N, 2>) {
    kernels::add_scaled(y.as_mut_slice(), h, k.as_slice());
}

/// The RK4 update of a weight matrix in one pass.
#[inline]
fn add_rk4<const N: usize>(y: &mut SMatrix<f64, N, 2>, h: f64, k: [&SMatrix<f64, N, 2>; 4]) {
    kernels::add_rk4(y.as_mut_slice(), h, k.map(|m| m.as_slice()));
}

/// Observer and adaptive states of one controller, N nodes per network.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerState<const N: usize> {
    /// x_hat of (22)-(23).
    pub x_hat: Vec4,
    /// h_hat, the estimate of h = 1/lambda, (33).
    pub h_hat: f64,
    /// [W_1, W_2] of (26), (34)-(35).
    pub w_obs: SMatrix<f64, N, 2>,
    /// zeta_hat of (56).
    pub zeta_hat: f64,
    /// W_3 of (51), (57).
    pub w3: SMatrix<f64, N, 2>,
    /// Command-filter state of alpha1 (used when alpha1_dot = "filter").
    pub alpha1_f: Vec2,
    /// Omega_f of (67) (comparison controller).
    pub omega_f: f64,
    /// The regressor estimator's filter of y_f: `[F y_f, s F y_f]` per channel
    /// (`docs/measured-signals.md` §3; unused with `estimator.law = "paper"`).
    pub filt_y: Vec4,
    /// Its filter of the regressor phi: `[F phi, s F phi]` per channel.
    pub filt_phi: Vec4,
    /// The baselines' integral `I` of `y_f - x_d` (rad s; `docs/baselines.md`).
    pub integral: Vec2,
    /// The baselines' dirty-derivative filter state s of y_f (rad).
    pub rate_filter: Vec2,
}

impl<const N: usize> ControllerState<N> {
    pub fn zeros() -> Self {
        Self {
            x_hat: Vec4::zeros(),
            h_hat: 0.0,
            w_obs: SMatrix::zeros(),
            zeta_hat: 0.0,
            w3: SMatrix::zeros(),
            alpha1_f: Vec2::zeros(),
            omega_f: 0.0,
            filt_y: Vec4::zeros(),
            filt_phi: Vec4::zeros(),
            integral: Vec2::zeros(),
            rate_filter: Vec2::zeros(),
        }
    }

    /// All scalar and vector states finite and within `limit` (weights are
    /// left out: a non-finite weight reaches x_hat within one step).
    pub fn is_sane(&self, limit: f64) -> bool {
        let ok = |v: f64| v.is_finite() && v.abs() <= limit;
        self.x_hat.iter().all(|&v| ok(v))
            && self.h_hat.is_finite()
            && self.zeta_hat.is_finite()
            && self.omega_f.is_finite()
            && self.alpha1_f.iter().all(|v| v.is_finite())
            && self.filt_y.iter().chain(self.filt_phi.iter()).all(|v| v.is_finite())
            && self.integral.iter().chain(self.rate_filter.iter()).all(|&v| ok(v))
    }
}

impl<const N: usize> OdeState for ControllerState<N> {
    #[inline]
    fn set_axpy(&mut self, base: &Self, h: f64, k: &Self) {
        self.x_hat = base.x_hat + k.x_hat * h;
        self.h_hat = base.h_hat + h * k.h_hat;
        set_axpy(&mut self.w_obs, &base.w_obs, h, &k.w_obs);
        self.zeta_hat = base.zeta_hat + h * k.zeta_hat;
        set_axpy(&mut self.w3, &base.w3, h, &k.w3);
        self.alpha1_f = base.alpha1_f + k.alpha1_f * h;
        self.omega_f = base.omega_f + h * k.omega_f;
        self.filt_y = base.filt_y + k.filt_y * h;
        self.filt_phi = base.filt_phi + k.filt_phi * h;
        self.integral = base.integral + k.integral * h;
        self.rate_filter = base.rate_filter + k.rate_filter * h;
    }

    #[inline]
    fn add_scaled(&mut self, h: f64, k: &Self) {
        self.x_hat += k.x_hat * h;
        self.h_hat += h * k.h_hat;
        add_scaled(&mut self.w_obs, h, &k.w_obs);
        self.zeta_hat += h * k.zeta_hat;
        add_scaled(&mut self.w3, h, &k.w3);
        self.alpha1_f += k.alpha1_f * h;
        self.omega_f += h * k.omega_f;
        self.filt_y += k.filt_y * h;
        self.filt_phi += k.filt_phi * h;
        self.integral += k.integral * h;
        self.rate_filter += k.rate_filter * h;
    }

    #[inline]
    fn add_rk4(&mut self, h: f64, k: [&Self; 4]) {
        let (a, b) = (h / 6.0, h / 3.0);
        let mix = |f: fn(&Self) -> f64| a * (f(k[0]) + f(k[3])) + b * (f(k[1]) + f(k[2]));
        self.x_hat += (k[0].x_hat + k[3].x_hat) * a + (k[1].x_hat + k[2].x_hat) * b;
        self.h_hat += mix(|s| s.h_hat);
        self.zeta_hat += mix(|s| s.zeta_hat);
        self.omega_f += mix(|s| s.omega_f);
        self.alpha1_f += (k[0].alpha1_f + k[3].alpha1_f) * a + (k[1].alpha1_f + k[2].alpha1_f) * b;
        self.filt_y += (k[0].filt_y + k[3].filt_y) * a + (k[1].filt_y + k[2].filt_y) * b;
        self.filt_phi += (k[0].filt_phi + k[3].filt_phi) * a + (k[1].filt_phi + k[2].filt_phi) * b;
        self.integral += (k[0].integral + k[3].integral) * a + (k[1].integral + k[2].integral) * b;
        self.rate_filter += (k[0].rate_filter + k[3].rate_filter) * a + (k[1].rate_filter + k[2].rate_filter) * b;
        add_rk4(&mut self.w_obs, h, [&k[0].w_obs, &k[1].w_obs, &k[2].w_obs, &k[3].w_obs]);
        add_rk4(&mut self.w3, h, [&k[0].w3, &k[1].w3, &k[2].w3, &k[3].w3]);
    }
}
