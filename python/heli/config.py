"""Scenarios: a tree of frozen dataclasses mirroring ``docs/scenario.md``.

Field names are the TOML keys. Conversion from plain data is generic, driven by
each field's annotation: ``float`` (ints accepted, bools refused), ``int``,
``bool``, ``str``, ``Literal[...]`` (the allowed string options, kept only
here), fixed- or variable-length tuples, nested sections, and
``Annotated[..., _BROADCAST]`` for per-channel 2-vectors that accept a scalar.
Structural errors name the dotted path; range and cross-field rules live in the
Rust core (``heli._core.validate_scenario``), run on every :class:`Scenario`.
"""

from __future__ import annotations

import dataclasses
import json
import math
import numbers
import os
from collections.abc import Mapping
from dataclasses import dataclass, field, fields, is_dataclass
from functools import cache
from typing import Annotated, Any, Literal, get_args, get_origin, get_type_hints

import tomli_w

from . import _core
from .atomic import atomic_open
from .errors import ConfigError
from .loading import read_toml, reading
from .paths import NAME_RULE, is_safe_name
from .suggestions import did_you_mean

__all__ = [
    "PlantParams", "Rotor", "DeadZone", "Saturation", "Fault", "Network", "Rbf",
    "Observer", "Controller", "Estimator", "Baseline", "Sensor", "Disturbance", "Reference", "Envelope",
    "Simulation",
    "Scenario",
    "load_scenario",
]

_BROADCAST = object()  # Annotated marker: a scalar is repeated to every entry
_PerChannel = Annotated[tuple[float, float], _BROADCAST]  # (pitch, yaw)
_State = tuple[float, float, float, float]  # [theta, psi, theta_dot, psi_dot]
_Truth = Literal["truth", "innovation"]
_TruthOrZero = Literal["truth", "zero"]


def _is_real(v: object) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, bool)


def _describe(tp: Any, plural: bool = False) -> str:
    """Plain-English name of an annotation, for error messages."""
    if get_origin(tp) is Annotated:
        inner = _describe(get_args(tp)[0], plural)
        return f"a number or {inner}" if _BROADCAST in tp.__metadata__ else inner
    if get_origin(tp) is Literal:
        return "one of " + ", ".join(repr(a) for a in get_args(tp))
    if get_origin(tp) is tuple:
        args = get_args(tp)
        count = "" if args[-1] is Ellipsis else f"{len(args)} "
        return ("lists of " if plural else "a list of ") + count + _describe(args[0], True)
    names = {float: "number", int: "integer", bool: "boolean", str: "string"}
    name = names.get(tp, "table")
    return name + "s" if plural else ("an " if name[0] in "ai" else "a ") + name


class _NotFinite(ConfigError):
    """A NaN or infinite number: reported as such, whatever encloses it."""


def _finite(value: numbers.Real, path: str) -> float:
    """``value`` as a finite float, or _NotFinite naming ``path``."""
    try:
        number = float(value)
    except OverflowError:  # an integer (or fraction) beyond the float range
        size = f" (about 10^{math.log10(abs(value)):.0f})" if isinstance(value, numbers.Integral) else ""
        raise _NotFinite(path, value, f"{path} must be finite, got a number beyond the float "
                         f"range{size}") from None
    if not math.isfinite(number):
        raise _NotFinite(path, value, f"{path} must be finite, got {value!r}")
    return number


