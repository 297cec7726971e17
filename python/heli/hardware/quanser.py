"""The Quanser Aero 2 (or its Quanser Interactive Labs digital twin) through
Quanser's HIL API, ``quanser.hardware``.

Channel map and units (docs/realtime.md, "The Quanser Aero 2"; Quanser's ``pal`` aero2.py
and ``aero2_read_all_sensor_data_task.py``):

======================  =====================  ============================
signal                  HIL channel            conversion
======================  =====================  ============================
rotor voltages u1, u2   analog out 0, 1        V, clamped to +-24 V
motor enable            digital out 0, 1       1 = on
RGB LED                 other out 11000-11002  0..1
motor currents          analog in 0, 1         A
pitch theta             encoder 2              2 pi / 2880 rad per count
yaw psi                 encoder 3              2 pi / 4096 rad per count
pitch, yaw rates        other in 14002, 14003  counts/s, same factors
rotor speeds            other in 14000, 14001  counts/s, 2 pi / 2048 rad per count
======================  =====================  ============================

Timing: a reader task on ``HARDWARE_CLOCK_0`` at the loop rate; each
``task_read`` blocks until the next sample, so the card paces the loop. The
sample time is (samples read + buffer overflows - 1) / rate. The watchdog is
armed in ``open`` (expiry: 0 V, enable off, LED blue) and reloaded on every
read; a read after expiry raises HardwareError.

``quanser.hardware`` is imported in ``open`` (and ``check_dependencies``),
never at import time; without it both raise MissingDependencyError."""

from __future__ import annotations

import array
import math
import time
from typing import Any

from ..errors import HardwareError, MissingDependencyError
from .base import (
    AMPLIFIER_LIMIT, LED_WATCHDOG, PITCH_COUNTS_PER_REV, YAW_COUNTS_PER_REV, Backend, Reading,
    check_rate, counts_to_rad,
)

__all__ = ["QuanserAero2", "CARD_TYPE", "DIGITAL_TWIN", "INSTALL_HINT"]

CARD_TYPE = "quanser_aero2_usb"
#: Board identifier of the Quanser Interactive Labs virtual Aero 2.
DIGITAL_TWIN = "0@tcpip://localhost:18950"

INSTALL_HINT = (
    "the Quanser Aero 2 backend needs Quanser's Python API (`quanser.hardware`), which is not "
    "on PyPI. Linux: add Quanser's apt repository (https://github.com/quanser/quanser_sdk_linux), "
    "then `sudo apt-get install quanser-sdk python3-quanser-apis` (Aero 2 support needs SDK "
    "release 24.0 or later) and use a venv made with --system-site-packages; Windows/macOS: "
    "install the Quanser SDK, then `python -m pip install --find-links <SDK dir>/python "
    "quanser_api`. `--backend virtual` runs without it.")

# Channel map (module docstring).
ANALOG_OUT = (0, 1)
DIGITAL_OUT = (0, 1)
LED_OUT = (11000, 11001, 11002)
ANALOG_IN = (0, 1)
ENCODER_IN = (2, 3)
#: Pitch and yaw tachometers, then the two rotors' (docs/twin.md).
TACHOMETER_IN = (14002, 14003, 14000, 14001)
#: Rotor encoders: 2048 counts/rev in 4X quadrature (IO facts, "Channels").
ROTOR_COUNTS_PER_REV = 2048
_SCALE = (counts_to_rad(PITCH_COUNTS_PER_REV), counts_to_rad(YAW_COUNTS_PER_REV))
_ROTOR_SCALE = counts_to_rad(ROTOR_COUNTS_PER_REV)
#: With outputs not confirmed safe, ``close`` waits this many watchdog
#: timeouts for the expiry before it gives up.
EXPIRY_WAIT = 5.0
#: Poll interval of that wait, s.
EXPIRY_POLL = 0.001


def _import_hil():
    """The ``quanser.hardware`` module, or MissingDependencyError saying how to get it."""
    try:
        from quanser import hardware
        from quanser.hardware.enumerations import BufferOverflowMode
    except ImportError as e:
        raise MissingDependencyError("quanser.hardware", None, INSTALL_HINT) from e
    return hardware, BufferOverflowMode


def _channels(values) -> array.array:
    return array.array("I", values)  # t_uint32[]


