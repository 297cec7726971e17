"""The simulated Aero 2 behind the test double (not part of Quanser's API).

``install(scenario)`` makes the next ``HIL.open("quanser_aero2_usb", id)``
connect to a new simulated unit, returned for inspection: ``outputs`` (the
analog, digital and other outputs by channel now), ``history`` (every write,
in order, with the watchdog's own actions), ``state`` (the plant),
``board_id``, ``open``, ``expired_at`` (the watchdog's expiry instant, on the
``time.monotonic`` clock). The physics is the Rust plant
(``heli._core.PlantSim``) with the 24 V amplifier limit and the scenario's
dead zone.

As on the card, the outputs are the amplifier's: they persist after the card
is closed, until the watchdog (if still running) expires, in wall-clock time.
An expiry that falls inside a sample interval cuts the voltages at that
instant. ``fail_writes`` injects faults: ``{"analog": n}`` makes the next n
analog writes raise HILError (``math.inf``: all of them)."""

import json
import math
import time

from heli import _core

from .exceptions import HILError

__all__ = ["install", "connect", "Aero2Device"]

CARD_TYPE = "quanser_aero2_usb"
COUNTS_PER_REV = {0: 2048, 1: 2048, 2: 2880, 3: 4096}  # rotor 0/1, pitch, yaw (4X)
ANALOG_OUT, DIGITAL_OUT, OTHER_OUT = {0, 1}, {0, 1}, {11000, 11001, 11002}
ANALOG_IN, ENCODER_IN = {0, 1}, {0, 1, 2, 3}
OTHER_IN = {3000, 3001, 3002, 4000, 4001, 4002, 14000, 14001, 14002, 14003}
MOTOR_RESISTANCE = 8.4  # ohm: currents = applied volts / R without a rotor model ([plant.rotor])

_installed = None


def install(scenario):
    """The unit the next open connects to."""
    global _installed
    _installed = Aero2Device(scenario)
    return _installed


def connect(card_type, card_identifier):
    if card_type != CARD_TYPE or _installed is None or _installed.open:
        raise HILError(-3)
    _installed.board_id, _installed.open = card_identifier, True
    return _installed


def _check(channels, valid):
    if any(c not in valid for c in channels):
        raise HILError(-4)


class Aero2Device:
    def __init__(self, scenario):
        machine = scenario.with_({"saturation.enabled": True, "saturation.limit": 24.0})
        self.plant = _core.PlantSim(json.dumps(machine.to_dict()))
        self._outputs = {"analog": {0: 0.0, 1: 0.0}, "digital": {0: 0, 1: 0},
                         "other": {11000: 0.0, 11001: 0.0, 11002: 0.0}}
        self.fail_writes = {}  # kind -> how many of the next writes fail
        self.expired_at = None
        self.history = []
        self.expiration = {"analog": {}, "digital": {}, "other": {}}
        self.offsets = {c: 0 for c in COUNTS_PER_REV}
        self.board_id, self.open = None, False
        self.tasks = []
        self._watchdog = None  # timeout while running
        self._reloaded = 0.0
        self.expired = False

    @property
    def state(self):
        return self.plant.state

    @property
    def outputs(self):
        """The outputs now: the watchdog may have expired since the last call."""
        self._check_watchdog()
        return self._outputs

    @state.setter
    def state(self, x):
        self.plant.state = tuple(x)

    def disconnect(self):
        for task in self.tasks:
            task.running = False
        self.open = False
        self.history.append(("close", {}))

    # -- outputs --------------------------------------------------------------------------
    def write(self, kind, values):
        self._check_watchdog()
        _check(values, {"analog": ANALOG_OUT, "digital": DIGITAL_OUT, "other": OTHER_OUT}[kind])
        if self.expired:
            raise HILError(-6)
        if self.fail_writes.get(kind, 0) > 0:
            self.fail_writes[kind] -= 1
            self.history.append((kind + "_failed", dict(values)))
            raise HILError(-8)
        self._outputs[kind].update(values)
        self.history.append((kind, dict(values)))

    def voltages(self):
        """What drives the plant now: 0 unless the amplifier is enabled."""
        a, d = self._outputs["analog"], self._outputs["digital"]
        return (a[0] if d[0] else 0.0, a[1] if d[1] else 0.0)

    def run(self, t0, t1):
        """Advance the plant over the wall-clock interval [t0, t1] under the
        outputs in force, cutting them at the watchdog's expiry inside it."""
        te = self._expiry()
        if te is not None and te < t1:
            if te > t0:
                self.plant.advance(self.voltages(), te - t0)
                t0 = te
            self._expire(te)
        if t1 > t0:
            self.plant.advance(self.voltages(), t1 - t0)

    # -- inputs ---------------------------------------------------------------------------
    def set_encoder_counts(self, channels, counts):
        _check(channels, ENCODER_IN)
        for c, n in zip(channels, counts):
            self.offsets[c] = n - self._raw_count(c)

    def _raw_count(self, channel):
        theta, psi = self.plant.state[:2]
        angle = {2: theta, 3: psi}.get(channel, 0.0)  # rotor angles are not modelled
        return round(angle * COUNTS_PER_REV[channel] / (2 * math.pi))

    def sample(self, analog, encoder, other):
        """Values of one sample for the channel lists."""
        x = self.plant.state
        applied = self.plant.actuate(self.voltages())
        modelled = self.plant.currents  # the rotor model's, if the plant has one
        ai = [modelled[c] if modelled else applied[c] / MOTOR_RESISTANCE for c in analog]
        enc = [self._raw_count(c) + self.offsets[c] for c in encoder]
        w = self.plant.rotor_speeds  # rad/s
        rates = {14002: x[2] * COUNTS_PER_REV[2] / (2 * math.pi), 14003: x[3] * COUNTS_PER_REV[3] / (2 * math.pi),
                 14000: w[0] * COUNTS_PER_REV[0] / (2 * math.pi), 14001: w[1] * COUNTS_PER_REV[1] / (2 * math.pi)}
        return ai, enc, [rates.get(c, 0.0) for c in other]

    def create_reader(self, samples_in_buffer, analog, encoder, digital, other):
        if not self.open:
            raise HILError(-2)
        _check(analog, ANALOG_IN)
        _check(encoder, ENCODER_IN)
        _check(other, OTHER_IN)
        if digital:
            raise HILError(-4)  # the Aero 2 backend reads no digital inputs
        task = ReaderTask(self, samples_in_buffer, analog, encoder, digital, other)
        self.tasks.append(task)
        return task

    # -- watchdog (wall clock) --------------------------------------------------------------
    def watchdog_start(self, timeout):
        self._watchdog, self._reloaded, self.expired = timeout, time.monotonic(), False
        self.history.append(("watchdog_start", {"timeout": timeout}))

    def watchdog_stop(self):
        self._watchdog = None
        self.history.append(("watchdog_stop", {}))

    def _expiry(self):
        """When the running watchdog expires unless reloaded (None if it is
        stopped or has expired)."""
        if self._watchdog is None or self.expired:
            return None
        return self._reloaded + self._watchdog

    def _expire(self, at):
        self.expired, self.expired_at = True, at
        for kind, values in self.expiration.items():
            self._outputs[kind].update(values)
        self.history.append(("watchdog_expired", {k: dict(v) for k, v in self.expiration.items()}))

    def _check_watchdog(self):
        te = self._expiry()
        if te is not None and time.monotonic() > te:
            self._expire(te)

    def watchdog_reload(self):
        self._check_watchdog()
        if self.expired:
            return False
        self._reloaded = time.monotonic()
        return True

    def watchdog_expired(self):
        self._check_watchdog()
        return self.expired

    def watchdog_clear(self):
        self.expired, self.expired_at = False, None
        self._reloaded = time.monotonic()