def _convert(tp: Any, value: Any, path: str) -> Any:
    """``value`` as the annotation ``tp`` demands, or ConfigError naming ``path``."""
    if hasattr(value, "tolist") and not isinstance(value, (str, bytes)):
        value = value.tolist()  # numpy arrays and scalars
    origin = get_origin(tp)
    if origin is Annotated:
        base = get_args(tp)[0]
        broadcast = _BROADCAST in tp.__metadata__ and _is_real(value)
        try:
            return _convert(base, [value] * len(get_args(base)) if broadcast else value, path)
        except _NotFinite:
            raise
        except ConfigError:
            pass  # re-raised below, the message naming the scalar form too
    elif origin is Literal:
        if isinstance(value, str) and value in get_args(tp):
            return value
    elif origin is tuple:
        args = get_args(tp)
        if isinstance(value, (list, tuple)):
            n = len(value) if args[-1] is Ellipsis else len(args)
            if len(value) == n:
                try:
                    return tuple(_convert(args[0], v, path) for v in value)
                except _NotFinite:
                    raise
                except ConfigError:
                    pass
    elif isinstance(tp, type) and is_dataclass(tp):
        if isinstance(value, tp):
            return value
        if isinstance(value, Mapping):
            return _build(tp, value, path)
    elif tp is float:
        if _is_real(value):
            return _finite(value, path)
    elif tp is int:
        if isinstance(value, numbers.Integral) and not isinstance(value, bool):
            return int(value)
    elif isinstance(value, tp):  # bool, str
        return value
    raise ConfigError(path, value, f"{path} must be {_describe(tp)}, got {value!r}")


@cache
def _hints(cls: Any) -> dict[str, Any]:
    """Field name -> resolved annotation, in declaration order."""
    hints = get_type_hints(cls, include_extras=True)
    return {f.name: hints[f.name] for f in fields(cls)}


def _build(cls: type, data: Mapping, path: str) -> Any:
    """Instance of section ``cls`` from a mapping at ``path``; missing keys default."""
    hints, kwargs = _hints(cls), {}
    for key, value in data.items():
        at = f"{path}.{key}" if path else str(key)
        if key not in hints:
            raise ConfigError(at, value, f"unknown key '{at}'" + did_you_mean(key, hints, at[: -len(str(key))]))
        kwargs[key] = _convert(hints[key], value, at)
    return cls(**kwargs)


def _plain(value: Any) -> Any:
    """Nested dicts and lists (JSON/TOML-ready) from sections and tuples."""
    if is_dataclass(value) and not isinstance(value, type):
        return {f.name: _plain(getattr(value, f.name)) for f in fields(value)}
    if isinstance(value, (tuple, list)):
        return [_plain(v) for v in value]
    return value


class _Section:
    """Generic behaviour of every section: coercion on construction, dict I/O."""

    def __post_init__(self) -> None:
        cls: Any = type(self)
        for name, tp in _hints(cls).items():
            object.__setattr__(self, name, _convert(tp, getattr(self, name), name))

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Any:
        """Strict construction from plain data (see the module docstring)."""
        if not isinstance(data, Mapping):
            raise ConfigError("", data, f"{cls.__name__} must be a table, got {data!r}")
        return _build(cls, data, "")

    def to_dict(self) -> dict[str, Any]:
        """Every key, arrays as lists; the inverse of :meth:`from_dict`."""
        return _plain(self)

    def to_json(self) -> str:
        """:meth:`to_dict` as JSON, the form the core reads."""
        return json.dumps(self.to_dict())


@dataclass(frozen=True)
class Rotor(_Section):
    """The rotors between the actuator and (1)-(2), ``[plant.rotor]``
    (docs/twin.md; the Rust ``RotorConfig`` is the source of truth). Off by
    default; "lag": a first-order lag of ``tau`` on O(sat(u)); "motor": the
    Aero 2's DC motor (manual: Rm, kt, km, Lm, Jm, i_peak), propeller and
    amplifier lag (fitted to the measured 8 V step: J_prop, b, amp_tau)."""

    model: Literal["off", "lag", "motor"] = "off"
    tau: float = 0.177
    Rm: float = 8.4
    kt: float = 0.042
    km: float = 0.042
    Lm: float = 1.16e-3
    Jm: float = 4.0e-6
    J_prop: float = 3.66e-5
    b: float = 3.03e-5
    amp_tau: float = 0.0081
    i_peak: float = 2.0


