"""A second implementation of the lag-aware fault-tolerant controllers,
for tests/test_ftc.py: the project's own numpy prototype of issue 26 (its
``model.py``, ``estimator.py`` and ``controllers.py``, from which
``crates/heli_core/src/control/ftc/`` was ported; docs/ftc-machine.md),
copied here with its relevant parts unchanged (batched over n plants) but
for the imports, and a closed loop in heli's sampled semantics
(:func:`run_closed_loop`) in place of the prototype's own twin
(``twin.py``): the plant (1)-(2) with the aero2 set and the motor model of
docs/twin.md, RK4 sub-steps with zero-order hold, the encoders' rounding
(half away from zero), heli's seeded noise (SplitMix64 + Box-Muller,
tests/reference_impl.py's) drawn once per sample, the fault y_f = lam y for
t > Tf, the tachometers the motor's speeds.

The prototype's domain is the one it was written for: the aero2 model with a
linear propeller and no pivot torques (the port's generalisations, the
quadratic propeller and the pivot's terms in the regression, reduce to it
there).

The prototype's estimator docstring:

Fault-gain estimator from measured signals only: y_f, the rotor speeds
(tachometers) and the model.

Measured-coordinate regression (docs/measured-signals.md (M), with the
thrust f = w / w_per_volt measured instead of O(u) predicted from the command):

    y_i'' + d_i y_i' + k_i y_i = lam_i (B f)_i + eps_i ,      y = y_f = Lam x1

Filtered by F(s) = wf^3 / (s + wf)^3 (third order, so s^2 F is strictly proper and
the encoder's rounding is not passed at gain wf^2):

    z_i = F[s^2 + d_i s + k_i] y_i ,   psi_i = F[(B0 f)_i] ,   z = lam psi.

Calibration (sensor healthy, t in [t_cal0, t_cal1]): per channel least squares
of z_i on [B0_i1 F f1, B0_i2 F f2, F y_i, s F y_i] (yaw: no stiffness term), ridge
towards the model; afterwards z~_i = z_i - theta_i3 F y_i - theta_i4 sF y_i and
psi~_i = theta_i1 B0_i1 F f1 + theta_i2 B0_i2 F f2 (the degree-1 corrections carry
no lam in measured coordinates, the input term does).

lam: exponentially weighted least squares, R <- beta R + psi~^2, r <- beta r + psi~ z~,
lam_hat = r / R, projected on [lam_min, lam_max]; one lam for both channels (the
paper's scalar h: sums over the channels) or one per channel (per_channel=True).

Sensor jumps (|y - one-step prediction| > jump_threshold, beyond any physical
motion in one sample):
  "ratio": where the predicted signal is large enough (>= jump_min_signal) the
     jump's ratio y / pred estimates the new gain at once: lam_hat is set to it, the
     y filter's states are rescaled by it (F is linear, so they become those of the
     scaled signal), and it enters the least squares as a prior worth jump_prior
     seconds of data. Elsewhere "exact".
  "exact": the filter keeps its state q0 of the old signal; its free response
     xi(t) = C~ e^{A_F (t - t_j)} q0 is propagated and removed exactly:
     z~ - xi = lam_new (psi~ - xi / lam_old). The least squares restarts (prior R0).
  "shift": the step is added to the filter's position state and adaptation is held
     for t_hold (the earlier, approximate fix).
  "none".
Quarantine: after a jump whose ratio was not usable the position measurement is
flagged (self.quarantine, per channel) until the least squares has collected
accept_info seconds' worth of typical information, or quarantine_max seconds;
the controllers then run their observers on the model and the measured thrust.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg as sla

from reference_impl import SplitMix64  # heli's noise generator (tests/ is on the path)

# ---------------------------------------------------------------- twin.py: parameters

AERO2 = dict(m=1.07, G=9.81, l=0.0024, Jp=0.0232, Jy=0.0238, Kpp=0.00321, Kpy=0.00137,
             Kyp=-0.00319, Kyy=0.00610, Dpp=0.00199, Dyy=0.00192, Ksp=0.00744)
ROTOR = dict(tau=0.177, Rm=8.4, kt=0.042, km=0.042, Jm=4.0e-6, J_prop=3.66e-5, b=3.03e-5,
             amp_tau=0.0081, i_peak=2.0)
DEAD_ZONE = dict(br=1.5, bl=1.45, hr=0.5, hl=-0.4)



# ---------------------------------------------------------------- model.py

class Model:
    def __init__(self, plant=None, rotor=None, dead_zone=None, u_limit=24.0, fs=500.0):
        self.p = {**AERO2, **(plant or {})}
        self.r = {**ROTOR, **(rotor or {})}
        self.dz = {**DEAD_ZONE, **(dead_zone or {})}
        p, r = self.p, self.r
        self.ml2 = p["m"] * p["l"] ** 2
        self.a12 = p["Jp"] + self.ml2
        self.a22_0 = p["Jy"] + self.ml2
        self.K = np.array([[p["Kpp"], p["Kpy"]], [p["Kyp"], p["Kyy"]]])
        self.B0 = np.diag([1 / self.a12, 1 / self.a22_0]) @ self.K       # rad/s^2 per V of thrust
        self.B0inv = np.linalg.inv(self.B0)
        self.d = np.array([p["Dpp"] / self.a12, p["Dyy"] / self.a22_0])  # 1/s
        self.k = np.array([p["Ksp"] / self.a12, 0.0])                    # 1/s^2
        # rotor: thrust in volts f = w / wpv obeys f' = a_m (v - f) below the current limit
        self.wpv = r["kt"] / (r["Rm"] * r["b"] + r["kt"] * r["km"])
        self.a_m = (r["kt"] * r["km"] / r["Rm"] + r["b"]) / (r["Jm"] + r["J_prop"])
        self.amp_tau = r["amp_tau"]
        self.u_limit = u_limit
        self.T = 1.0 / fs
        # the actuator output range O(+-24 V) of (8)
        d = self.dz
        self.o_max = d["br"] * (u_limit - d["hr"])
        self.o_min = d["bl"] * (-u_limit - d["hl"])

    # -- dynamics of (1)-(2), vectorised over rows
    def accel(self, x1, x2, f):
        """x2' = A(x) + B(x) f, with the model's parameters (x1, x2, f: (n,2))."""
        p, ml2 = self.p, self.ml2
        th, thd, psd = x1[:, 0], x2[:, 0], x2[:, 1]
        s, c = np.sin(th), np.cos(th)
        a22 = p["Jy"] + ml2 * c * c
        a11 = -p["Ksp"] * th - p["Dpp"] * thd - ml2 * psd * psd * s * c
        a21 = -p["Dyy"] * psd + 2 * ml2 * thd * psd * s * c
        return np.stack([(a11 + p["Kpp"] * f[:, 0] + p["Kpy"] * f[:, 1]) / self.a12,
                         (a21 + p["Kyp"] * f[:, 0] + p["Kyy"] * f[:, 1]) / a22], axis=1)

    def drift(self, x1, x2):
        return self.accel(x1, x2, np.zeros_like(x1))

    def B(self, x1):
        """B(theta) for each row, (n,2,2)."""
        c = np.cos(x1[:, 0])
        a22 = self.p["Jy"] + self.ml2 * c * c
        out = np.empty((x1.shape[0], 2, 2))
        out[:, 0, :] = self.K[0] / self.a12
        out[:, 1, :] = self.K[1][None, :] / a22[:, None]
        return out

    # -- dead-zone inverse (nominal br, bl, hr, hl), smoothed over +-delta around 0
    def dz_inverse(self, v, delta=0.05):
        d = self.dz
        pos = v / d["br"] + d["hr"]
        neg = v / d["bl"] + d["hl"]
        wgt = 0.5 * (1 + np.tanh(v / delta))
        return wgt * pos + (1 - wgt) * neg

    def dz(self, u):
        d = self.dz
        return np.where(u >= d["hr"], d["br"] * (u - d["hr"]), np.where(u <= d["hl"], d["bl"] * (u - d["hl"]), 0.0))

    # -- linear models for the LQ design (continuous): states [x1(2), x2(2), f(2), va(2)]
    def linear(self, amp=True):
        Z, I = np.zeros((2, 2)), np.eye(2)
        A21 = -np.diag(self.k)
        A22 = -np.diag(self.d)
        if amp:
            A = np.block([[Z, I, Z, Z], [A21, A22, self.B0, Z], [Z, Z, -self.a_m * I, self.a_m * I],
                          [Z, Z, Z, -I / self.amp_tau]])
            Bm = np.vstack([Z, Z, Z, I / self.amp_tau])
        else:
            A = np.block([[Z, I, Z], [A21, A22, self.B0], [Z, Z, -self.a_m * I]])
            Bm = np.vstack([Z, Z, self.a_m * I])
        return A, Bm


# ---------------------------------------------------------------- estimator.py

class FaultEstimator:
    def __init__(self, model, n, wf=6.0, t_mem=2.0, lam_min=0.2, lam_max=1.0,
                 calibrate=True, t_cal0=0.3, t_cal1=8.0, jump="ratio", jump_threshold=0.01,
                 jump_min_signal=0.02, jump_prior=0.5, t_hold=0.5, R0_time=0.1, ridge=1e-3,
                 per_channel=True, start=1.0, accept_info=0.3, quarantine_max=1.5,
                 quarantine=True, xi_time=2.0, detect=True, t_mem_fast=0.25, detect_dev=0.08,
                 detect_time=0.4, detect_info=0.15):
        self.m = model
        self.n = n
        self.T = T = model.T
        self.wf = wf
        self.beta = np.exp(-T / t_mem)
        self.lam_min, self.lam_max = lam_min, lam_max
        self.calibrate, self.t_cal0, self.t_cal1 = calibrate, t_cal0, t_cal1
        self.jump, self.jump_threshold = jump, jump_threshold
        self.jump_min_signal, self.jump_prior = jump_min_signal, jump_prior
        self.t_hold = t_hold
        self.ridge = ridge
        self.per_channel = per_channel
        self.start = start
        self.accept_info = accept_info
        self.quarantine_max = quarantine_max
        self.use_quarantine = quarantine
        self.xi_time = xi_time
        self.R0_time = R0_time
        # change detector for faults without a visible jump: a fast estimate beside the slow one
        self.detect = detect
        self.beta_f = np.exp(-T / t_mem_fast)
        self.detect_dev, self.detect_time, self.detect_info = detect_dev, detect_time, detect_info
        self.Rf = np.full((n, 2), 1e-3)
        self.rf = np.full((n, 2), 1e-3)
        self.dev_time = np.zeros((n, 2))
        self.detections = np.zeros((n, 2), int)
        # filters: y (n, 2, 3), thrusts f1, f2 (n, 2, 3); states [F u, s F u, s^2 F u]
        self.qy = None
        self.qp = np.zeros((n, 2, 3))
        self.qxi = np.zeros((n, 2, 3))           # free response of the old signal (exact mode)
        self.xi_on = np.zeros((n, 2), bool)
        self.xi_until = np.zeros((n, 2))
        self.lam_old = np.ones((n, 2))
        self.y_prev = None
        # calibration
        self.cal_A = np.zeros((n, 2, 4, 4))
        self.cal_b = np.zeros((n, 2, 4))
        self.theta = np.zeros((n, 2, 4))
        self.theta[:, :, 0:2] = 1.0
        self.cal_abort = np.zeros(n, bool)
        self._cal_done = False
        # least squares (per channel; summed when not per_channel)
        self.psi2_avg = np.full((n, 2), 0.01)
        self.R = np.full((n, 2), 1e-3)
        self.r = np.full((n, 2), 1e-3)
        self.lam2 = np.ones((n, 2))
        self.hold_until = np.full((n, 2), -np.inf)
        self.info = np.zeros((n, 2))              # information since the last reset
        self.quarantine = np.zeros((n, 2), bool)
        self.ratio_event = np.zeros((n, 2), bool)
        self.q_until = np.zeros((n, 2))
        self.jumps = np.zeros((n, 2), int)
        self.psi2_ref = np.full((n, 2), 0.01)

    # ------------------------------------------------------------------ properties
    @property
    def lam(self):
        """lambda_hat: (n,) (scalar mode: the common value; per channel: the mean)."""
        return self.lam2.mean(axis=1)

    @property
    def lam_vec(self):
        return self.lam2

    def rescale_mask(self):
        """Where a change of lam_hat this sample should rescale the controllers' observer
        states (bumpless): not at a jump-ratio event (the gain changed with this very reading,
        the observer's physical estimate is right) and not in quarantine (the observer is not
        tracking y)."""
        return ~(self.ratio_event | self.quarantine)

    # ------------------------------------------------------------------ filters
    def _filt(self, q, u):
        """Euler step of F(s) = wf^3 / (s + wf)^3."""
        w, T = self.wf, self.T
        d3 = w ** 3 * (u - q[..., 0]) - 3 * w ** 2 * q[..., 1] - 3 * w * q[..., 2]
        out = q.copy()
        out[..., 0] += T * q[..., 1]
        out[..., 1] += T * q[..., 2]
        out[..., 2] += T * d3
        return out

    def _zc(self, qy):
        """z~ for a y-filter state qy: F[s^2 + d s + k] y minus the calibrated degree-1 terms."""
        m, th = self.m, self.theta
        z = qy[..., 2] + m.d[None, :] * qy[..., 1] + m.k[None, :] * qy[..., 0]
        return z - th[:, :, 2] * qy[..., 0] - th[:, :, 3] * qy[..., 1]

    def _pc(self):
        """psi~: the calibrated input term."""
        m, th = self.m, self.theta
        Ff = self.qp[..., 0]
        return th[:, :, 0] * m.B0[None, :, 0] * Ff[:, 0:1] + th[:, :, 1] * m.B0[None, :, 1] * Ff[:, 1:2]

    def _regressors(self):
        m = self.m
        Ff = self.qp[..., 0]
        Phi = np.empty((self.n, 2, 4))
        Phi[:, :, 0] = m.B0[None, :, 0] * Ff[:, 0:1]
        Phi[:, :, 1] = m.B0[None, :, 1] * Ff[:, 1:2]
        Phi[:, :, 2] = self.qy[..., 0]
        Phi[:, :, 3] = self.qy[..., 1]
        return Phi

    def _solve_calibration(self):
        th0 = np.array([1.0, 1.0, 0.0, 0.0])
        for j in range(self.n):
            for i in range(2):
                A, b = self.cal_A[j, i], self.cal_b[j, i]
                idx = [0, 1, 2, 3] if self.m.k[i] != 0 else [0, 1, 3]   # yaw: no stiffness
                As, bs = A[np.ix_(idx, idx)], (b - A @ th0)[idx]
                mu = self.ridge * np.trace(As) / len(idx) + 1e-12
                th = th0.copy()
                th[idx] += np.linalg.solve(As + mu * np.eye(len(idx)), bs)
                self.theta[j, i] = th
        self.theta[self.cal_abort] = th0

    # ------------------------------------------------------------------ step
    def step(self, t, y, f):
        """One sample: y (n,2) = y_f, f (n,2) = measured thrust (V). Returns lambda_hat (n,2)."""
        m, T = self.m, self.T
        if self.qy is None:
            self.qy = np.zeros((self.n, 2, 3))
            self.qy[..., 0] = y
            self.qp[..., 0] = (m.k[None, :] * y) @ m.B0inv.T      # rest at y: B0 f = k y
            self.y_prev = y.copy()
        self.ratio_event = np.zeros((self.n, 2), bool)
        # ---- jump detection against the one-step prediction
        pred = self.y_prev + T * self.qy[..., 1]
        dy = y - pred
        jumped = np.abs(dy) > self.jump_threshold                  # (n,2)
        if self.calibrate and t <= self.t_cal1 and jumped.any():
            self.cal_abort |= jumped.any(axis=1)
        if self.jump != "none" and jumped.any():
            self._on_jump(t, y, pred, dy, jumped)
        self.y_prev = y.copy()
        # ---- calibration
        if self.calibrate and self.t_cal0 <= t <= self.t_cal1:
            z = self.qy[..., 2] + m.d[None, :] * self.qy[..., 1] + m.k[None, :] * self.qy[..., 0]
            Phi = self._regressors()
            self.cal_A += Phi[..., :, None] * Phi[..., None, :]
            self.cal_b += Phi * z[..., None]
        elif self.calibrate and t > self.t_cal1 and not self._cal_done:
            self._solve_calibration()
            self._cal_done = True
        # ---- regression
        zc, pc = self._zc(self.qy), self._pc()
        if self.xi_on.any():
            xi = self._zc(self.qxi)
            zc = np.where(self.xi_on, zc - xi, zc)
            pc = np.where(self.xi_on, pc - xi / self.lam_old, pc)
            self.xi_on &= t < self.xi_until
        self.psi2_avg = self.beta * self.psi2_avg + (1 - self.beta) * pc * pc
        adapt = (t >= self.start) & (t >= self.hold_until)
        if self.calibrate:
            adapt &= t > self.t_cal1
        if not self.per_channel:
            adapt = np.repeat(adapt.all(axis=1, keepdims=True), 2, axis=1)
        Rn = self.beta * self.R + pc * pc
        rn = self.beta * self.r + pc * zc
        self.R = np.where(adapt, Rn, self.R)
        self.r = np.where(adapt, rn, self.r)
        self.info = np.where(adapt, self.info + pc * pc, self.info)
        if self.detect:
            self.Rf = np.where(adapt, self.beta_f * self.Rf + pc * pc, self.Rf)
            self.rf = np.where(adapt, self.beta_f * self.rf + pc * zc, self.rf)
        if self.per_channel:
            lam = self.r / np.maximum(self.R, 1e-12)
        else:
            lam = np.repeat((self.r.sum(1) / np.maximum(self.R.sum(1), 1e-12))[:, None], 2, axis=1)
        self.lam2 = np.where(adapt, np.clip(lam, self.lam_min, self.lam_max), self.lam2)
        if self.detect:
            # a persistent gap between the fast and the slow estimate is a change: the slow
            # least squares restarts from the fast one's memory
            if self.per_channel:
                lf = self.rf / np.maximum(self.Rf, 1e-12)
            else:
                lf = np.repeat((self.rf.sum(1) / np.maximum(self.Rf.sum(1), 1e-12))[:, None], 2, axis=1)
            # tested only with enough recent information (detect_info seconds of typical data)
            informed = self.Rf >= self.detect_info / T * self.psi2_avg
            gap = adapt & informed & (np.abs(np.clip(lf, self.lam_min, self.lam_max) - self.lam2) > self.detect_dev * self.lam2)
            self.dev_time = np.where(gap, self.dev_time + T, 0.0)
            fire = self.dev_time >= self.detect_time
            if fire.any():
                self.detections += fire
                self.R = np.where(fire, self.Rf, self.R)
                self.r = np.where(fire, self.rf, self.r)
                self.lam2 = np.where(fire, np.clip(lf, self.lam_min, self.lam_max), self.lam2)
                self.dev_time[fire] = 0.0
        # ---- quarantine ends when enough information has come in since the jump
        if self.quarantine.any():
            need = self.accept_info / T * self.psi2_ref
            done = (self.info >= need) | (t >= self.q_until)
            if not self.per_channel:
                done = np.repeat(done.all(axis=1, keepdims=True), 2, axis=1)
            self.quarantine &= ~done
        # ---- advance filters
        self.qy = self._filt(self.qy, y)
        self.qp = self._filt(self.qp, f)
        self.qxi = self._filt(self.qxi, np.zeros_like(y))
        return self.lam2

    def _on_jump(self, t, y, pred, dy, jumped):
        T = self.T
        self.jumps += jumped
        if not self.per_channel:
            jumped = np.repeat(jumped.any(axis=1, keepdims=True), 2, axis=1)
        reset = jumped.copy()
        prior = np.full(jumped.shape, self.R0_time / T * 0.01)
        self.psi2_ref = np.maximum(self.psi2_avg, 1e-4)
        if self.jump == "ratio":
            if self.per_channel:
                nrm = np.abs(pred)
                rho = y / np.where(nrm > 0, pred, 1.0)
                ok = jumped & (nrm >= self.jump_min_signal)
            else:
                nrm1 = np.sqrt(np.sum(pred * pred, axis=1))
                rho1 = np.sum(y * pred, axis=1) / np.maximum(nrm1 ** 2, 1e-12)
                rho = np.repeat(rho1[:, None], 2, axis=1)
                ok = jumped & (nrm1 >= self.jump_min_signal)[:, None]
            self.qy[ok] *= rho[ok][:, None]
            self.ratio_event |= ok
            self.lam2[ok] = np.clip(self.lam2[ok] * rho[ok], self.lam_min, self.lam_max)
            prior[ok] = self.jump_prior / T * self.psi2_avg[ok]
            exact = jumped & ~ok
        elif self.jump == "exact":
            exact = jumped
        else:  # shift
            exact = np.zeros_like(jumped)
            self.qy[jumped, 0] += dy[jumped]
            self.hold_until[jumped] = t + self.t_hold
        if exact.any():
            # keep the old signal's filter state; its free response is removed from now on
            self.qxi[exact] = self.qy[exact]
            self.xi_on |= exact
            self.xi_until[exact] = t + self.xi_time
            self.lam_old[exact] = self.lam2[exact]
            if self.use_quarantine:
                self.quarantine |= exact
                self.q_until[exact] = t + self.quarantine_max
        prior = np.maximum(prior, 1e-6)
        self.Rf[reset] = prior[reset]
        self.rf[reset] = self.lam2[reset] * prior[reset]
        self.R[reset] = prior[reset]
        self.r[reset] = self.lam2[reset] * prior[reset]
        self.info[reset] = 0.0


# ---------------------------------------------------------------- controllers.py

def limit_thrust_command(m, v, f, i_max):
    """Clip the amplifier command v (V, after the dead zone) to the actuator range O(+-24 V)
    and to the armature current |(v - km w)/Rm| <= i_max at the measured speed (w = wpv f)."""
    r = m.r
    emf = r["km"] * m.wpv * f
    lo = np.maximum(m.o_min, emf - r["Rm"] * i_max)
    hi = np.minimum(m.o_max, emf + r["Rm"] * i_max)
    return np.clip(v, lo, hi)


# ============================================================================ gains from the model

def backstepping_gains(m, k3=1.7, rho=2.0, wo_factor=2.0):
    """Pole-placement rules (REPORT.md):
    c3 = k3 a_m        the rotor step: k3 < 2 keeps the step stable at 500 Hz even when the
                       real rotor has no lag (the tachometer then reads the previous command)
    c2 = c3 / rho,  c1 = c2 / rho   time-scale separation rho between the steps
    wo = wo_factor c3  observer (ESO) poles (s + wo)^3."""
    c3 = k3 * m.a_m
    c2 = c3 / rho
    c1 = c2 / rho
    wo = wo_factor * c3
    return dict(c1=c1, c2=c2, c3=c3, wo=wo)


class BacksteppingFTC:
    def __init__(self, m, n, gains=None, est_kw=None, i_max=1.8, use_eso=True, fault_comp=True,
                 deadzone_inverse=True, deriv="desired", bumpless=True):
        self.m = m
        self.n = n
        g = gains or backstepping_gains(m)
        self.g = g
        self.c1, self.c2, self.c3 = g["c1"], g["c2"], g["c3"]
        wo = g["wo"]
        self.L1, self.L2, self.L3 = 3 * wo, 3 * wo ** 2, wo ** 3
        self.use_eso = use_eso
        self.fault_comp = fault_comp
        self.dzinv = deadzone_inverse
        self.deriv = deriv
        self.bumpless = bumpless
        self.i_max = i_max
        self.est = FaultEstimator(m, n, **(est_kw or {}))
        self.x1 = None
        self.x2 = np.zeros((n, 2))
        self.dh = np.zeros((n, 2))
        self.diag = {}

    def lam_hat(self):
        return self.est.lam_vec if self.fault_comp else np.ones((self.n, 2))

    def step(self, t, y, w, ref):
        m = self.m
        xd, xd1, xd2, xd3, _ = ref
        f = w / m.wpv                                    # measured thrust (V)
        lam = self.est.step(t, y, f)
        h = 1.0 / lam if self.fault_comp else np.ones((self.n, 2))
        yc = y * h                                        # corrected measurement h_hat y_f
        if self.x1 is None:
            self.x1 = yc.copy()
            self.lam_prev = np.ones((self.n, 2))
        if self.fault_comp and self.bumpless:
            # bumpless: the observer is kept in measured coordinates (y_hat = lam_hat x_hat is
            # what it has tracked), so a new lam_hat rescales x_hat instead of stepping its input
            s = np.where(self.est.rescale_mask(), self.lam_prev / lam, 1.0)
            self.x1, self.x2, self.dh = self.x1 * s, self.x2 * s, self.dh * s
            self.lam_prev = lam.copy()
        x1, x2, dh = self.x1, self.x2, self.dh
        nu = yc - x1
        if self.fault_comp:
            # a quarantined channel (sensor jump, gain not yet re-estimated): no injection,
            # the observer runs on the model and the measured thrust
            nu = np.where(self.est.quarantine, 0.0, nu)
        # observer rates ((22)-(23) with measured thrust, ESO in place of the RBF term)
        acc = m.accel(x1, x2, f)
        x1d = x2 + self.L1 * nu
        x2d = acc + (dh if self.use_eso else 0) + self.L2 * nu
        dhd = self.L3 * nu if self.use_eso else np.zeros_like(nu)
        # step 1: body position
        c1, c2, c3 = self.c1, self.c2, self.c3
        z1 = x1 - xd
        a1 = xd1 - c1 * z1
        z2 = x2 - a1
        a1d = xd2 - c1 * (x2 - xd1)
        # step 2: body rate -> virtual thrust f_d
        Bx = m.B(x1)
        Binv = np.linalg.inv(Bx)
        drift = m.drift(x1, x2)
        eso = dh if self.use_eso else 0.0
        gam = a1d - drift - eso - z1 - c2 * z2
        fd = np.einsum("nij,nj->ni", Binv, gam)
        # derivative of f_d along the observer (analytic: every rate is known). "model": along
        # the observer's model part only (no output injection, d_hat' = 0): the injection
        # terms carry the encoder noise at gain wo^3.
        if self.deriv == "model":
            x1d_, x2d_, dhd_ = x2, acc + (dh if self.use_eso else 0), np.zeros_like(nu)
        elif self.deriv == "desired":
            # along the model with the thrust at its desired value f_d: no direct path from the
            # measured thrust to v, so a rotor without lag (f_k = v_{k-1}) sees only the z3 gain
            accd = m.accel(x1, x2, fd)
            x1d_, x2d_, dhd_ = x2, accd + (dh if self.use_eso else 0), np.zeros_like(nu)
        else:
            x1d_, x2d_, dhd_ = x1d, x2d, dhd
        z1d = x1d_ - xd1
        a1dd = xd3 - c1 * (x2d_ - xd2)
        z2d = x2d_ - a1d
        # drift derivative (linear part; the m l^2 terms' contribution is ~3e-4 relative)
        drift_d = -np.stack([m.k[0] * x1d_[:, 0] + m.d[0] * x2d_[:, 0], m.d[1] * x2d_[:, 1]], axis=1)
        gamd = a1dd - drift_d - dhd_ - z1d - c2 * z2d
        fdd = np.einsum("nij,nj->ni", Binv, gamd)
        # step 3: rotor thrust, f' = a_m (v - f)
        z3 = f - fd
        BTz2 = np.einsum("nji,nj->ni", Bx, z2)
        v = f + (fdd - c3 * z3 - BTz2) / m.a_m
        v = limit_thrust_command(m, v, f, self.i_max)
        u = m.dz_inverse(v) if self.dzinv else v
        u = np.clip(u, -m.u_limit, m.u_limit)
        # advance the observer (forward Euler, as the Rust loop would)
        T = m.T
        self.x1 = x1 + T * x1d
        self.x2 = x2 + T * x2d
        self.dh = dh + T * dhd
        self.diag = dict(fd=fd.copy(), dh=dh.copy(), x1h=x1.copy(), x2h=x2.copy(), v=v.copy())
        return u


# ============================================================================ LQI

def lqi_design(m, bw=None, bw_factor=0.42, overdrive="auto", kf_target=0.6, kf_bw=None,
               kf_bw_factor=2.5, thrust_bw=200.0, thrust_noise=0.025, **kw):
    """The LQ servo and Kalman filter from the model, with the design rules of REPORT.md:
    bw = bw_factor a_m (Bryson scales of the rate and integral errors); the overdrive weight
    (v - f) chosen by bisection so that the largest thrust feedback gain K_f,ii equals
    kf_target < 1 (the loop then stays stable when the real rotor has no lag: the tachometer
    reads the previous command and v_k = -K_f v_(k-1) + ...); Kalman bandwidths
    kf_bw = kf_bw_factor a_m for the position-rate-disturbance chain and thrust_bw for the
    thrust state (proc_f = thrust_noise thrust_bw), so that the filter follows the tachometer."""
    bw = bw_factor * m.a_m if bw is None else bw
    kf_bw = kf_bw_factor * m.a_m if kf_bw is None else kf_bw
    kw.setdefault("proc_f", thrust_noise * thrust_bw)
    base = dict(bw=bw, kf_bw=kf_bw, thrust_noise=thrust_noise, **kw)
    if overdrive != "auto":
        return _lqi_design(m, overdrive=overdrive, **base)
    lo, hi = np.log(1e-4), np.log(10.0)
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        D = _lqi_design(m, overdrive=np.exp(mid), **base)
        if np.max(np.diag(D["K"][:, 4:6])) > kf_target:
            hi = mid
        else:
            lo = mid
    D = _lqi_design(m, overdrive=np.exp(lo), **base)
    D["overdrive"] = float(np.exp(lo))
    return D


def _lqi_design(m, fs=None, err_frac=0.02, bw=4.0, amp=(0.28, 0.33), v_max=None, q_int=1.0,
               meas_noise=None, thrust_noise=0.025, proc_acc=0.0, proc_f=0.0, dist=True,
               kf_bw=15.0, wd=None, resolution=(2 * np.pi / 2880, 2 * np.pi / 4096), enc_noise=1e-4,
               i_cont=None, overdrive=None):
    """Discrete LQ servo on the ZOH model [x1, x2, f, va] + integral of the error, Bryson's
    rule. Returns gains (K on the plant states, Ki on the integrals) and a steady-state Kalman
    filter on the model augmented with an input-disturbance (acceleration) state."""
    A, Bc = m.linear(amp=True)
    T = m.T if fs is None else 1.0 / fs          # the controller's sample period
    nx = A.shape[0]
    # augment with integrators of x1 - x_d (continuous), then discretise
    Aa = np.zeros((nx + 2, nx + 2))
    Aa[:nx, :nx] = A
    Aa[nx:, 0:2] = np.eye(2)
    Ba = np.vstack([Bc, np.zeros((2, 2))])
    Ad, Bd = c2d(Aa, Ba, T)
    amp = np.asarray(amp)
    e_max = err_frac * amp
    r_max = e_max * bw
    i_max = e_max / bw * q_int
    f_max = np.abs(m.B0inv) @ (e_max * bw ** 2)
    if v_max is None:
        v_max = f_max * 2.0
    Q = np.diag(np.concatenate([1 / e_max ** 2, 1 / r_max ** 2, 1 / f_max ** 2 * 1e-3,
                                1 / f_max ** 2 * 1e-3, 1 / i_max ** 2]))
    if i_cont is not None:
        # armature current i = (va - km wpv f) / Rm, weighted by the amplifier's continuous
        # rating: penalises the overdrive that speeds the rotor up
        Ci = np.zeros((2, nx + 2))
        Ci[:, 6:8] = np.eye(2) / m.r["Rm"]
        Ci[:, 4:6] = -np.eye(2) * m.r["km"] * m.wpv / m.r["Rm"]
        Q = Q + Ci.T @ Ci / i_cont ** 2
    R = np.diag(1 / np.asarray(v_max) ** 2)
    N = np.zeros((nx + 2, 2))
    if overdrive is not None:
        # the overdrive v - f (= f' / a_m, the thrust rate; ~ Rm i at low speed) weighted by
        # (Rm i_od)^-2: cost (v - f)' W (v - f) -> Q += Cf' W Cf, R += W, N = -Cf' W
        W = np.eye(2) / (m.r["Rm"] * overdrive) ** 2
        Cf = np.zeros((2, nx + 2))
        Cf[:, 4:6] = np.eye(2)
        Q = Q + Cf.T @ W @ Cf
        R = R + W
        N = -Cf.T @ W
    P = sla.solve_discrete_are(Ad, Bd, Q * T, R * T, s=N * T)
    Kall = np.linalg.solve(R * T + Bd.T @ P @ Bd, Bd.T @ P @ Ad + N.T * T)
    cl = np.linalg.eigvals(Ad - Bd @ Kall)
    # Kalman filter: model states + 2 acceleration disturbances (random walk)
    nd = 2 if dist else 0
    Ae = np.zeros((nx + nd, nx + nd))
    Ae[:nx, :nx] = A
    if dist:
        Ae[2:4, nx:nx + 2] = np.eye(2)
    Be = np.vstack([Bc, np.zeros((nd, 2))])
    Aed, Bed = c2d(Ae, Be, T)
    C = np.zeros((4, nx + nd))
    C[0:2, 0:2] = np.eye(2)
    C[2:4, 4:6] = np.eye(2)
    # measurement noise from the sensor data: encoder rounding q^2/12 plus white noise
    if meas_noise is None:
        meas_noise = np.sqrt(np.asarray(resolution) ** 2 / 12 + enc_noise ** 2)
    meas_noise = np.asarray(meas_noise, float)
    Wc = np.zeros(nx + nd)
    Wc[2:4] = proc_acc ** 2
    Wc[4:6] = proc_f ** 2
    if dist:
        # random-walk disturbance whose intensity puts the filter's position-rate-disturbance
        # chain near kf_bw: q_d = r kf_bw^6 (continuous intensities, r = noise^2 T)
        Wc[nx:] = (meas_noise ** 2 * T) * kf_bw ** 6 if wd is None else wd ** 2
    Qk = np.diag(Wc) * T + 1e-14 * np.eye(nx + nd)
    Rk = np.diag(np.concatenate([meas_noise ** 2, [thrust_noise ** 2] * 2]))
    Pk = sla.solve_discrete_are(Aed.T, C.T, Qk, Rk)
    Lk = Pk @ C.T @ np.linalg.inv(C @ Pk @ C.T + Rk)       # measurement-update gain
    ecl = np.linalg.eigvals(Aed - Aed @ Lk @ C)
    return dict(K=Kall[:, :nx], Ki=Kall[:, nx:], Ad=Aed, Bd=Bed, C=C, L=Lk, cl=cl, ecl=ecl, nx=nx,
                nd=nd, Q=Q, R=R)


def c2d(A, B, T):
    n, k = B.shape
    M = np.zeros((n + k, n + k))
    M[:n, :n] = A
    M[:n, n:] = B
    E = sla.expm(M * T)
    return E[:n, :n], E[:n, n:]


class LqiFTC:
    """u = DZ^-1( v_ff - K (x_hat - x_ref) - Ki I - d-compensation ),  x_ref, v_ff: the model's
    inverse along x_d (thrust f_ref = B0^-1 (x_d'' + d x_d' + k x_d), v_ref = f_ref + f_ref'/a_m)."""

    def __init__(self, m, n, design=None, est_kw=None, i_max=1.8, fault_comp=True, dist_comp=True,
                 aw=10.0, bumpless=True, bumpless_integral=False):
        self.bumpless = bumpless
        self.bumpless_integral = bumpless_integral
        self.m = m
        self.n = n
        self.D = design or lqi_design(m)
        self.est = FaultEstimator(m, n, **(est_kw or {}))
        self.fault_comp = fault_comp
        self.dist_comp = dist_comp
        self.i_max = i_max
        nxe = self.D["nx"] + self.D["nd"]
        self.xe = None
        self.I = np.zeros((n, 2))
        self.aw = aw
        self.v_prev = np.zeros((n, 2))
        self.diag = {}

    def lam_hat(self):
        return self.est.lam_vec if self.fault_comp else np.ones((self.n, 2))

    def ref_states(self, ref):
        m = self.m
        xd, xd1, xd2, xd3, xd4 = ref
        fr = m.B0inv @ (xd2 + m.d * xd1 + m.k * xd)
        frd = m.B0inv @ (xd3 + m.d * xd2 + m.k * xd1)
        frdd = m.B0inv @ (xd4 + m.d * xd3 + m.k * xd2)
        var = fr + frd / m.a_m                       # amplifier output needed
        vard = frd + frdd / m.a_m
        vr = var + m.amp_tau * vard                  # amplifier command
        return np.concatenate([xd, xd1, fr, var]), vr

    def step(self, t, y, w, ref):
        m, D = self.m, self.D
        f = w / m.wpv
        lam = self.est.step(t, y, f)
        h = 1.0 / lam if self.fault_comp else np.ones((self.n, 2))
        yc = y * h
        meas = np.concatenate([yc, f], axis=1)
        nx, nd = D["nx"], D["nd"]
        if self.xe is None:
            self.xe = np.zeros((self.n, nx + nd))
            self.xe[:, 0:2] = yc
            self.xe[:, 4:6] = f
            self.xe[:, 6:8] = f
            self.lam_prev = np.ones((self.n, 2))
        if self.fault_comp and self.bumpless:
            # bumpless (see BacksteppingFTC): angle, rate and disturbance estimates rescaled
            s = np.where(self.est.rescale_mask(), self.lam_prev / lam, 1.0)
            dx = np.zeros((self.n, nx))
            dx[:, 0:2] = self.xe[:, 0:2] * (s - 1)
            dx[:, 2:4] = self.xe[:, 2:4] * (s - 1)
            self.xe[:, 0:2] *= s
            self.xe[:, 2:4] *= s
            self.xe[:, nx:nx + 2] *= s
            # bumpless transfer: the integral takes up the change of -K x_hat, so the command
            # is continuous and the revealed error is removed at the loop's own pace
            if self.bumpless_integral:
                self.I = self.I - dx @ D["K"].T @ np.linalg.inv(D["Ki"]).T
            self.lam_prev = lam.copy()
        # measurement update
        innov = meas - self.xe @ D["C"].T
        if self.fault_comp:
            innov[:, 0:2] = np.where(self.est.quarantine, 0.0, innov[:, 0:2])   # see BacksteppingFTC
        xe = self.xe + innov @ D["L"].T
        xr, vr = self.ref_states(ref)
        dx = xe[:, :nx] - xr[None, :]
        v = vr[None, :] - dx @ D["K"].T - self.I @ D["Ki"].T
        if self.dist_comp and nd:
            v = v - (m.B0inv @ xe[:, nx:].T).T * 1.0   # cancel the estimated acceleration disturbance
        v_unl = v
        v = limit_thrust_command(m, v, f, self.i_max)
        u = m.dz_inverse(v)
        u = np.clip(u, -m.u_limit, m.u_limit)
        # integrator with back-calculation anti-windup (through the LQ gain's pseudo-inverse)
        e = xe[:, 0:2] - ref[0][None, :]
        Kip = np.linalg.pinv(D["Ki"])
        self.I = self.I + m.T * (e + self.aw * ((v - v_unl) @ Kip.T) * -1.0)
        # time update with the applied amplifier command (v is what the dead-zone inverse targets)
        self.xe = xe @ D["Ad"].T + v @ D["Bd"].T
        self.diag = dict(xh=xe[:, :4].copy(), dist=xe[:, nx:].copy(), v=v.copy())
        return u


# ---------------------------------------------------------------- the closed loop, heli's sampled mode

_PLANT_KEYS = ("m", "G", "l", "Jp", "Jy", "Kpp", "Kpy", "Kyp", "Kyy", "Dpp", "Dyy", "Ksp")
_ROTOR_KEYS = ("tau", "Rm", "kt", "km", "Jm", "J_prop", "b", "amp_tau", "i_peak")


def _scalar(pair) -> float:
    assert pair[0] == pair[1], "the prototype has one value for both channels"
    return float(pair[0])


def model_of(sc: dict) -> Model:
    """The prototype's Model of a scenario's ``[model]``, ``[model_dead_zone]``, limit and rate."""
    md = sc["model"]
    assert md["rotor"]["model"] == "motor" and md["rotor"]["propeller"] == "linear" and not md["gravity"]
    dz = {k: _scalar(sc["model_dead_zone"][k]) for k in ("br", "bl", "hr", "hl")}
    return Model(plant={k: md[k] for k in _PLANT_KEYS}, rotor={k: md["rotor"][k] for k in _ROTOR_KEYS},
                 dead_zone=dz, u_limit=_scalar(sc["saturation"]["limit"]), fs=sc["simulation"]["sample_rate"])


def estimator_options(sc: dict) -> dict:
    """The prototype's FaultEstimator options from ``[ftc.estimator]``."""
    e = dict(sc["ftc"]["estimator"])
    e["R0_time"] = e.pop("r0_time")
    return e


def controller_of(sc: dict, m: Model):
    """The prototype's controller of ``controller.kind`` with the scenario's settings
    (the LQ servo with the scenario's stored gains on the prototype's own model)."""
    ftc = sc["ftc"]
    assert ftc["dz_smooth"] == 0.05 and ftc["bumpless"], "the prototype's settings"
    est = estimator_options(sc)
    if sc["controller"]["kind"] == "ftc":
        return BacksteppingFTC(m, 1, gains=backstepping_gains(m, ftc["k3"], ftc["rho"], ftc["wo_factor"]),
                               est_kw=est, i_max=ftc["i_max"])
    lq = sc["ftlqr"]
    design = lqi_design(m, bw_factor=lq["bw_factor"], kf_target=lq["kf_target"],
                        kf_bw_factor=lq["kf_bw_factor"], thrust_bw=lq["thrust_bw"],
                        thrust_noise=lq["thrust_noise"], err_frac=lq["err_frac"],
                        amp=tuple(sc["reference"]["amplitude"]), resolution=tuple(sc["sensor"]["resolution"]),
                        enc_noise=_scalar(sc["sensor"]["noise"]))
    design.update(K=np.array(lq["k"]), Ki=np.array(lq["ki"]), L=np.array(lq["kalman"]))
    return LqiFTC(m, 1, design=design, est_kw=est, i_max=ftc["i_max"], aw=lq["antiwindup"])


def _round(v: np.ndarray, q: np.ndarray) -> np.ndarray:
    """x rounded to the resolution q, half away from zero (Rust's f64::round)."""
    return np.where(q > 0, np.sign(v) * np.floor(np.abs(v / np.where(q > 0, q, 1.0)) + 0.5) * q, v)


def _plant_rate(p: dict, r: dict, x: np.ndarray, rs: np.ndarray, o: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(1)-(2) with the aero2 set, gravity off, fed by the motor model's thrust w / w_per_volt."""
    wpv = r["kt"] / (r["Rm"] * r["b"] + r["kt"] * r["km"])
    f = rs[2:4] / wpv
    th, thd, psd = x[0], x[2], x[3]
    s, c = math.sin(th), math.cos(th)
    ml2 = p["m"] * p["l"] ** 2
    a12, a22 = p["Jp"] + ml2, p["Jy"] + ml2 * c * c
    acc0 = (-p["Ksp"] * th - p["Dpp"] * thd - ml2 * psd * psd * s * c + p["Kpp"] * f[0] + p["Kpy"] * f[1]) / a12
    acc1 = (-p["Dyy"] * psd + 2.0 * ml2 * thd * psd * s * c + p["Kyp"] * f[0] + p["Kyy"] * f[1]) / a22
    i = np.clip((rs[0:2] - r["km"] * rs[2:4]) / r["Rm"], -r["i_peak"], r["i_peak"])
    j = r["Jm"] + r["J_prop"]
    rate_r = np.concatenate([(o - rs[0:2]) / r["amp_tau"], (r["kt"] * i - r["b"] * rs[2:4]) / j])
    return np.array([x[2], x[3], acc0, acc1]), rate_r


def _advance(p: dict, r: dict, x: np.ndarray, rs: np.ndarray, o: np.ndarray, h: float, n: int):
    """n classical RK4 steps of h with o held."""
    for _ in range(n):
        k1 = _plant_rate(p, r, x, rs, o)
        k2 = _plant_rate(p, r, x + 0.5 * h * k1[0], rs + 0.5 * h * k1[1], o)
        k3 = _plant_rate(p, r, x + 0.5 * h * k2[0], rs + 0.5 * h * k2[1], o)
        k4 = _plant_rate(p, r, x + h * k3[0], rs + h * k3[1], o)
        x = x + h / 6.0 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        rs = rs + h / 6.0 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
    return x, rs


def _dead_zone(d: dict, u: np.ndarray) -> np.ndarray:
    br, bl, hr, hl = (np.asarray(d[k], dtype=float) for k in ("br", "bl", "hr", "hl"))
    if not d["enabled"]:
        return u
    return np.where(u >= hr, br * (u - hr), np.where(u <= hl, bl * (u - hl), 0.0))


def run_closed_loop(sc: dict) -> dict[str, np.ndarray]:
    """The scenario (``Scenario.to_dict()``: the twin's plant with the motor
    model, a lag-aware controller, the sampled mode) closed by the
    prototype's controller, every sample recorded: t, x, x_hat, u,
    u_applied, y_f, lambda_hat (the channels' mean, as heli records it) and
    lambda_channels."""
    sim, sensor = sc["simulation"], sc["sensor"]
    pl = {k: sc["plant"][k] for k in _PLANT_KEYS}
    ro = {k: sc["plant"]["rotor"][k] for k in _ROTOR_KEYS}
    assert sc["plant"]["rotor"]["model"] == "motor" and sc["plant"]["rotor"]["slew"] == 0.0
    m = model_of(sc)
    ctl = controller_of(sc, m)
    period = 1.0 / sim["sample_rate"]
    substeps = round(period / sim["dt"])
    steps = round(sim["t_end"] / period)
    amp, q = np.asarray(sc["reference"]["amplitude"]), np.asarray(sensor["resolution"], dtype=float)
    sigma = np.asarray(sensor["noise"], dtype=float)
    gen = SplitMix64(sensor["seed"])
    draw = (lambda: sigma * gen.normal_pair()) if np.any(sigma != 0) else (lambda: np.zeros(2))
    x, rs, noise = np.asarray(sim["x0"], dtype=float), np.zeros(4), draw()
    limit = np.asarray(sc["saturation"]["limit"], dtype=float)
    rec: dict[str, list] = {k: [] for k in ("t", "x", "x_hat", "u", "u_applied", "y_f", "lambda_channels")}
    for k in range(steps + 1):
        t = k * period
        gain = np.asarray(sc["fault"]["lam"]) if t > sc["fault"]["Tf"] else np.ones(2)
        y = gain * (_round(x[0:2], q) + noise)
        s, c = math.sin(t), math.cos(t)
        ref = (amp * s, amp * c, -amp * s, -amp * c, amp * s)
        u = ctl.step(t, y[None, :], rs[None, 2:4], ref)[0]
        o = _dead_zone(sc["dead_zone"], np.clip(u, -limit, limit) if sc["saturation"]["enabled"] else u)
        d = ctl.diag
        x_hat = np.concatenate([d["x1h"][0], d["x2h"][0]]) if "x1h" in d else d["xh"][0]
        for name, v in (("t", t), ("x", x), ("x_hat", x_hat), ("u", u), ("u_applied", o), ("y_f", y),
                        ("lambda_channels", ctl.lam_hat()[0])):
            rec[name].append(np.array(v, dtype=float))
        if k < steps:
            x, rs = _advance(pl, ro, x, rs, o, sim["dt"], substeps)
            noise = draw()
    out = {k: np.asarray(v) for k, v in rec.items()}
    out["lambda_hat"] = out["lambda_channels"].mean(axis=1)
    return out
