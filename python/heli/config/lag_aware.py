"""The sections of the lag-aware fault-tolerant controllers
(``controller.kind = "ftc"`` and ``"ftlqr"``, docs/ftc-machine.md): the
shared limits, the backstepping controller's design rules and the fault
estimator (``[ftc]``, ``[ftc.estimator]``), and the LQ servo's stored design
(``[ftlqr]``, computed by :mod:`heli.design.ftlqr`). Defaults: the core's
(:mod:`.defaults`)."""

from __future__ import annotations

from typing import Literal

from .coerce import Section
from .defaults import CORE, section

__all__ = ["FaultEstimator", "Ftc", "Ftlqr"]

_Row8 = tuple[float, float, float, float, float, float, float, float]
_Row4 = tuple[float, float, float, float]
_Row2 = tuple[float, float]


@section("ftc.estimator")
class FaultEstimator(Section):
    """The lag-aware controllers' fault estimator: a filtered regression on
    the measured thrust, the input gain calibrated while the sensor is
    healthy, lambda_hat per channel (h_hat = 1 / lambda_hat), the sensor's
    step at the fault handled."""

    wf: float = CORE
    t_mem: float = CORE
    lam_min: float = CORE
    lam_max: float = CORE
    per_channel: bool = CORE
    calibrate: bool = CORE
    t_cal0: float = CORE
    t_cal1: float = CORE
    ridge: float = CORE
    jump: Literal["ratio", "exact", "none"] = CORE
    jump_threshold: float = CORE
    jump_min_signal: float = CORE
    jump_prior: float = CORE
    r0_time: float = CORE
    xi_time: float = CORE
    start: float = CORE
    quarantine: bool = CORE
    accept_info: float = CORE
    quarantine_max: float = CORE
    detect: bool = CORE
    t_mem_fast: float = CORE
    detect_dev: float = CORE
    detect_time: float = CORE
    detect_info: float = CORE


@section("ftc")
class Ftc(Section):
    """The lag-aware controllers' limits and the backstepping controller's
    (``controller.kind = "ftc"``) design rules: c3 = k3 a_m, c2 = c3 / rho,
    c1 = c2 / rho, wo = wo_factor c3, from the model's rotor pole a_m."""

    k3: float = CORE
    rho: float = CORE
    wo_factor: float = CORE
    i_max: float = CORE
    dz_smooth: float = CORE
    bumpless: bool = CORE
    estimator: FaultEstimator = CORE


@section("ftlqr")
class Ftlqr(Section):
    """The fault-tolerant LQ servo (``controller.kind = "ftlqr"``): its gains
    and Kalman filter, designed from the model by :func:`heli.design.ftlqr.design_ftlqr`
    (a run needs no design tools), and the design's constants."""

    k: tuple[_Row8, _Row8] = CORE
    ki: tuple[_Row2, _Row2] = CORE
    kalman: tuple[_Row4, _Row4, _Row4, _Row4, _Row4, _Row4, _Row4, _Row4, _Row4, _Row4] = CORE
    sample_rate: float = CORE
    antiwindup: float = CORE
    err_frac: float = CORE
    bw_factor: float = CORE
    kf_target: float = CORE
    kf_bw_factor: float = CORE
    thrust_bw: float = CORE
    thrust_noise: float = CORE