@dataclass(frozen=True)
class PlantParams(_Section):
    """Helicopter parameters of (1)-(7); used for the true plant and the model."""

    m: float = 1.075
    G: float = 9.81
    l: float = 0.0025
    Jp: float = 0.0232
    Jy: float = 0.0238
    Kpp: float = 0.0011
    Kpy: float = 0.0021
    Kyp: float = -0.0027
    Kyy: float = 0.0022
    Dpp: float = 0.0071
    Dyy: float = 0.0220
    Ksp: float = 0.0
    gravity: bool = True
    uncertainty: float = 0.0
    rotor: Rotor = field(default_factory=Rotor)

    @classmethod
    def paper(cls) -> PlantParams:
        """The paper's simulation set, Section IV (first paragraph): m, Jp, Jy, l
        of the Aero 2, Kpp..Kyy, Dpp, Dyy of the first-generation Aero (docs/errata.md);
        no stiffness, gravity term -m G l cos(theta) as printed in (1)."""
        return cls()

    @classmethod
    def aero2(cls) -> PlantParams:
        """Quanser's identified Aero 2 (``aero2_parameters.m``,
        ``aero2_parameters_id.m``, Quanser_Academic_Resources; see
        docs/errata.md): Mb, Dm as l, CAD inertias, identified thrust
        and damping gains and pitch stiffness Ksp, which replaces gravity."""
        return cls(m=1.07, G=9.81, l=0.0024, Jp=0.0232, Jy=0.0238, Kpp=0.00321,
                   Kpy=0.00137, Kyp=-0.00319, Kyy=0.00610, Dpp=0.00199,
                   Dyy=0.00192, Ksp=0.00744, gravity=False)

    @classmethod
    def aero2_twin(cls) -> PlantParams:
        """:meth:`aero2` with its rotors modelled (``rotor.model = "motor"``,
        docs/twin.md): the virtual Aero 2 that behaves like the machine."""
        return dataclasses.replace(cls.aero2(), rotor=Rotor(model="motor"))


@dataclass(frozen=True)
class DeadZone(_Section):
    """Asymmetric per-channel dead zone O(u) of (8)."""

    enabled: bool = True
    br: _PerChannel = (1.5, 1.5)
    bl: _PerChannel = (1.45, 1.45)
    hr: _PerChannel = (0.5, 0.5)
    hl: _PerChannel = (-0.4, -0.4)


@dataclass(frozen=True)
class Saturation(_Section):
    """Voltage clamp applied before the dead zone (Section V: +-24 V)."""

    enabled: bool = False
    limit: _PerChannel = (24.0, 24.0)


@dataclass(frozen=True)
class Fault(_Section):
    """Sensor gain fault (18): y_f = lam x1 for t > Tf, healthy (1) before."""

    lam: _PerChannel = (0.6, 0.6)
    Tf: float = 10.0

    def lambda_target(self) -> float:
        """The scalar lambda that lambda_hat estimates, by the core's rule
        (the mean of the channels' gains)."""
        return _core.lambda_target(self.to_json())


@dataclass(frozen=True)
class Network(_Section):
    """One Gaussian RBF network (16): centres by ``layout``, common ``width``.
    The defaults are the observer network's (see :class:`Rbf`)."""

    layout: Literal["grid", "diagonal", "explicit"] = "grid"
    half_range: tuple[float, ...] = (0.4, 0.4, 0.5, 0.5)
    width: float = 0.4
    centres: tuple[tuple[float, ...], ...] = ()


@dataclass(frozen=True)
class Rbf(_Section):
    """The observer's network (26) on x_hat (4 inputs) and the controller's (51)
    on X (8 inputs), both with ``nodes`` nodes. The paper gives no centres or
    widths; the defaults cover what the inputs visit in the presets (angles
    within about 0.35 rad, rates within about 0.4 rad/s): the observer's grid
    on +-0.4 rad / +-0.5 rad/s with width 0.4, the controller's on +-0.2 rad /
    +-0.25 rad/s with width 0.7 (docs/networks.md)."""

    nodes: int = 256
    #: "fast": the core's vectorised polynomial exp (a few ulp from libm's);
    #: "libm": the standard exp.
    exp: Literal["fast", "libm"] = "fast"
    observer: Network = field(default_factory=Network)
    controller: Network = field(
        default_factory=lambda: Network(half_range=(0.2, 0.2, 0.25, 0.25) * 2, width=0.7))