class QuanserAero2(Backend):
    """The Aero 2 on ``board_id`` ("0" for the first USB unit,
    :data:`DIGITAL_TWIN` for Quanser Interactive Labs).

    ``buffer_s`` sizes the task buffer (Quanser's examples: 0.1 s of samples);
    ``overflow`` is "overwrite" (Quanser's choice on hardware: a late loop
    skips samples) or "wait" (their choice for the digital twin); the default
    picks by board id. ``signs`` flips pitch/yaw if the unit's convention
    differs from the model's (positive u1 raising the nose). ``origin``: the
    pose (pitch, yaw in rad, heli's frame: 0 = level) at which the encoders
    are reset when the card opens: ``(-0.8585, 0)`` for a body resting on
    its lower stop (docs/identification.md); the readings are origin plus
    the counted angle."""

    name = "quanser"

    def __init__(self, board_id: str = "0", *, buffer_s: float = 0.1, overflow: str | None = None,
                 signs: tuple[int, int] = (1, 1), origin: tuple[float, float] = (0.0, 0.0)) -> None:
        if overflow not in (None, "overwrite", "wait"):
            raise HardwareError(f"overflow must be 'overwrite' or 'wait', got {overflow!r}")
        if not (math.isfinite(buffer_s) and buffer_s > 0):
            raise HardwareError(f"buffer_s must be > 0 s, got {buffer_s!r}")
        if any(s not in (1, -1) for s in signs):
            raise HardwareError(f"signs must be two of +1/-1, got {signs!r}")
        self.board_id = str(board_id)
        self.buffer_s = float(buffer_s)
        self.overflow = overflow or ("wait" if "tcpip" in self.board_id else "overwrite")
        self.signs = (int(signs[0]), int(signs[1]))
        if len(origin) != 2 or not all(isinstance(v, (int, float)) and math.isfinite(v) for v in origin):
            raise HardwareError(f"origin must be two finite angles (rad), got {origin!r}")
        self.origin = (float(origin[0]), float(origin[1]))
        self._card: Any = None  # quanser.hardware.HIL, untyped
        self._task: Any = None
        self._watchdog = False
        # Buffers of the types the HIL API takes (t_double[], t_int32[], t_boolean[]).
        self._ai = array.array("d", [0.0] * len(ANALOG_IN))
        self._enc = array.array("i", [0] * len(ENCODER_IN))
        self._other = array.array("d", [0.0] * len(TACHOMETER_IN))
        self._volts = array.array("d", [0.0] * len(ANALOG_OUT))

    @property
    def has_hardware_clock(self) -> bool:
        return True

    @property
    def is_open(self) -> bool:
        return self._card is not None

    def check_dependencies(self) -> None:
        """MissingDependencyError (:data:`INSTALL_HINT`) without Quanser's ``quanser.hardware``."""
        _import_hil()

    def open(self, rate_hz: float, watchdog_s: float) -> None:
        check_rate(rate_hz, watchdog_s)
        hw, overflow_modes = _import_hil()
        self._hw, self._rate, self._watchdog_s = hw, float(rate_hz), float(watchdog_s)
        self._samples, self._overflows = 0, 0
        try:
            self._card = hw.HIL()
            self._card.open(CARD_TYPE, self.board_id)
            card = self._card
            self.write(0.0, 0.0)
            self.enable(False)
            card.set_encoder_counts(_channels(ENCODER_IN), len(ENCODER_IN),
                                    array.array("i", [0] * len(ENCODER_IN)))
            card.watchdog_set_analog_expiration_state(
                _channels(ANALOG_OUT), len(ANALOG_OUT), array.array("d", [0.0] * len(ANALOG_OUT)))
            card.watchdog_set_digital_expiration_state(
                _channels(DIGITAL_OUT), len(DIGITAL_OUT),
                array.array("i", [hw.DigitalState.LOW] * len(DIGITAL_OUT)))
            card.watchdog_set_other_expiration_state(
                _channels(LED_OUT), len(LED_OUT), array.array("d", LED_WATCHDOG))
            self._task = card.task_create_reader(
                max(2, math.ceil(self.buffer_s * rate_hz)),
                _channels(ANALOG_IN), len(ANALOG_IN), _channels(ENCODER_IN), len(ENCODER_IN),
                None, 0, _channels(TACHOMETER_IN), len(TACHOMETER_IN))
            mode = (overflow_modes.WAIT_ON_OVERFLOW if self.overflow == "wait"
                    else overflow_modes.OVERWRITE_ON_OVERFLOW)
            card.task_set_buffer_overflow_mode(self._task, mode)
            card.watchdog_start(float(watchdog_s))
            self._watchdog = True
            card.task_start(self._task, hw.Clock.HARDWARE_CLOCK_0, self._rate, hw.HIL.INFINITE)
        except hw.HILError as e:
            self.close()
            raise HardwareError(f"opening {CARD_TYPE} board {self.board_id!r}: {_message(e)}") from e

    def read(self) -> Reading:
        card = self._require("read")
        try:
            n = card.task_read(self._task, 1, self._ai, self._enc, None, self._other)
            if n < 1:
                raise HardwareError("the hardware-timed read task stopped")
            if not card.watchdog_reload():
                raise HardwareError("the watchdog expired: outputs are at 0 V, motors disabled")
            self._overflows = card.task_get_buffer_overflows(self._task)
        except self._hw.HILError as e:
            raise HardwareError(f"reading the Aero 2: {_message(e)}") from e
        self._samples += n
        t = (self._samples + self._overflows - 1) / self._rate
        sp, sy = self.signs
        return Reading(t, self.origin[0] + sp * self._enc[0] * _SCALE[0],
                       self.origin[1] + sy * self._enc[1] * _SCALE[1],
                       sp * self._other[0] * _SCALE[0], sy * self._other[1] * _SCALE[1],
                       (self._ai[0], self._ai[1]), True,
                       (self._other[2] * _ROTOR_SCALE, self._other[3] * _ROTOR_SCALE))

    def write(self, u1: float, u2: float) -> None:
        card = self._require("write")
        if not (math.isfinite(u1) and math.isfinite(u2)):
            raise HardwareError(f"refusing a non-finite rotor voltage: u = ({u1}, {u2})")
        self._volts[0] = min(max(float(u1), -AMPLIFIER_LIMIT), AMPLIFIER_LIMIT)
        self._volts[1] = min(max(float(u2), -AMPLIFIER_LIMIT), AMPLIFIER_LIMIT)
        self._call(card.write_analog, _channels(ANALOG_OUT), len(ANALOG_OUT), self._volts)

    def enable(self, on: bool) -> None:
        card = self._require("enable")
        states = array.array("b", [1 if on else 0] * len(DIGITAL_OUT))  # t_boolean[]
        self._call(card.write_digital, _channels(DIGITAL_OUT), len(DIGITAL_OUT), states)

    def led(self, r: float, g: float, b: float) -> None:
        card = self._require("led")
        self._call(card.write_other, _channels(LED_OUT), len(LED_OUT), array.array("d", (r, g, b)))

    def close(self, *, outputs_safe: bool = True) -> None:
        """Stop and delete the task, stop the watchdog, close the card; every
        step is attempted, the first failure is raised at the end.

        With ``outputs_safe=False`` the watchdog is never stopped: the card is
        first held open, unfed, until it reports the watchdog expired (its
        expiration state: 0 V, enable off, LED blue), for at most
        ``EXPIRY_WAIT`` timeouts; HardwareError if it never does.

        Parameters
        ----------
        outputs_safe : bool, optional
            Whether the caller confirmed 0 V and the motors disabled.

        Raises
        ------
        HardwareError
            A step failed (the first failure), or the watchdog never expired.
        """
        card, self._card = self._card, None
        if card is None:
            return
        errors = []
        steps = []
        if not outputs_safe:
            steps.append(lambda: self._await_expiry(card))
        if self._task is not None:
            steps += [lambda: card.task_stop(self._task), lambda: card.task_delete(self._task)]
        if self._watchdog and outputs_safe:
            steps.append(card.watchdog_stop)
        steps.append(card.close)
        for step in steps:
            try:
                step()
            except Exception as e:  # noqa: BLE001 - every step is attempted
                errors.append(e)
        self._task, self._watchdog = None, False
        if errors:
            raise HardwareError(f"closing the Aero 2: {_message(errors[0])}") from errors[0]

    def _await_expiry(self, card) -> None:
        """Block until the card's watchdog has expired (the outputs are then in
        their expiration state), polling every ``EXPIRY_POLL`` s."""
        if not self._watchdog:
            raise HardwareError("the outputs could not be confirmed safe and no watchdog is armed: "
                                "switch the amplifier off")
        deadline = time.monotonic() + EXPIRY_WAIT * self._watchdog_s
        while not card.watchdog_is_expired():
            if time.monotonic() > deadline:
                raise HardwareError(f"the watchdog did not expire within {EXPIRY_WAIT} x "
                                    f"{self._watchdog_s} s: the outputs may still be live")
            time.sleep(EXPIRY_POLL)

    def describe(self) -> dict:
        return {**super().describe(), "card": CARD_TYPE, "board_id": self.board_id,
                "overflow": self.overflow, "signs": list(self.signs), "origin": list(self.origin),
                "encoder_counts_per_rev": [PITCH_COUNTS_PER_REV, YAW_COUNTS_PER_REV]}

    def _require(self, what: str):
        if self._card is None:
            raise HardwareError(f"{what}() on a Quanser Aero 2 that is not open")
        return self._card

    def _call(self, fn, *args) -> None:
        try:
            fn(*args)
        except self._hw.HILError as e:
            raise HardwareError(f"{fn.__name__}: {_message(e)}") from e


def _message(e: BaseException) -> str:
    """The HIL error's own message where it has one."""
    get = getattr(e, "get_error_message", None)
    try:
        return f"{get()} (HIL error {getattr(e, 'error_code', '?')})" if get else str(e)
    except Exception:  # noqa: BLE001 - the message lookup needs the native library
        return f"HIL error {getattr(e, 'error_code', e)}"
