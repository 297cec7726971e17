"""Independent numpy reference of the `heli` closed loop (continuous mode).

Written from ``docs/model.md`` and ``docs/scenario.md`` only -- deliberately not
from the Rust core -- so that ``tests/test_reference_impl.py`` compares two
transcriptions of the same specification. Equation numbers are the paper's
("Neuro-Learning Based Fault-Tolerant Control of a 2-DOF Helicopter System With
Sensor Fault and Unknown Dead Zone").

Entry point: :func:`simulate_reference`, which takes a scenario as the nested
dict of ``docs/scenario.md`` (``Scenario.to_dict()``) and returns the recorded
signals as numpy arrays. :func:`default_scenario` builds the documented
defaults (the ``case_b_proposed`` values) by hand, for runs without ``heli``.

Closed-loop state (one flat vector, integrated by classical RK4 with step dt)::

    y = [x (4), x_hat (4), h_hat, W_obs (N x 2, row-major), zeta_hat,
         W3 (N x 2, row-major), alpha1_f (2), Omega_f, Fy (4), Fphi (4)]

(Fy = [q1_1, q1_2, q2_1, q2_2] and Fphi = [p1_1, p1_2, p2_1, p2_2] are the
filters of the regressor estimator.) The control u is recomputed inside every
RK4 stage from that stage's state; the sensor noise n is drawn at t = 0 and
after every RK4 step of dt and held over the step (all four stages, both
parts of a step split at Tf). The fault time is an event of the step grid
(:class:`FaultEvent`): each step, and each of its stages, is on one side of Tf.
The wind of ``docs/wind.md`` (:class:`Wind`) is a torque held over each
``disturbance.sample_dt``, a whole number of steps, added to the plant's
accelerations divided by a12, a22.

Readings taken where docs/model.md leaves room:

- Step 13 "laws evaluated with the final u": after the alpha1_iterations
  passes u_{k+1} = U(u_k), the observer derivative x_hat2' takes O_obs of the
  final u, and the zeta law (56) takes the gamma the final u was built on
  (the pass from the previous iterate), not a gamma re-evaluated at the final
  u: (59)-(60) cancel z2^T gamma of the control (55) against the same
  z2^T gamma of (56). The two readings differ visibly only at
  alpha1_iterations = 1 (~4e-8 relative in x over 2 s across the fault).
- alpha1_dot = "filter": z2 = x_hat2 - alpha1 with the unfiltered alpha1
  (step 6); the filter state only supplies alpha1' = (alpha1 - alpha1_f)/tau.
- observer.dead_zone_signal = "command": O_obs(u) = u, the unsaturated command.
- ``model.uncertainty`` is not used: the observer and controller use only
  A, B of the ``model`` set; e5' uses the model's A(x) + B(x) O_obs(u) at the
  true state, without DeltaA.
- no_fault_compensation: h_hat keeps its initial value ``observer.h0``.
- RK4 stage times are t_k + dt/2 and t_k + dt with t_k = k*dt (not (k+1)*dt);
  they enter only the reference x_d (the side of Tf is the step's).
- Step 10, h_c' with law = "regressor": "on a bound" is h_hat equal to it
  (as at the start, h0 = 1 = 1/lam_max); an h_hat beyond a bound (an RK4
  stage can overshoot; the anti-windup term pulls it back) gives h_c' = 0,
  since the clamp holds h_c there. h_c' uses the same h_hat' as step 13 (it
  does not depend on u, phi entering only Fphi').
- Step 10, z1_dot = "printed": x1_c' = x_hat2 + e5_c whatever controller.z1;
  yf_dot applies only to z1 = "hhat_yf" with z1_dot = "consistent".
- Divergence (docs/model.md "When a run has diverged"), at every sample k dt
  (x and the first-stage u there) before it is recorded: the records are
  those before it. The value is |.| of the first offender (x0..x3, then
  u0, u1), the non-finite value itself for non_finite; "any controller
  state" is the whole state after x (x_hat, h_hat, the weights, zeta_hat,
  alpha1_f, Omega_f, Fy, Fphi).
- States a controller does not use (W3 for the comparison, Omega_f for the
  others, alpha1_f in the analytic mode, Fy and Fphi with estimator.law =
  "paper") have zero derivative.
- h_c (the projected h_hat) replaces h_hat everywhere in the evaluation,
  including alpha1(0) for the filter's initial value; the leakage term
  r2 h_hat of (33) only runs with law = "paper", where h_c = h_hat.
- The measurement y_f = lam(t) (Q(x1) + n) is used wherever y_f appears (the
  innovation, z1, the network input "estimate", (33), the regressor filters,
  the initial Fy and alpha1_f) and is what y_f records; the truth modes use
  the true x1.
- Q rounds half away from zero (docs/model.md says only "round").
- Noise: one Box-Muller pair per draw (two SplitMix64 outputs, u1 first),
  channel 0 gets the cos, channel 1 the sin; the generator is drawn whatever
  sigma is. The draw at t = 0 is the one used by the initial state and the
  first step.
- Regressor estimator: phi takes the same O_obs(u) of the final u as the
  observer; z uses the measured y_f of the stage; the estimator is one
  common scalar (dot products over the channels).
"""

from __future__ import annotations

import copy
import itertools
import math
from dataclasses import dataclass

import numpy as np

__all__ = ["simulate_reference", "default_scenario", "ClosedLoop", "SplitMix64", "FaultEvent",
           "FAULT_SNAP"]


# --------------------------------------------------------------------------
# small helpers
# --------------------------------------------------------------------------
def _vec(value, n: int = 2) -> np.ndarray:
    """A per-channel vector; a scalar is broadcast (docs/scenario.md)."""
    a = np.asarray(value, dtype=float)
    if a.ndim == 0:
        return np.full(n, float(a))
    if a.shape != (n,):
        raise ValueError(f"expected a scalar or a length-{n} vector, got shape {a.shape}")
    return a.copy()


_MASK64 = (1 << 64) - 1


class SplitMix64:
    """SplitMix64 (docs/model.md "Sensor fault ... and the sensors"), uint64
    arithmetic on Python ints masked to 64 bits."""

    def __init__(self, seed: int):
        self.state = int(seed) & _MASK64

    def next(self) -> int:
        self.state = (self.state + 0x9E3779B97F4A7C15) & _MASK64
        z = self.state
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & _MASK64
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & _MASK64
        return z ^ (z >> 31)

    def uniform(self) -> float:
        """((next >> 11) + 1) / 2^53, in (0, 1]."""
        return ((self.next() >> 11) + 1) / 9007199254740992.0

    def normal_pair(self) -> np.ndarray:
        """Box-Muller: sqrt(-2 ln u1) [cos(2 pi u2), sin(2 pi u2)], u1 drawn first."""
        u1 = self.uniform()
        u2 = self.uniform()
        r = math.sqrt(-2.0 * math.log(u1))
        a = 2.0 * math.pi * u2
        return np.array([r * math.cos(a), r * math.sin(a)])