@dataclass(frozen=True)
class Observer(_Section):
    """State observer (22)-(24), fault law (33), weight laws (34)-(35)."""

    P11: float = 500.0
    P12: float = 500.0
    P21: float = 1.0
    P22: float = 1.0
    Lambda1: float = 15.0
    Lambda2: float = 15.0
    lambda1: float = 0.1
    lambda2: float = 0.1
    r1: float = 0.8
    r2: float = 0.01
    h0: float = 1.0
    x_hat0: _State = (0.0, 0.0, 0.0, 0.0)
    h_law: Literal["corrected", "printed"] = "corrected"
    e_pos: _Truth = "truth"
    e_vel: Literal["truth", "zero", "innovation"] = "truth"
    #: "truth": O(u) of the plant's dead zone; "command": u; "nominal": the
    #: dead zone of ``[model_dead_zone]`` after the saturation.
    dead_zone_signal: Literal["truth", "command", "nominal"] = "truth"


@dataclass(frozen=True)
class Controller(_Section):
    """Backstepping controller (43)-(57); comparison controller (65)-(67)."""

    #: "lqr" and "pid": the baselines of ``[baseline]`` (docs/baselines.md).
    kind: Literal["proposed", "comparison", "no_fault_compensation", "lqr", "pid"] = "proposed"
    c1: _PerChannel = (40.0, 40.0)
    c2: _PerChannel = (50.0, 50.0)
    lambda3: float = 0.0018
    sigma3: float = 0.001
    lambda4: float = 1.5
    sigma4: float = 0.01
    epsilon: float = 0.25
    zeta0: float = 1.0
    d1: float = 0.25
    lambda5: float = 1.5
    sigma5: float = 0.01
    omega0: float = 0.0
    c2_sign: Literal["lyapunov", "printed"] = "lyapunov"
    alpha1_dot: Literal["analytic", "filter"] = "analytic"
    alpha1_iterations: int = 3
    filter_tau: float = 0.005
    z1: Literal["hhat_yf", "truth"] = "hhat_yf"
    e5: _TruthOrZero = "truth"
    network_input: Literal["truth", "estimate"] = "truth"
    #: alpha1' from the derivative of the z1 that is computed ("consistent"),
    #: or from (45) as printed, z1' = x2 - x_d' ("printed").
    z1_dot: Literal["consistent", "printed"] = "consistent"
    #: y_f' in the consistent alpha1': the true lam x2 ("truth", oracle), the
    #: observer's x_hat1' = x_hat2 + P1 nu ("observer"), or h_hat' y_f + x_hat2
    #: ("x_hat2", the measured form's).
    yf_dot: Literal["truth", "observer", "x_hat2"] = "truth"


@dataclass(frozen=True)
class Estimator(_Section):
    """Where h_hat comes from: the paper's law (33), or the measured-signal
    filtered-regressor law of docs/measured-signals.md §3 (its parameters)."""

    law: Literal["paper", "regressor"] = "paper"
    omega_f: float = 10.0
    gamma: float = 100.0
    kappa: float = 1.0
    lam_min: float = 0.2
    lam_max: float = 1.0
    #: largest |lambda_hat'| in 1/s; 0 = no limit
    rate_limit: float = 5.0
    antiwindup_tau: float = 0.01


_Gain6 = tuple[float, float, float, float, float, float]