class ReaderTask:
    """A hardware-timed reader: sample k is taken at start + k / frequency
    (wall clock), when the plant has been advanced to k / frequency."""

    def __init__(self, device, size, analog, encoder, digital, other):
        self.device, self.size = device, size
        self.analog, self.encoder, self.digital, self.other = analog, encoder, digital, other
        self.overflow_mode = 0  # ERROR_ON_OVERFLOW, the real default
        self.overflows = 0
        self.running = self.deleted = False

    def start(self, clock, frequency, num_samples):
        if clock != 0:
            raise HILError(-1)  # the loop must use HARDWARE_CLOCK_0
        self.frequency, self.limit = frequency, num_samples
        self.t_start, self.next, self.running = time.monotonic(), 0, True

    def read(self, num_samples, ai_buf, enc_buf, dig_buf, other_buf):
        if not self.running:
            return 0
        if num_samples != 1:
            raise HILError(-1)  # the double serves one sample per read, as the loop asks
        if self.limit != -1 and self.next >= self.limit:
            return 0
        period = 1.0 / self.frequency
        available = math.floor((time.monotonic() - self.t_start) / period) + 1 - self.next
        if available > self.size:  # the reader fell behind by more than the buffer
            if self.overflow_mode == 0:
                raise HILError(-5)
            if self.overflow_mode == 1:  # OVERWRITE_ON_OVERFLOW: the oldest samples are lost
                lost = available - self.size
                self.device.run(self._at(self.next - 1), self._at(self.next - 1 + lost))
                self.next += lost
                self.overflows += lost
            elif self.overflow_mode == 3:  # WAIT_ON_OVERFLOW (simulated cards): the clock waits
                self.t_start += (available - self.size) * period
        wait = self.t_start + self.next * period - time.monotonic()
        if wait > 0:
            time.sleep(wait)  # the hardware clock paces the caller
        if self.next > 0:
            self.device.run(self._at(self.next - 1), self._at(self.next))
        self.next += 1
        ai, enc, other = self.device.sample(self.analog, self.encoder, self.other)
        for buf, values in ((ai_buf, ai), (enc_buf, enc), (other_buf, other)):
            for i, v in enumerate(values):
                buf[i] = v
        return 1

    def _at(self, k):
        """The wall-clock instant of sample k."""
        return self.t_start + k / self.frequency

    def stop(self):
        self.running = False
        self.device.history.append(("task_stop", {}))

    def delete(self):
        self.deleted = True
        self.device.history.append(("task_delete", {}))