#: XORed into disturbance.seed (docs/wind.md: a stream of its own).
_WIND_STREAM = 0x57494E445F475553


class Wind:
    """The gusts of docs/wind.md: tau = mean + g_k on [k D, (k + 1) D), with
    g_0 = sigma w_0 and g_{k+1} = a g_k + sqrt(1 - a^2) sigma w_{k+1},
    a = exp(-2 pi f_c D), w a Box-Muller pair of SplitMix64(seed ^ stream)."""

    def __init__(self, cfg: dict):
        self.sigma, self.mean = _vec(cfg["amplitude"]), _vec(cfg["mean"])
        self.active = cfg["kind"] == "gusts" and bool(np.any(self.sigma != 0) or np.any(self.mean != 0))
        self.sample_dt = float(cfg["sample_dt"])
        self.a = math.exp(-2.0 * math.pi * float(cfg["bandwidth"]) * self.sample_dt)
        self.b = math.sqrt(1.0 - self.a * self.a)
        self.gen = SplitMix64(int(cfg["seed"]) ^ _WIND_STREAM)
        self.g = self.sigma * self.gen.normal_pair() if self.active else np.zeros(2)

    def torque(self) -> np.ndarray:
        return self.mean + self.g if self.active else np.zeros(2)

    def next(self) -> None:
        if self.active:
            self.g = self.g * self.a + (self.gen.normal_pair() * self.b) * self.sigma


def _round_half_away(v: float) -> float:
    """round(v) with ties away from zero, as C's round() (v - trunc(v) is exact)."""
    t = math.trunc(v)
    if abs(v - t) >= 0.5:
        t += math.copysign(1.0, v)
    return float(t)


def _choice(value, allowed, key):
    if value not in allowed:
        raise ValueError(f"{key} = {value!r}: expected one of {allowed}")
    return value