@dataclass(frozen=True)
class Baseline(_Section):
    """The baselines ``controller.kind = "lqr"`` / ``"pid"`` (docs/baselines.md):
    ``u = u_ff - K xi``, ``xi = [y_f - x_d, r - x_d', I]``, ``I' = y_f - x_d``
    (+ back-calculation). The default gains are :mod:`heli.baselines`' designs
    for the Section IV scenario; a run needs no python-control."""

    #: The rates r: "dirty_derivative" of y_f (time constant ``rate_tau``, s),
    #: or x_hat2 of the observer (22)-(23) with h = 1 and no network ("observer").
    rate: Literal["dirty_derivative", "observer"] = "dirty_derivative"
    rate_tau: float = 0.01
    #: u_ff: the model inverted along the reference ("model"), the hover
    #: voltages ("hover"), or none.
    feedforward: Literal["model", "hover", "none"] = "model"
    #: LQR gain K: rows = (pitch, yaw) rotor voltage, columns = theta, psi
    #: (V/rad), theta', psi' (V s/rad), I_theta, I_psi (V/(rad s)).
    lqr_k: tuple[_Gain6, _Gain6] = ((2130.98, -2582.19, 187.929, -209.97, 9549.61, -12079.6),
                                    (3072.48, 1672.65, 258.093, 129.008, 14236.7, 8102.7))
    #: PID gains per axis: V/rad, V/(rad s), V s/rad.
    kp: _PerChannel = (6329.11, 3246.37)
    ki: _PerChannel = (21097.0, 10821.2)
    kd: _PerChannel = (626.456, 314.637)
    #: PID decoupler D = B(0)^-1 diag(B(0)) from the model's input matrix.
    decoupler: bool = True
    #: Back-calculation rate (1/s) of the anti-windup on the known saturation; 0 = off.
    antiwindup: float = 10.0


@dataclass(frozen=True)
class Sensor(_Section):
    """Encoder rounding and white noise: ``y_f = gain (Q(x1) + n)``, n drawn
    once per step (continuous) or per sample (sampled). Ideal by default."""

    noise: _PerChannel = (0.0, 0.0)
    resolution: _PerChannel = (0.0, 0.0)
    seed: int = 0


@dataclass(frozen=True)
class Disturbance(_Section):
    """The wind (docs/wind.md): a torque added to (1) (pitch) and (2) (yaw).
    ``"gusts"``: ``mean`` plus first-order filtered noise of standard
    deviation ``amplitude`` (N m) and corner frequency ``bandwidth`` (Hz),
    held over each ``sample_dt`` (s; a whole multiple of the simulator's
    step). None by default."""

    kind: Literal["none", "gusts"] = "none"
    amplitude: _PerChannel = (0.01, 0.01)
    bandwidth: float = 1.0
    mean: _PerChannel = (0.0, 0.0)
    seed: int = 0
    sample_dt: float = 0.01


@dataclass(frozen=True)
class Reference(_Section):
    """Desired trajectory x_d = offset + amplitude sin(omega t + phase)."""

    amplitude: _PerChannel = (0.28, 0.33)
    omega: _PerChannel = (1.0, 1.0)
    phase: _PerChannel = (0.0, 0.0)
    offset: _PerChannel = (0.0, 0.0)


@dataclass(frozen=True)
class Envelope(_Section):
    """The physical envelope: a run that leaves it has diverged. ``pitch``:
    largest |theta| (rad; the Aero 2 travels about +-0.86 rad between its
    stops); ``yaw_error``: largest |psi - psi_d| (rad); ``rate``: largest
    |theta'|, |psi'| (rad/s)."""

    enabled: bool = True
    pitch: float = 0.86
    yaw_error: float = math.pi
    rate: float = 20.0


