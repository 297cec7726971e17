//! The lag-aware backstepping controller (`controller.kind = "ftc"`,
//! `docs/ftc-machine.md`, "C1"): the paper's two steps (43)-(54) on an
//! extended-state observer, and a third step on the rotor thrust that the
//! tachometers measure.
//!
//! Observer ((22)-(23) with the measured thrust f in place of O(u), and an
//! extended state d_hat in place of the network term W^T S of (26)):
//! `x1_hat' = x2_hat + L1 nu`, `x2_hat' = A(x_hat) + B(x_hat) f + d_hat + L2 nu`,
//! `d_hat' = L3 nu`, `nu = h_hat y_f - x1_hat`, poles `(s + wo)^3`.
//! Step 1 (43), (48) with e5 = 0: `z1 = x1_hat - x_d`, `alpha1 = x_d' - c1 z1`.
//! Step 2 (44), (53) with erratum 5's sign: `z2 = x2_hat - alpha1`, the
//! virtual thrust `f_d = B^-1 (alpha1' - A - d_hat - z1 - c2 z2)`.
//! Step 3: `z3 = f - f_d`, the thrust rate `f_d' - c3 z3 - B^T z2`, its
//! voltage through the rotor model, with f_d' taken along the desired
//! dynamics (no direct path from the measured thrust to the command).
//! Gains from the model's rotor pole a_m: `c3 = k3 a_m`, `c2 = c3 / rho`,
//! `c1 = c2 / rho`, `wo = wo_factor c3`.

use crate::control::ftc::config::FtcConfig;
use crate::control::ftc::thrust::ThrustModel;
use crate::linalg::{Vec2, Vec4};
use crate::model::plant::PlantParams;

/// The gains of the backstepping controller from the rotor pole a_m (1/s):
/// `[c1, c2, c3, wo]`.
pub fn gains(cfg: &FtcConfig, a_m: f64) -> [f64; 4] {
    let c3 = cfg.k3 * a_m;
    let c2 = c3 / cfg.rho;
    let c1 = c2 / cfg.rho;
    [c1, c2, c3, cfg.wo_factor * c3]
}

/// What one evaluation reports besides the command.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Steps {
    pub z1: Vec2,
    pub z2: Vec2,
    pub alpha1: Vec2,
    pub alpha1_dot: Vec2,
    pub gamma: Vec2,
}

/// The backstepping controller and its observer's state.
#[derive(Debug, Clone, Copy)]
pub struct Backstepping {
    c: [f64; 3],
    /// The observer's injection gains `3 wo, 3 wo^2, wo^3`.
    l: [f64; 3],
    model: PlantParams,
    d: Vec2,
    k: Vec2,
    x1: Vec2,
    x2: Vec2,
    d_hat: Vec2,
    /// The observer's rates of the last evaluation, applied by [`Self::advance`].
    rates: [Vec2; 3],
}

impl Backstepping {
    pub fn new(cfg: &FtcConfig, model: &PlantParams, thrust: &ThrustModel) -> Self {
        let [c1, c2, c3, wo] = gains(cfg, thrust.a_m());
        let (d, k) = model.linear_part();
        let z = Vec2::zeros();
        Self {
            c: [c1, c2, c3],
            l: [3.0 * wo, 3.0 * wo * wo, wo * wo * wo],
            model: *model,
            d,
            k,
            x1: z,
            x2: z,
            d_hat: z,
            rates: [z; 3],
        }
    }

    /// The observer at the first corrected reading, at rest.
    pub fn start(&mut self, y_c: &Vec2) {
        self.x1 = *y_c;
        self.x2 = Vec2::zeros();
        self.d_hat = Vec2::zeros();
    }

    /// Scale channel i of the observer by s (bumpless change of lambda_hat).
    pub fn rescale(&mut self, s: &Vec2) {
        self.x1.component_mul_assign(s);
        self.x2.component_mul_assign(s);
        self.d_hat.component_mul_assign(s);
    }

    /// x_hat = [x1_hat, x2_hat] as the law used it.
    pub fn x_hat(&self) -> Vec4 {
        Vec4::new(self.x1[0], self.x1[1], self.x2[0], self.x2[1])
    }

    /// `A(x_hat) + B(x_hat) f`.
    #[inline]
    fn accel(&self, f: &Vec2) -> Vec2 {
        let t = self.model.terms(&self.x_hat());
        t.a + t.b * f
    }

    /// The amplifier voltage of the law (before its limits) at the reference
    /// jet `[x_d, x_d', x_d'', x_d''', x_d'''']`, the measured speed w and
    /// thrust f, and the injection nu (0 on a quarantined channel); the
    /// observer's rates are kept for [`Self::advance`].
    pub fn command(&mut self, jet: &[Vec2; 5], w: &Vec2, f: &Vec2, nu: &Vec2, thrust: &ThrustModel) -> (Vec2, Steps) {
        let [xd, xd1, xd2, xd3, _] = *jet;
        let [c1, c2, c3] = self.c;
        let (x1, x2, dh) = (self.x1, self.x2, self.d_hat);
        let acc = self.accel(f);
        self.rates = [x2 + nu * self.l[0], acc + dh + nu * self.l[1], nu * self.l[2]];
        // Step 1, (43), (48).
        let z1 = x1 - xd;
        let a1 = xd1 - z1 * c1;
        let z2 = x2 - a1;
        let a1d = xd2 - (x2 - xd1) * c1;
        // Step 2, (44), (53): the virtual thrust.
        let terms = self.model.terms(&self.x_hat());
        let gam = a1d - terms.a - dh - z1 - z2 * c2;
        let fd = terms.b_inv * gam;
        // f_d' along the desired dynamics x2' = A + B f_d + d_hat (the drift's
        // linear part; the m l^2 terms are 3e-4 of it).
        let x2d = terms.a + terms.b * fd + dh;
        let z1d = x2 - xd1;
        let a1dd = xd3 - (x2d - xd2) * c1;
        let z2d = x2d - a1d;
        let drift_d = -(self.k.component_mul(&x2) + self.d.component_mul(&x2d));
        let fdd = terms.b_inv * (a1dd - drift_d - z1d - z2d * c2);
        // Step 3: the rotor thrust.
        let z3 = f - fd;
        let rate = fdd - z3 * c3 - terms.b.transpose() * z2;
        let v = thrust.voltage_for_rate(w, f, &rate);
        (v, Steps { z1, z2, alpha1: a1, alpha1_dot: a1d, gamma: -gam })
    }

    /// The observer's forward-Euler step over `period` (s).
    pub fn advance(&mut self, period: f64) {
        let [r1, r2, r3] = self.rates;
        self.x1 += r1 * period;
        self.x2 += r2 * period;
        self.d_hat += r3 * period;
    }
}