# --------------------------------------------------------------------------
# Plant (1)-(7)
# --------------------------------------------------------------------------
@dataclass(frozen=True)
class PlantModel:
    """One parameter set of (1)-(2) (the true ``plant`` or the believed ``model``)."""

    m: float
    G: float
    l: float
    Jp: float
    Jy: float
    Kpp: float
    Kpy: float
    Kyp: float
    Kyy: float
    Dpp: float
    Dyy: float
    Ksp: float
    gravity: bool
    uncertainty: float

    @classmethod
    def from_dict(cls, d: dict) -> "PlantModel":
        if d.get("rotor", {}).get("model", "off") != "off":
            raise NotImplementedError("the reference models no rotors (plant.rotor.model = \"off\")")
        return cls(
            m=float(d["m"]), G=float(d["G"]), l=float(d["l"]),
            Jp=float(d["Jp"]), Jy=float(d["Jy"]),
            Kpp=float(d["Kpp"]), Kpy=float(d["Kpy"]),
            Kyp=float(d["Kyp"]), Kyy=float(d["Kyy"]),
            Dpp=float(d["Dpp"]), Dyy=float(d["Dyy"]),
            Ksp=float(d["Ksp"]), gravity=bool(d["gravity"]),
            uncertainty=float(d["uncertainty"]),
        )

    def drift_input(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """A(x) (2,) and B(x) (2, 2) of (6)-(7), with erratum 1 of docs/errata.md (A the 2-vector).

        a11 = -g m G l cos(th) - Ksp th - Dpp th' - m l^2 psi'^2 sin(th) cos(th)
        a12 = Jp + m l^2
        a21 = -Dyy psi' + 2 m l^2 th' psi' sin(th) cos(th)
        a22 = Jy + m l^2 cos(th)^2
        A = [a11/a12, a21/a22],  B = [[Kpp, Kpy]/a12, [Kyp, Kyy]/a22]
        """
        th, _psi, thd, psid = x
        s, c = math.sin(th), math.cos(th)
        ml2 = self.m * self.l * self.l
        g_on = 1.0 if self.gravity else 0.0
        a11 = (-g_on * self.m * self.G * self.l * c - self.Ksp * th
               - self.Dpp * thd - ml2 * psid * psid * s * c)
        a12 = self.Jp + ml2
        a21 = -self.Dyy * psid + 2.0 * ml2 * thd * psid * s * c
        a22 = self.Jy + ml2 * c * c
        A = np.array([a11 / a12, a21 / a22])
        B = np.array([[self.Kpp / a12, self.Kpy / a12],
                      [self.Kyp / a22, self.Kyy / a22]])
        return A, B

    def delta_a(self, x: np.ndarray) -> np.ndarray:
        """DeltaA(x) of (4)/(10) as chosen in docs/model.md (the paper never states it):
        a * [tanh(th') cos(psi), sin(th) tanh(psi')]."""
        a = self.uncertainty
        th, psi, thd, psid = x
        return np.array([a * math.tanh(thd) * math.cos(psi),
                         a * math.sin(th) * math.tanh(psid)])


# --------------------------------------------------------------------------
# Actuator (8), fault (18)/(21), reference
# --------------------------------------------------------------------------
@dataclass(frozen=True)
class Actuator:
    """Saturation then the asymmetric dead zone O of (8), per channel."""

    sat_enabled: bool
    limit: np.ndarray
    dz_enabled: bool
    br: np.ndarray
    bl: np.ndarray
    hr: np.ndarray
    hl: np.ndarray

    def saturate(self, u: np.ndarray) -> np.ndarray:
        """u_sat = clamp(u, -limit, limit) when saturation is enabled."""
        if not self.sat_enabled:
            return u
        return np.minimum(np.maximum(u, -self.limit), self.limit)

    def dead_zone(self, u: np.ndarray) -> np.ndarray:
        """O(u) of (8): br (u - hr) for u >= hr, 0 inside, bl (u - hl) for u <= hl."""
        if not self.dz_enabled:
            return u
        out = np.zeros(2)
        for j in range(2):
            if u[j] >= self.hr[j]:
                out[j] = self.br[j] * (u[j] - self.hr[j])
            elif u[j] <= self.hl[j]:
                out[j] = self.bl[j] * (u[j] - self.hl[j])
        return out

    def applied(self, u: np.ndarray) -> np.ndarray:
        """u_applied = O(u_sat): what reaches the plant."""
        return self.dead_zone(self.saturate(u))


def fault_gain(lam: np.ndarray, faulty: bool) -> np.ndarray:
    """lam(t) of (18): 1 for t <= Tf, ``fault.lam`` (per channel) for t > Tf.

    The side of Tf is passed as ``faulty`` rather than compared on t: in
    continuous mode it belongs to the sample or RK4 step (docs/model.md
    "Integration"; see :class:`FaultEvent`)."""
    return lam if faulty else np.ones(2)


#: docs/model.md "Integration": a Tf within this many dt of a step instant k dt
#: is taken as that instant.
FAULT_SNAP = 1e-9


@dataclass(frozen=True)
class FaultEvent:
    """The fault time as a time event of the RK4 grid (docs/model.md "Integration").

    Every step lies wholly on one side of Tf. With ``k`` the step index of Tf:
    the sample at k dt is faulty iff its index is > k (t > Tf is false at Tf
    itself); on the grid (``split is None``) the step starting at k dt = Tf is
    faulty in all four stages; a Tf strictly inside step k splits that step
    at ``split`` = Tf into an RK4 step of Tf - k dt, healthy, and one of
    (k + 1) dt - Tf, faulty.
    """

    k: float  # an int, or +inf when the fault never comes
    split: float | None

    @classmethod
    def on_grid(cls, Tf: float, dt: float) -> "FaultEvent":
        r = Tf / dt
        if not math.isfinite(r):
            return cls(k=math.inf if r > 0 else -math.inf, split=None)
        k = round(r)
        if abs(Tf - k * dt) <= FAULT_SNAP * dt:
            return cls(k=k, split=None)
        return cls(k=math.floor(r), split=Tf)

    def sample_faulty(self, i: int) -> bool:
        """lam of the sample at i dt: faulty iff i dt > Tf."""
        return i > self.k

    def step_faulty(self, i: int) -> bool:
        """The side of the whole step from i dt (not asked of a split step)."""
        return i >= self.k if self.split is None else i > self.k

    def splits(self, i: int) -> bool:
        return self.split is not None and i == self.k


@dataclass(frozen=True)
class Sensor:
    """The sensors of docs/model.md: y_f = lam(t) (Q(x1) + n)."""

    noise: np.ndarray
    resolution: np.ndarray
    seed: int

    def quantise(self, x1: np.ndarray) -> np.ndarray:
        """Q(x1) = q round(x1 / q) per channel; q = 0 leaves the channel alone."""
        out = np.array(x1, dtype=float)
        for j in range(2):
            q = self.resolution[j]
            if q != 0.0:
                out[j] = q * _round_half_away(out[j] / q)
        return out

    def generator(self) -> SplitMix64:
        return SplitMix64(self.seed)

    def draw(self, gen: SplitMix64) -> np.ndarray:
        """n = sigma g, g a Box-Muller pair."""
        return self.noise * gen.normal_pair()


@dataclass(frozen=True)
class Reference:
    """x_d = offset + amplitude sin(omega t + phase) and its first two derivatives."""

    amplitude: np.ndarray
    omega: np.ndarray
    phase: np.ndarray
    offset: np.ndarray

    def __call__(self, t: float):
        arg = self.omega * t + self.phase
        s, c = np.sin(arg), np.cos(arg)
        xd = self.offset + self.amplitude * s
        xd1 = self.amplitude * self.omega * c
        xd2 = -self.amplitude * self.omega * self.omega * s
        return xd, xd1, xd2


# --------------------------------------------------------------------------
# RBF networks (16)
# --------------------------------------------------------------------------
def rbf_centres(spec: dict, nodes: int, n_inputs: int) -> np.ndarray:
    """Centres c_i (N x I) of the Gaussian network (16), per docs/model.md "RBF networks".

    - grid: full tensor grid, L = N^(1/I) levels linspace(-half_range_k, half_range_k, L)
    - diagonal: c_i = t_i * half_range, t = linspace(-1, 1, N)
    - explicit: the given N x I array
    """
    layout = _choice(spec["layout"], ("grid", "diagonal", "explicit"), "rbf.*.layout")
    half = _vec(spec["half_range"], n_inputs)
    if layout == "grid":
        levels = int(round(nodes ** (1.0 / n_inputs)))
        if levels ** n_inputs != nodes:
            raise ValueError(f"grid layout needs nodes = L^{n_inputs}; got {nodes}")
        axes = [np.linspace(-h, h, levels) for h in half]
        return np.array(list(itertools.product(*axes)), dtype=float)
    if layout == "diagonal":
        t = np.linspace(-1.0, 1.0, nodes)
        return t[:, None] * half[None, :]
    centres = np.asarray(spec["centres"], dtype=float)
    if centres.shape != (nodes, n_inputs):
        raise ValueError(f"explicit centres must be {nodes} x {n_inputs}, got {centres.shape}")
    return centres


def rbf(X: np.ndarray, centres: np.ndarray, width: float) -> np.ndarray:
    """S(X) of (16): s_i = exp(-|X - c_i|^2 / b_w^2), vectorised over the N nodes."""
    d = X[None, :] - centres
    return np.exp(-np.einsum("ij,ij->i", d, d) / (width * width))


# --------------------------------------------------------------------------
# The closed loop
# --------------------------------------------------------------------------
class ClosedLoop:
    """The closed loop of docs/model.md as an ODE y' = f(t, y).

    The state layout is in the module docstring; :meth:`evaluate` is
    "One evaluation of the controller" (steps 1-13) plus the plant (3)-(4).
    """

    def __init__(self, cfg: dict):
        self.cfg = cfg
        self.plant = PlantModel.from_dict(cfg["plant"])
        self.model = PlantModel.from_dict(cfg["model"])
        #: The wind torque (N m) held over the current grid interval (docs/wind.md).
        self.wind_torque = np.zeros(2)

        dz, sat = cfg["dead_zone"], cfg["saturation"]
        self.act = Actuator(
            sat_enabled=bool(sat["enabled"]), limit=_vec(sat["limit"]),
            dz_enabled=bool(dz["enabled"]), br=_vec(dz["br"]), bl=_vec(dz["bl"]),
            hr=_vec(dz["hr"]), hl=_vec(dz["hl"]),
        )

        mdz = cfg["model_dead_zone"]
        # O_nom: the saturation (known limits), then (8) with [model_dead_zone]
        self.act_nom = Actuator(
            sat_enabled=bool(sat["enabled"]), limit=_vec(sat["limit"]),
            dz_enabled=bool(mdz["enabled"]), br=_vec(mdz["br"]), bl=_vec(mdz["bl"]),
            hr=_vec(mdz["hr"]), hl=_vec(mdz["hl"]),
        )

        sen = cfg["sensor"]
        self.sensor = Sensor(noise=_vec(sen["noise"]), resolution=_vec(sen["resolution"]),
                             seed=int(sen["seed"]))

        self.lam = _vec(cfg["fault"]["lam"])
        self.Tf = float(cfg["fault"]["Tf"])

        sim = cfg["simulation"]
        env = sim["envelope"]
        self.divergence_limit = float(sim["divergence_limit"])
        self.command_limit = float(sim["command_limit"])
        self.envelope = (bool(env["enabled"]), float(env["pitch"]),
                         float(env["yaw_error"]), float(env["rate"]))

        r = cfg["reference"]
        self.ref = Reference(_vec(r["amplitude"]), _vec(r["omega"]),
                             _vec(r["phase"]), _vec(r["offset"]))

        n = int(cfg["rbf"]["nodes"])
        self.N = n
        # "fast" (a vectorised polynomial within 1e-15 of libm) and "libm" differ
        # by round-off only: the reference uses numpy's exp for both.
        _choice(cfg["rbf"].get("exp", "libm"), ("fast", "libm"), "rbf.exp")
        ro, rc = cfg["rbf"]["observer"], cfg["rbf"]["controller"]
        self.C_obs = rbf_centres(ro, n, 4)
        self.w_obs = float(ro["width"])
        self.C_ctrl = rbf_centres(rc, n, 8)
        self.w_ctrl = float(rc["width"])

        o = cfg["observer"]
        self.P1 = np.array([float(o["P11"]), float(o["P12"])])
        self.P2 = np.array([float(o["P21"]), float(o["P22"])])
        self.Lam_obs = np.array([float(o["Lambda1"]), float(o["Lambda2"])])
        self.lam_obs = np.array([float(o["lambda1"]), float(o["lambda2"])])
        self.r1, self.r2 = float(o["r1"]), float(o["r2"])
        self.h0 = float(o["h0"])
        self.x_hat0 = _vec(o["x_hat0"], 4)
        self.h_law = _choice(o["h_law"], ("corrected", "printed"), "observer.h_law")
        self.e_pos = _choice(o["e_pos"], ("truth", "innovation"), "observer.e_pos")
        self.e_vel = _choice(o["e_vel"], ("truth", "zero", "innovation"), "observer.e_vel")
        self.dz_signal = _choice(o["dead_zone_signal"], ("truth", "command", "nominal"),
                                 "observer.dead_zone_signal")

        c = cfg["controller"]
        self.kind = _choice(c["kind"], ("proposed", "comparison", "no_fault_compensation"),
                            "controller.kind")
        self.c1, self.c2 = _vec(c["c1"]), _vec(c["c2"])
        self.lambda3, self.sigma3 = float(c["lambda3"]), float(c["sigma3"])
        self.lambda4, self.sigma4 = float(c["lambda4"]), float(c["sigma4"])
        self.epsilon = float(c["epsilon"])
        self.zeta0 = float(c["zeta0"])
        self.d1, self.lambda5, self.sigma5 = float(c["d1"]), float(c["lambda5"]), float(c["sigma5"])
        self.omega0 = float(c["omega0"])
        self.s = {"lyapunov": 1.0, "printed": -1.0}[
            _choice(c["c2_sign"], ("lyapunov", "printed"), "controller.c2_sign")]
        self.alpha1_dot_mode = _choice(c["alpha1_dot"], ("analytic", "filter"),
                                       "controller.alpha1_dot")
        self.iterations = int(c["alpha1_iterations"])
        if not 1 <= self.iterations <= 50:
            raise ValueError("controller.alpha1_iterations must be in 1..=50")
        self.tau = float(c["filter_tau"])
        self.z1_mode = _choice(c["z1"], ("hhat_yf", "truth"), "controller.z1")
        self.z1_dot = _choice(c["z1_dot"], ("consistent", "printed"), "controller.z1_dot")
        self.yf_dot = _choice(c["yf_dot"], ("truth", "observer", "x_hat2"), "controller.yf_dot")
        self.e5_mode = _choice(c["e5"], ("truth", "zero"), "controller.e5")
        self.net_input = _choice(c["network_input"], ("truth", "estimate"),
                                 "controller.network_input")

        est = cfg["estimator"]
        self.est_law = _choice(est["law"], ("paper", "regressor"), "estimator.law")
        self.omega_f = float(est["omega_f"])
        self.est_gamma = float(est["gamma"])
        self.kappa = float(est["kappa"])
        self.lam_min, self.lam_max = float(est["lam_min"]), float(est["lam_max"])
        self.rate_limit = float(est["rate_limit"])
        self.aw_tau = float(est["antiwindup_tau"])
        # the model's degree-1 terms d = [Dpp/a12, Dyy/a22(0)], k = [Ksp/a12, 0]
        md = self.model
        ml2 = md.m * md.l * md.l
        a12, a22_0 = md.Jp + ml2, md.Jy + ml2
        self.d_est = np.array([md.Dpp / a12, md.Dyy / a22_0])
        self.k_est = np.array([md.Ksp / a12, 0.0])

        # state layout
        self.i_x = slice(0, 4)
        self.i_xh = slice(4, 8)
        self.i_h = 8
        self.i_wo = slice(9, 9 + 2 * n)
        self.i_zeta = 9 + 2 * n
        self.i_w3 = slice(10 + 2 * n, 10 + 4 * n)
        self.i_a1f = slice(10 + 4 * n, 12 + 4 * n)
        self.i_om = 12 + 4 * n
        self.i_fy = slice(13 + 4 * n, 17 + 4 * n)
        self.i_fphi = slice(17 + 4 * n, 21 + 4 * n)
        self.size = 21 + 4 * n

    # ---- initial state ------------------------------------------------
    def initial_state(self, n: np.ndarray | None = None, faulty: bool = False) -> np.ndarray:
        """x0, x_hat0, h0, W_obs = 0, zeta0, W3 = 0, alpha1_f = alpha1(0), omega0,
        Fy = [y_f(0), 0, 0], Fphi = [h0 k y_f(0), 0, 0]; n is the noise drawn at
        t = 0, ``faulty`` the side of Tf of the sample at t = 0."""
        n = np.zeros(2) if n is None else n
        sim = self.cfg["simulation"]
        y = np.zeros(self.size)
        y[self.i_x] = _vec(sim["x0"], 4)
        y[self.i_xh] = self.x_hat0
        y[self.i_h] = self.h0
        y[self.i_zeta] = self.zeta0
        y[self.i_om] = self.omega0
        y[self.i_a1f] = self._alpha1(0.0, y, n, faulty)
        fy = np.zeros(4)
        fy[:2] = self.measure(faulty, y[self.i_x], n)
        y[self.i_fy] = fy
        fphi = np.zeros(4)
        fphi[:2] = self.h0 * self.k_est * fy[:2]
        y[self.i_fphi] = fphi
        return y

    def measure(self, faulty: bool, x: np.ndarray, n: np.ndarray) -> np.ndarray:
        """y_f = lam(t) (Q(x1) + n) (18), (21) with the sensors of docs/model.md."""
        return fault_gain(self.lam, faulty) * (self.sensor.quantise(x[:2]) + n)

    def h_c(self, h: float) -> float:
        """The h_hat the evaluation uses: h_hat ("paper") or
        clamp(h_hat, 1/lam_max, 1/lam_min) ("regressor")."""
        if self.est_law == "paper":
            return h
        return min(max(h, 1.0 / self.lam_max), 1.0 / self.lam_min)

    def _alpha1(self, t: float, y: np.ndarray, n: np.ndarray, faulty: bool) -> np.ndarray:
        """alpha1 = -c1 z1 - e5_c + x_d' of (48), with z1 of (43) (step 5-6)."""
        x, xh, h = y[self.i_x], y[self.i_xh], self.h_c(y[self.i_h])
        yf = self.measure(faulty, x, n)
        xd, xd1, _ = self.ref(t)
        x1c = h * yf if self.z1_mode == "hhat_yf" else x[:2]
        z1 = x1c - xd
        e5c = x[2:] - xh[2:] if self.e5_mode == "truth" else np.zeros(2)
        return -self.c1 * z1 - e5c + xd1

    # ---- the h_hat law (step 13) and the rate of h_c (step 10) ----------
    def _h_rate(self, y: np.ndarray, h: float, yf: np.ndarray,
                e_pos: np.ndarray, e_vel: np.ndarray):
        """h_hat' of step 13 and, for the regressor, Fy' = [q2, q2'].

        Neither depends on u (phi, which does, enters only Fphi'), so the same
        numbers serve h_c' in alpha1' (step 10) and the laws (step 13).
        Returns (h_hat', Fy' or None); h_hat' = 0 without fault compensation.
        """
        if self.kind == "no_fault_compensation":
            return 0.0, None  # h_hat stays at h0; the estimator is off too
        if self.est_law == "paper":
            # (33), observer.h_law
            P11, P12 = self.P1
            P21, P22 = self.P2
            pos = P11 * e_pos[0] * yf[0] + P12 * e_pos[1] * yf[1]
            vel = P21 * e_vel[0] * yf[0] + P22 * e_vel[1] * yf[1]
            if self.h_law == "corrected":
                return self.r1 * (pos + vel) - self.r2 * h, None
            return self.r1 * pos + vel - self.r2 * h, None
        # the regressor estimator (docs/model.md "The regressor estimator")
        h_hat = y[self.i_h]
        Fy, Fphi = y[self.i_fy], y[self.i_fphi]
        q1, q2 = Fy[:2], Fy[2:]
        p1 = Fphi[:2]
        w = self.omega_f
        q2_dot = w * w * (yf - q1) - 2.0 * w * q2
        z = q2_dot + self.d_est * q2 + self.k_est * q1
        psi = p1
        lam_c = 1.0 / h
        eps = z - lam_c * psi
        g = self.est_gamma * (psi @ eps) / (1.0 + self.kappa * (psi @ psi))
        if self.rate_limit > 0.0:
            g = min(max(g, -self.rate_limit), self.rate_limit)
        # projection, tested on h_c (which the clamp puts exactly on its bounds)
        if (h <= 1.0 / self.lam_max and g > 0.0) or (h >= 1.0 / self.lam_min and g < 0.0):
            g = 0.0
        h_dot = -h * h * g + (h - h_hat) / self.aw_tau
        return h_dot, np.concatenate([q2, q2_dot])

    def _h_c_rate(self, h_hat: float, h_dot: float) -> float:
        """h_c' (step 10): h_hat' with law = "paper"; with "regressor" h_hat' when
        1/lam_max < h_hat < 1/lam_min or on a bound moving inwards, else 0 (the
        clamp holds h_c); 0 without fault compensation (h_dot = 0 then)."""
        if self.est_law == "paper":
            return h_dot
        lo, hi = 1.0 / self.lam_max, 1.0 / self.lam_min
        if lo < h_hat < hi or (h_hat == lo and h_dot > 0.0) or (h_hat == hi and h_dot < 0.0):
            return h_dot
        return 0.0

    # ---- one evaluation -----------------------------------------------
    def evaluate(self, t: float, y: np.ndarray, n: np.ndarray | None = None,
                 faulty: bool = False):
        """f(t, y) of the closed loop; returns (y', u) with u the control (55)/(65).
        n is the sensor noise held over the current step, ``faulty`` the side of
        Tf of the step (docs/model.md "Integration").

        Steps follow docs/model.md "One evaluation of the controller".
        """
        N = self.N
        n = np.zeros(2) if n is None else n
        x, xh, h_hat = y[self.i_x], y[self.i_xh], y[self.i_h]
        h = self.h_c(h_hat)  # h_c: "h_hat" below means h_c throughout
        W_obs = y[self.i_wo].reshape(N, 2)
        zeta = y[self.i_zeta]
        W3 = y[self.i_w3].reshape(N, 2)
        a1f = y[self.i_a1f]
        Om = y[self.i_om]
        x1, x2, xh1, xh2 = x[:2], x[2:], xh[:2], xh[2:]

        # sensor (18), (21)
        lam_t = fault_gain(self.lam, faulty)
        yf = self.measure(faulty, x, n)
        # 1. reference
        xd, xd1, xd2 = self.ref(t)
        # 2. innovation, output injection of (22)-(23)
        nu = h * yf - xh1
        # 3. errors of (27) used by (33)-(35)
        e_pos = x1 - xh1 if self.e_pos == "truth" else nu
        if self.e_vel == "truth":
            e_vel = x2 - xh2
        elif self.e_vel == "innovation":
            e_vel = nu
        else:
            e_vel = np.zeros(2)
        # 4. observer network (26)
        S1 = rbf(xh, self.C_obs, self.w_obs)
        dA_hat = W_obs.T @ S1
        # 5. z1 (43)
        x1c = h * yf if self.z1_mode == "hhat_yf" else x1
        z1 = x1c - xd
        # 6. virtual control (48), z2 (44)
        e5c = x2 - xh2 if self.e5_mode == "truth" else np.zeros(2)
        alpha1 = -self.c1 * z1 - e5c + xd1
        z2 = xh2 - alpha1
        # 7. controller network (51)
        if self.net_input == "truth":
            X = np.concatenate([x1, x2, xh1, xh2])
        else:
            X = np.concatenate([h * yf, xh2, xh1, xh2])
        S3 = rbf(X, self.C_ctrl, self.w_ctrl)
        W3S = W3.T @ S3

        A_hat, B_hat = self.model.drift_input(xh)
        B_hat_inv = _inverse2(B_hat)
        A_mx, B_mx = self.model.drift_input(x)  # the model at the true state (e5')

        # 9. observer (22)-(23): x_hat2' = xh2_free + B(x_hat) O_obs(u)
        xh1_dot = xh2 + self.P1 * nu
        xh2_free = A_hat + self.P2 * nu + dA_hat
        # 13. h_hat' (independent of u), needed by h_c' in step 10
        h_dot, fy_dot = self._h_rate(y, h, yf, e_pos, e_vel)
        # 10. x1_c', the u-independent part of alpha1' (analytic)
        if self.z1_dot == "printed":
            x1c_dot = xh2 + e5c  # (45) as printed: z1' = x2 - x_d'
        elif self.z1_mode == "truth":
            x1c_dot = x2
        elif self.yf_dot == "truth":
            # (h_c y_f)' = h_c' y_f + h_c lam(t) x2
            x1c_dot = self._h_c_rate(h_hat, h_dot) * yf + h * lam_t * x2
        elif self.yf_dot == "x_hat2":
            x1c_dot = self._h_c_rate(h_hat, h_dot) * yf + xh2  # h_c' y_f, and x_hat2 for h_c y_f'
        else:
            x1c_dot = xh1_dot  # the observer's rate of x_hat1 (22)
        # 11. the u-independent part of gamma, (53) / (66)
        gamma_free = A_hat + self.P2 * nu + self.s * self.c2 * z2 + z1
        if self.kind == "comparison":
            gamma_free = gamma_free + dA_hat + np.tanh(z2 / self.d1) * Om
        else:
            gamma_free = gamma_free + W3S
        z2z2 = z2 @ z2
        B_inv_z2 = B_hat_inv @ z2

        def o_obs(u):
            """8. the dead-zone signal seen by the observer."""
            if self.dz_signal == "truth":
                return self.act.applied(u)
            if self.dz_signal == "nominal":
                return self.act_nom.applied(u)
            return u

        def pass_(u):
            """One pass u -> (x_hat2'(u) of (23), alpha1'(u), gamma(u) of (53)/(66),
            U(u) = the control (55)/(65) built on that gamma)."""
            o = o_obs(u)
            xh2_dot = xh2_free + B_hat @ o
            # 10. alpha1'
            if self.alpha1_dot_mode == "filter":
                a1d = (alpha1 - a1f) / self.tau
            else:
                if self.e5_mode == "truth":
                    e5_dot = (A_mx + B_mx @ o) - xh2_dot
                else:
                    e5_dot = np.zeros(2)
                a1d = -self.c1 * (x1c_dot - xd1) - e5_dot + xd2
            # 11. gamma
            g = gamma_free - a1d
            # 12. control (55) / (65)
            gg = g @ g
            u_next = -B_inv_z2 * (zeta * zeta * gg
                                  / math.sqrt(zeta * zeta * z2z2 * gg + self.epsilon))
            return xh2_dot, a1d, g, u_next

        if self.alpha1_dot_mode == "filter":
            # alpha1' does not depend on u: one pass
            _, _, gamma, u = pass_(np.zeros(2))
        else:
            # the algebraic loop: alpha1_iterations passes u_{k+1} = U(u_k), u_0 = 0;
            # gamma is the one the final u is built on
            u = np.zeros(2)
            for _ in range(self.iterations):
                _, _, gamma, u = pass_(u)
        # 13. the laws with the final u: the observer sees O_obs(u); the zeta law
        # (56) takes the gamma inside u (55), as (59)-(60) require
        xh2_dot, a1d, _, _ = pass_(u)

        dy = np.zeros(self.size)
        # plant (3)-(4), (10)
        A_p, B_p = self.plant.drift_input(x)
        dy[0:2] = x2
        dy[2:4] = A_p + B_p @ self.act.applied(u) + self.plant.delta_a(x)
        if self.wind_torque[0] != 0.0 or self.wind_torque[1] != 0.0:  # the wind, divided by a12, a22 of (7)
            p, c = self.plant, math.cos(x[0])
            dy[2:4] += self.wind_torque / np.array([p.Jp + p.m * p.l ** 2, p.Jy + p.m * p.l ** 2 * c * c])
        # observer (22)-(23)
        dy[4:6] = xh1_dot
        dy[6:8] = xh2_dot
        # (33) or the regressor estimator
        dy[self.i_h] = h_dot
        if fy_dot is not None:
            # the regressor's model filter, with phi at the final u
            Fphi = y[self.i_fphi]
            p1, p2 = Fphi[:2], Fphi[2:]
            w = self.omega_f
            phi = A_hat + self.d_est * xh2 + self.k_est * xh1 + B_hat @ o_obs(u)
            p2_dot = w * w * (phi - p1) - 2.0 * w * p2
            dy[self.i_fy] = fy_dot
            dy[self.i_fphi] = np.concatenate([p2, p2_dot])
        # (34)-(35)
        dW_obs = self.Lam_obs[None, :] * (S1[:, None] * e_vel[None, :] - self.lam_obs[None, :] * W_obs)
        dy[self.i_wo] = dW_obs.ravel()
        # (56)
        dy[self.i_zeta] = self.lambda3 * (z2 @ gamma - self.sigma3 * zeta)
        if self.kind == "comparison":
            # (67)
            dy[self.i_om] = self.lambda5 * (z2 @ np.tanh(z2 / self.d1) - self.sigma5 * Om)
        else:
            # (57)
            dy[self.i_w3] = (self.lambda4 * (S3[:, None] * z2[None, :] - self.sigma4 * W3)).ravel()
        if self.alpha1_dot_mode == "filter":
            dy[self.i_a1f] = a1d
        return dy, u

    def record(self, t: float, y: np.ndarray, u: np.ndarray, n: np.ndarray,
               faulty: bool) -> dict:
        """The recorded signals at (t, y) given the first-stage control u, the
        noise n held over the step from t and the side of Tf of the sample;
        lambda_hat = 1/h_c."""
        x = y[self.i_x]
        return {
            "x": x.copy(),
            "x_hat": y[self.i_xh].copy(),
            "x_d": self.ref(t)[0],
            "u": u,
            "u_applied": self.act.applied(u),
            "y_f": self.measure(faulty, x, n),
            "lambda_hat": 1.0 / self.h_c(y[self.i_h]),
            "zeta_hat": y[self.i_zeta],
        }

    def divergence(self, t: float, y: np.ndarray, u: np.ndarray) -> dict | None:
        """docs/model.md "When a run has diverged", at the sample (t, y) with its
        control u: the first bound broken, in the documented order, as
        {t, reason (the bound's field), value}, or None."""
        x = y[self.i_x]

        def hit(reason, value):
            return {"t": t, "reason": reason, "value": float(value)}

        if not (np.isfinite(x).all() and np.isfinite(u).all()):
            bad = np.concatenate([x, u])
            return hit("non_finite", bad[~np.isfinite(bad)][0])
        checks = [(np.abs(x), self.divergence_limit, "simulation.divergence_limit"),
                  (np.abs(u), self.command_limit, "simulation.command_limit")]
        enabled, pitch, yaw_error, rate = self.envelope
        if enabled:
            checks += [(np.abs(x[:1]), pitch, "simulation.envelope.pitch"),
                       (np.abs(x[1:2] - self.ref(t)[0][1]), yaw_error,
                        "simulation.envelope.yaw_error"),
                       (np.abs(x[2:]), rate, "simulation.envelope.rate")]
        checks.append((np.abs(y[self.i_xh.start:]), self.divergence_limit,
                       "simulation.divergence_limit"))
        for values, bound, reason in checks:
            over = values > bound
            if over.any():
                return hit(reason, values[over][0])
        return None


def _inverse2(m: np.ndarray) -> np.ndarray:
    """The inverse of a 2 x 2 matrix, [[d, -b], [-c, a]] / (a d - b c)."""
    (a, b), (c, d) = m
    return np.array([[d, -b], [-c, a]]) / (a * d - b * c)


def _rk4_step(loop: ClosedLoop, t: float, y: np.ndarray, h: float, noise: np.ndarray,
              faulty: bool, k1: np.ndarray | None = None) -> np.ndarray:
    """One classical RK4 step of length h from (t, y), all four stages on the
    side ``faulty`` of Tf; k1 is the first stage when already evaluated there."""
    half = 0.5 * h
    if k1 is None:
        k1, _ = loop.evaluate(t, y, noise, faulty)
    k2, _ = loop.evaluate(t + half, y + half * k1, noise, faulty)
    k3, _ = loop.evaluate(t + half, y + half * k2, noise, faulty)
    k4, _ = loop.evaluate(t + h, y + h * k3, noise, faulty)
    return y + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def simulate_reference(cfg: dict) -> dict:
    """Simulate a scenario (nested dict of docs/scenario.md) in continuous mode.

    Classical RK4 with step dt over the whole closed-loop state; step k is at
    t_k = k*dt, its stages at t_k, t_k + dt/2, t_k + dt/2, t_k + dt, all on one
    side of Tf (:class:`FaultEvent`; the step containing an off-grid Tf is two
    RK4 steps). Records at t = 0, record_dt, ..., t_end (inclusive) hold the
    state at t_k and the control of the first RK4 stage there (at t_k = Tf the
    healthy one). Every sample t_k is checked for divergence
    (:meth:`ClosedLoop.divergence`); a diverged run stops there, its records
    those before it.

    Returns arrays t (n,), x (n,4), x_hat (n,4), x_d (n,2), u (n,2),
    u_applied (n,2), y_f (n,2), lambda_hat (n,), zeta_hat (n,), and
    ``divergence``: None, or a dict t, reason, value.
    """
    sim = cfg["simulation"]
    mode = _choice(sim["mode"], ("continuous", "sampled"), "simulation.mode")
    if mode == "sampled":
        raise NotImplementedError("the reference implements simulation.mode = 'continuous' only")
    dt = float(sim["dt"])
    t_end = float(sim["t_end"])
    record_dt = float(sim["record_dt"])
    n_steps = int(round(t_end / dt))
    stride = int(round(record_dt / dt))
    if not (math.isclose(n_steps * dt, t_end, rel_tol=1e-9)
            and math.isclose(stride * dt, record_dt, rel_tol=1e-9)
            and stride >= 1 and n_steps % stride == 0):
        raise ValueError("t_end and record_dt must be multiples of dt, t_end of record_dt")
    if sim.get("corner_events", True) and sim["mode"] == "continuous" and sim.get("integrator", "rk4") == "rk4":
        raise ValueError("the reference integrates across the actuator's corners: "
                         "run it with simulation.corner_events = false")
    if sim.get("integrator", "rk4") != "rk4":
        raise ValueError("the reference implements simulation.integrator = \"rk4\" only")
    wind = Wind(cfg["disturbance"])
    every = int(round(wind.sample_dt / dt))
    if wind.active and not (every >= 1 and math.isclose(every * dt, wind.sample_dt, rel_tol=1e-9)):
        raise ValueError("disturbance.sample_dt must be a multiple of dt")
    if n_steps > int(sim["max_steps"]):
        raise ValueError(f"t_end / dt = {n_steps} steps > simulation.max_steps")
    n_rec = int(round(t_end / record_dt)) + 1

    loop = ClosedLoop(cfg)
    loop.wind_torque = wind.torque()
    fault = FaultEvent.on_grid(loop.Tf, dt)
    gen = loop.sensor.generator()
    noise = loop.sensor.draw(gen)  # drawn at t = 0
    y = loop.initial_state(noise, fault.sample_faulty(0))
    rec = {k: [] for k in ("t", "x", "x_hat", "x_d", "u", "u_applied", "y_f",
                           "lambda_hat", "zeta_hat")}

    def sample(k, y, noise):
        """The sample at k dt: its first-stage derivative and control, or the
        divergence found there."""
        t = k * dt
        faulty = fault.sample_faulty(k)
        k1, u = loop.evaluate(t, y, noise, faulty)
        diverged = loop.divergence(t, y, u)
        if diverged is None and k % stride == 0:
            rec["t"].append(t)
            for name, v in loop.record(t, y, u, noise, faulty).items():
                rec[name].append(v)
        return k1, diverged

    diverged = None
    for k in range(n_steps):
        t = k * dt
        k1, diverged = sample(k, y, noise)
        if diverged is not None:
            break
        if fault.splits(k):
            y = _rk4_step(loop, t, y, fault.split - t, noise, False, k1)
            y = _rk4_step(loop, fault.split, y, (t + dt) - fault.split, noise, True)
        else:
            faulty = fault.step_faulty(k)
            # the step that starts at Tf: its first stage anew with the faulty gain
            reuse = k1 if faulty == fault.sample_faulty(k) else None
            y = _rk4_step(loop, t, y, dt, noise, faulty, reuse)
        noise = loop.sensor.draw(gen)  # after every step, held over the next
        if wind.active and (k + 1) % every == 0:  # a grid point: the next interval's torque
            wind.next()
            loop.wind_torque = wind.torque()
    else:
        _, diverged = sample(n_steps, y, noise)

    out = {k: np.asarray(v, dtype=float) for k, v in rec.items()}
    out["divergence"] = diverged
    assert diverged is not None or out["t"].shape == (n_rec,)
    return out


# --------------------------------------------------------------------------
# the documented defaults (docs/scenario.md), built by hand
# --------------------------------------------------------------------------
_PAPER_PLANT = {
    "m": 1.075, "G": 9.81, "l": 0.0025, "Jp": 0.0232, "Jy": 0.0238,
    "Kpp": 0.0011, "Kpy": 0.0021, "Kyp": -0.0027, "Kyy": 0.0022,
    "Dpp": 0.0071, "Dyy": 0.0220, "Ksp": 0.0, "gravity": True, "uncertainty": 0.0,
    # [plant.rotor] (docs/twin.md): off; the Aero 2's motor and the fit to the measured step
    "rotor": {"model": "off", "tau": 0.177, "Rm": 8.4, "kt": 0.042, "km": 0.042, "Lm": 1.16e-3,
              "Jm": 4.0e-6, "J_prop": 3.66e-5, "b": 3.03e-5, "amp_tau": 0.0081, "i_peak": 2.0,
              "propeller": "linear", "c2": 1.9245e-7, "thrust_gain": 3.0446e-4, "slew": 0.0},
    # a real machine's terms (docs/identification.md): none, no stops, a free yaw; this
    # reference implements none of them, so they must stay off for it to apply
    "pivot": {"KG": 0.0, "theta0": 0.0, "bias": 0.0, "Dq": 0.0},
    "stops": {"enabled": False, "lower": -0.86, "upper": 0.86, "stiffness": 1000.0, "damping": 9.6},
    "yaw_lock": False,
}

_DEFAULTS = {
    "name": "case_b_proposed",
    "description": "",
    "plant": dict(_PAPER_PLANT),
    "model": dict(_PAPER_PLANT),
    "dead_zone": {"enabled": True, "br": [1.5, 1.5], "bl": [1.45, 1.45],
                  "hr": [0.5, 0.5], "hl": [-0.4, -0.4]},
    "model_dead_zone": {"enabled": True, "br": [1.5, 1.5], "bl": [1.45, 1.45],
                        "hr": [0.5, 0.5], "hl": [-0.4, -0.4]},
    "saturation": {"enabled": False, "limit": [24.0, 24.0]},
    "fault": {"lam": [0.6, 0.6], "Tf": 10.0},
    "rbf": {
        "nodes": 256,
        "exp": "fast",
        "observer": {"layout": "grid", "half_range": [0.4, 0.4, 0.5, 0.5],
                     "width": 0.4, "centres": []},
        "controller": {"layout": "grid",
                       "half_range": [0.2, 0.2, 0.25, 0.25, 0.2, 0.2, 0.25, 0.25],
                       "width": 0.7, "centres": []},
    },
    "observer": {
        "P11": 500.0, "P12": 500.0, "P21": 1.0, "P22": 1.0,
        "Lambda1": 15.0, "Lambda2": 15.0, "lambda1": 0.1, "lambda2": 0.1,
        "r1": 0.8, "r2": 0.01, "h0": 1.0, "x_hat0": [0.0, 0.0, 0.0, 0.0],
        "h_law": "corrected", "e_pos": "truth", "e_vel": "truth",
        "dead_zone_signal": "truth",
    },
    "controller": {
        "kind": "proposed", "c1": [40.0, 40.0], "c2": [50.0, 50.0],
        "lambda3": 0.0018, "sigma3": 0.001, "lambda4": 1.5, "sigma4": 0.01,
        "epsilon": 0.25, "zeta0": 1.0, "d1": 0.25, "lambda5": 1.5, "sigma5": 0.01,
        "omega0": 0.0, "c2_sign": "lyapunov", "alpha1_dot": "analytic",
        "alpha1_iterations": 3, "filter_tau": 0.005, "z1": "hhat_yf", "e5": "truth",
        "network_input": "truth", "z1_dot": "consistent", "yf_dot": "truth",
    },
    "estimator": {"law": "paper", "omega_f": 10.0, "gamma": 100.0, "kappa": 1.0,
                  "lam_min": 0.2, "lam_max": 1.0, "rate_limit": 5.0,
                  "antiwindup_tau": 0.01},
    # controller.kind = "excitation" only (docs/identification.md): unused here
    "excitation": {"signal": "step", "amplitude": [8.0, 0.0], "offset": [0.0, 0.0], "start": 0.0, "f0": 0.05,
                   "f1": 1.0, "sweep": 60.0, "hold": 0.5, "seed": 0},
    # controller.kind = "ftc" and "ftlqr" only (docs/ftc-machine.md): unused here
    "ftc": {"k3": 1.7, "rho": 2.0, "wo_factor": 2.0, "i_max": 1.8, "dz_smooth": 0.05, "bumpless": True,
            "estimator": {
                "wf": 6.0, "t_mem": 2.0, "lam_min": 0.2, "lam_max": 1.0,
                "per_channel": True, "calibrate": True, "t_cal0": 0.3, "t_cal1": 8.0,
                "ridge": 0.001, "jump": "ratio", "jump_threshold": 0.01, "jump_min_signal": 0.02,
                "jump_prior": 0.5, "r0_time": 0.1, "xi_time": 2.0, "start": 1.0,
                "quarantine": True, "accept_info": 0.3, "quarantine_max": 1.5, "detect": True,
                "t_mem_fast": 0.25, "detect_dev": 0.08, "detect_time": 0.4, "detect_info": 0.15}},
    "ftlqr": {"k": [[67.0785782, -26.44382954, 33.47425754, -11.42289598, 0.4745701649, -0.1080214108,
                     0.06412083947, -0.004830908833],
                    [32.9454909, 54.75993171, 16.79643902, 24.30225386, -0.1061629839, 0.6,
                     -0.004744638651, 0.06903296289]],
              "ki": [[61.71506567, -25.50897703], [29.84804987, 51.83086666]],
              "kalman": [[0.05728469277, -9.900553705e-07, 3.205404177e-09, 1.36804626e-09],
                         [-5.017787006e-07, 0.05734270797, -3.104968056e-09, 5.937403781e-09],
                         [0.8447520329, -2.964276353e-05, 3.312176398e-06, 1.413608227e-06],
                         [-1.503363103e-05, 0.8464839158, -3.208593088e-06, 6.135554302e-06],
                         [4.926694579e-06, -9.416233927e-06, 0.9877996242, 5.215121836e-14],
                         [2.102682133e-06, 1.800597685e-05, 5.215121836e-14, 0.9877996242],
                         [1.48156166e-15, -3.612472663e-15, 4.118077458e-15, -2.764807197e-21],
                         [1.241516968e-15, 6.633529663e-15, -1.18307421e-21, 4.118079043e-15],
                         [6.291055448, 3.358179889e-06, -2.165179917e-08, -9.240825562e-09],
                         [1.646607756e-06, 6.290861869, 2.097401633e-08, -4.010706686e-08]],
              "sample_rate": 500.0, "antiwindup": 10.0, "err_frac": 0.02, "bw_factor": 0.42, "kf_target": 0.6,
              "kf_bw_factor": 2.5, "thrust_bw": 200.0, "thrust_noise": 0.025},
    "baseline": {"rate": "dirty_derivative", "rate_tau": 0.01, "feedforward": "model",
                 "lqr_k": [[2130.98, -2582.19, 187.929, -209.97, 9549.61, -12079.6],
                           [3072.48, 1672.65, 258.093, 129.008, 14236.7, 8102.7]],
                 "kp": [6329.11, 3246.37], "ki": [21097.0, 10821.2], "kd": [626.456, 314.637],
                 "decoupler": True, "antiwindup": 10.0},
    "sensor": {"noise": [0.0, 0.0], "resolution": [0.0, 0.0], "seed": 0},
    "disturbance": {"kind": "none", "amplitude": [0.01, 0.01], "bandwidth": 1.0,
                    "mean": [0.0, 0.0], "seed": 0, "sample_dt": 0.01},
    "reference": {"amplitude": [0.28, 0.33], "omega": [1.0, 1.0],
                  "phase": [0.0, 0.0], "offset": [0.0, 0.0]},
    "simulation": {"t_end": 30.0, "dt": 1e-4, "mode": "continuous",
                   "sample_rate": 1000.0, "record_dt": 1e-3,
                   "x0": [0.0, 0.0, 0.0, 0.0], "divergence_limit": 1000.0,
                   "command_limit": 1e6,
                   "envelope": {"enabled": True, "pitch": 0.86, "yaw_error": math.pi,
                                "rate": 20.0},
                   "max_steps": 100_000_000, "corner_events": True,
                   "integrator": "rk4", "rtol": 1e-6, "atol": 1e-9},
}


def default_scenario(**overrides) -> dict:
    """The defaults of docs/scenario.md (= case_b_proposed) as a nested dict.

    Overrides use dotted keys, e.g. ``default_scenario(**{"simulation.t_end": 0.2})``.
    """
    cfg = copy.deepcopy(_DEFAULTS)
    for key, value in overrides.items():
        *path, leaf = key.split(".")
        node = cfg
        for p in path:
            node = node[p]
        if leaf not in node:
            raise KeyError(key)
        node[leaf] = value
    return cfg