@dataclass(frozen=True)
class Simulation(_Section):
    """Integration settings (see docs/model.md, "Integration"), the bounds
    beyond which a run has diverged, and the step budget ``max_steps`` on
    t_end / dt."""

    t_end: float = 30.0
    dt: float = 1e-4
    mode: Literal["continuous", "sampled"] = "continuous"
    sample_rate: float = 1000.0
    record_dt: float = 1e-3
    x0: _State = (0.0, 0.0, 0.0, 0.0)
    divergence_limit: float = 1000.0
    command_limit: float = 1e6
    envelope: Envelope = field(default_factory=Envelope)
    max_steps: int = 100_000_000
    #: RK4: end steps where the command crosses a corner of the saturation or
    #: the dead zone (8) (docs/model.md, "Integration events").
    corner_events: bool = True
    #: The continuous mode's integrator: fixed-step "rk4" on dt, or "dp5"
    #: (Dormand-Prince 5(4), error control at rtol / atol, dt its first step).
    integrator: Literal["rk4", "dp5"] = "rk4"
    rtol: float = 1e-6
    atol: float = 1e-9


@dataclass(frozen=True)
class Scenario(_Section):
    """A complete, validated run description (one TOML file)."""

    name: str = ""
    description: str = ""
    plant: PlantParams = field(default_factory=PlantParams.paper)
    model: PlantParams = field(default_factory=PlantParams.paper)
    dead_zone: DeadZone = field(default_factory=DeadZone)
    #: The dead zone the observer assumes with dead_zone_signal = "nominal".
    model_dead_zone: DeadZone = field(default_factory=DeadZone)
    saturation: Saturation = field(default_factory=Saturation)
    fault: Fault = field(default_factory=Fault)
    rbf: Rbf = field(default_factory=Rbf)
    observer: Observer = field(default_factory=Observer)
    controller: Controller = field(default_factory=Controller)
    estimator: Estimator = field(default_factory=Estimator)
    baseline: Baseline = field(default_factory=Baseline)
    sensor: Sensor = field(default_factory=Sensor)
    disturbance: Disturbance = field(default_factory=Disturbance)
    reference: Reference = field(default_factory=Reference)
    simulation: Simulation = field(default_factory=Simulation)

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.name and not is_safe_name(self.name):  # it names output files
            raise ConfigError("name", self.name, f"name must be a safe file name ({NAME_RULE}), "
                              f"got {self.name!r}")
        _validate(self)

    @property
    def oracle_signals(self) -> list[str]:
        """The options that select a signal no sensor gives, as the core
        decides (options the run does not use are left out)."""
        return [name for name, _ in _core.oracle_signals(self.to_json())]

    @property
    def signals(self) -> str:
        """"measured" when no option selects an oracle signal, else "oracle"."""
        return "oracle" if self.oracle_signals else "measured"

    def with_(self, overrides: Mapping[str, Any]) -> Scenario:
        """A new validated scenario with ``{"dotted.path": value}`` set; a section
        path ("plant") takes a section or a table, which replaces it whole."""
        data = self.to_dict()
        for path, value in overrides.items():
            *parents, leaf = path.split(".")
            node: Any = data
            for key in parents:
                node = node.get(key) if isinstance(node, dict) else None
            if not isinstance(node, dict) or leaf not in node:
                hint = did_you_mean(leaf, node, path[: -len(leaf)]) if isinstance(node, dict) else ""
                raise ConfigError(path, value, f"unknown key '{path}'{hint}")
            node[leaf] = _plain(value)
        return type(self).from_dict(data)

    def save(self, path: str | os.PathLike) -> None:
        """Write as TOML, every key present; ``load_scenario`` gives it back equal."""
        with atomic_open(path, "wb") as f:
            tomli_w.dump(self.to_dict(), f)


def _validate(scenario: Scenario) -> None:
    """Range and cross-field rules, in the Rust core (raises ConfigError)."""
    _core.validate_scenario(scenario.to_json())


def load_scenario(path: str | os.PathLike) -> Scenario:
    """Read a scenario TOML file (missing keys default, unknown keys are errors);
    every error names the file (:mod:`heli.loading`)."""
    data = read_toml(path, "scenario file")
    with reading(path, "scenario file"):
        return Scenario.from_dict(data)
