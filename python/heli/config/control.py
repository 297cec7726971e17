"""The sections of the estimators and controllers: the RBF networks (16),
the observer (22)-(24) with its laws (33)-(35), the controller (43)-(57) or
(65)-(67), the measured-signal estimator and the baselines. Defaults: the
core's (:mod:`.defaults`)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

from .coerce import PerChannel, Section, State
from .defaults import CORE, section

__all__ = ["Network", "Rbf", "Observer", "ControllerConfig", "Estimator", "Baseline", "Excitation"]

_Truth = Literal["truth", "innovation"]
_TruthOrZero = Literal["truth", "zero"]


@section("rbf.observer")
class Network(Section):
    """One Gaussian RBF network (16): centres by ``layout``, common ``width``.
    The defaults are the observer network's (see :class:`Rbf`)."""

    layout: Literal["grid", "diagonal", "explicit"] = CORE
    half_range: tuple[float, ...] = CORE
    width: float = CORE
    centres: tuple[tuple[float, ...], ...] = CORE


@section("rbf")
class Rbf(Section):
    """The observer's network (26) on x_hat (4 inputs) and the controller's (51)
    on X (8 inputs), both with ``nodes`` nodes. The paper gives no centres or
    widths; the defaults cover what the inputs visit in the presets
    (docs/networks.md)."""

    nodes: int = CORE
    exp: Literal["fast", "libm"] = CORE
    observer: Network = CORE
    controller: Network = CORE


@section("observer")
class Observer(Section):
    """State observer (22)-(24), fault law (33), weight laws (34)-(35)."""

    P11: float = CORE
    P12: float = CORE
    P21: float = CORE
    P22: float = CORE
    Lambda1: float = CORE
    Lambda2: float = CORE
    lambda1: float = CORE
    lambda2: float = CORE
    r1: float = CORE
    r2: float = CORE
    h0: float = CORE
    x_hat0: State = CORE
    h_law: Literal["corrected", "printed"] = CORE
    e_pos: _Truth = CORE
    e_vel: Literal["truth", "zero", "innovation"] = CORE
    dead_zone_signal: Literal["truth", "command", "nominal"] = CORE


@section("controller")
class ControllerConfig(Section):
    """The ``[controller]`` section of a scenario: the backstepping controller
    (43)-(57), the comparison controller (65)-(67) or a baseline, by ``kind``.

    A configuration, not a controller: :func:`heli.controller` makes the
    real-time controller (a :class:`heli.Controller`) of a whole scenario.
    Formerly ``heli.config.Controller``, which still works with a
    DeprecationWarning."""

    kind: Literal["proposed", "comparison", "no_fault_compensation", "lqr", "pid", "excitation", "ftc",
                  "ftlqr"] = CORE
    c1: PerChannel = CORE
    c2: PerChannel = CORE
    lambda3: float = CORE
    sigma3: float = CORE
    lambda4: float = CORE
    sigma4: float = CORE
    epsilon: float = CORE
    zeta0: float = CORE
    d1: float = CORE
    lambda5: float = CORE
    sigma5: float = CORE
    omega0: float = CORE
    c2_sign: Literal["lyapunov", "printed"] = CORE
    alpha1_dot: Literal["analytic", "filter"] = CORE
    alpha1_iterations: int = CORE
    filter_tau: float = CORE
    z1: Literal["hhat_yf", "truth"] = CORE
    e5: _TruthOrZero = CORE
    network_input: Literal["truth", "estimate"] = CORE
    z1_dot: Literal["consistent", "printed"] = CORE
    yf_dot: Literal["truth", "observer", "x_hat2"] = CORE


@section("estimator")
class Estimator(Section):
    """Where h_hat comes from: the paper's law (33), or the measured-signal
    filtered-regressor law of docs/measured-signals.md §3 (its parameters)."""

    law: Literal["paper", "regressor"] = CORE
    omega_f: float = CORE
    gamma: float = CORE
    kappa: float = CORE
    lam_min: float = CORE
    lam_max: float = CORE
    rate_limit: float = CORE
    antiwindup_tau: float = CORE


_Gain6 = tuple[float, float, float, float, float, float]


@section("baseline")
class Baseline(Section):
    """The baselines ``controller.kind = "lqr"`` / ``"pid"`` (docs/baselines.md):
    ``u = u_ff - K xi``, ``xi = [y_f - x_d, r - x_d', I]``, ``I' = y_f - x_d``
    (+ back-calculation). The default gains are :mod:`heli.design.baseline_gains`' designs
    for the Section IV scenario; a run needs no python-control."""

    rate: Literal["dirty_derivative", "observer"] = CORE
    rate_tau: float = CORE
    feedforward: Literal["model", "hover", "none"] = CORE
    lqr_k: tuple[_Gain6, _Gain6] = CORE
    kp: PerChannel = CORE
    ki: PerChannel = CORE
    kd: PerChannel = CORE
    decoupler: bool = CORE
    antiwindup: float = CORE


@section("excitation")
class Excitation(Section):
    """An identification experiment's voltages, open loop
    (``controller.kind = "excitation"``, docs/identification.md): each rotor
    gets ``offset + amplitude s(t)`` from ``start`` on, s a step, a chirp, a
    PRBS, or 0 V throughout ("none", a free decay)."""

    signal: Literal["step", "chirp", "prbs", "none"] = CORE
    amplitude: PerChannel = CORE
    offset: PerChannel = CORE
    start: float = CORE
    f0: float = CORE
    f1: float = CORE
    sweep: float = CORE
    hold: float = CORE
    seed: int = CORE


if not TYPE_CHECKING:  # a type checker reports the former name as missing: it is deprecated
    def __getattr__(name: str):
        """``Controller``, the former name of :class:`ControllerConfig`, with a DeprecationWarning."""
        if name == "Controller":
            from .._deprecation import renamed

            renamed("heli.config.control.Controller", "heli.config.ControllerConfig (heli.ControllerConfig)")
            return ControllerConfig
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
