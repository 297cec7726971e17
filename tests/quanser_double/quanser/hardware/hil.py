"""``HIL``: the real class's methods used for the Aero 2, same names,
parameters, return values and buffer types (Quanser's hil.py: every array
goes through ``ffi.from_buffer("<C type>[]", buf)``; ``None`` is NULL and is
allowed only with a zero count). The work is done by the simulated device."""

from . import _device
from .exceptions import HILError

__all__ = ["HIL"]

# C element type -> (item size, allowed struct format codes)
_TYPES = {
    "t_uint32": (4, "IiLl"),
    "t_int32": (4, "iIlL"),
    "t_double": (8, "d"),
    "t_boolean": (1, "bBc?"),
    "t_digital_state": (4, "iIlL"),
}


def _array(buf, ctype, count, writable=False):
    """The buffer as a list of ``count`` values, refusing what from_buffer
    (or the C function, reading ``count`` elements) would not accept."""
    if buf is None:
        if count:
            raise HILError(-1)
        return []
    try:
        view = memoryview(buf)
    except TypeError as e:  # e.g. a list: cffi raises TypeError too
        raise TypeError(f"{ctype}[] needs a buffer (array.array or numpy array), got {type(buf).__name__}") from e
    size, formats = _TYPES[ctype]
    fmt = view.format.lstrip("<=@")
    if view.itemsize != size or fmt not in formats:
        raise TypeError(f"{ctype}[] given a buffer of format {view.format!r}, item size {view.itemsize}")
    if writable and view.readonly:
        raise TypeError(f"{ctype}[] output buffer is read-only")
    if view.ndim != 1 or len(view) < count:
        raise HILError(-1)
    return view


class HIL:
    """One card. ``HIL()`` does not open; ``HIL(card_type, card_identifier)`` does."""

    INFINITE = -1

    def __init__(self, card_type=None, card_identifier=None):
        self._card = None
        if card_type is not None or card_identifier is not None:
            self.open(card_type, card_identifier)

    # -- configuration ------------------------------------------------------------------
    def open(self, card_type, card_identifier):
        self.close()
        if not isinstance(card_type, str) or not isinstance(card_identifier, str):
            raise TypeError("card_type and card_identifier must be str")
        self._card = _device.connect(card_type, card_identifier)

    def close(self):
        if self._card is None:
            return
        self._card.disconnect()
        self._card = None

    def is_valid(self):
        return self._card is not None

    def _dev(self):
        if self._card is None:
            raise HILError(-2)
        return self._card

    def set_encoder_counts(self, channels, num_channels, counts):
        ch = _array(channels, "t_uint32", num_channels)
        values = _array(counts, "t_int32", num_channels)
        self._dev().set_encoder_counts([ch[i] for i in range(num_channels)],
                                       [values[i] for i in range(num_channels)])

    # -- immediate I/O ------------------------------------------------------------------
    def write_analog(self, channels, num_channels, buffer):
        ch = _array(channels, "t_uint32", num_channels)
        v = _array(buffer, "t_double", num_channels)
        self._dev().write("analog", {ch[i]: float(v[i]) for i in range(num_channels)})

    def write_digital(self, channels, num_channels, buffer):
        ch = _array(channels, "t_uint32", num_channels)
        v = _array(buffer, "t_boolean", num_channels)
        self._dev().write("digital", {ch[i]: int(bool(v[i] if not isinstance(v[i], bytes) else v[i][0]))
                                      for i in range(num_channels)})

    def write_other(self, channels, num_channels, buffer):
        ch = _array(channels, "t_uint32", num_channels)
        v = _array(buffer, "t_double", num_channels)
        self._dev().write("other", {ch[i]: float(v[i]) for i in range(num_channels)})

    # -- tasks ----------------------------------------------------------------------------
    def task_create_reader(self, samples_in_buffer, analog_channels, num_analog_channels,
                           encoder_channels, num_encoder_channels, digital_channels,
                           num_digital_channels, other_channels, num_other_channels):
        lists = []
        for buf, n in ((analog_channels, num_analog_channels), (encoder_channels, num_encoder_channels),
                       (digital_channels, num_digital_channels), (other_channels, num_other_channels)):
            view = _array(buf, "t_uint32", n)
            lists.append([view[i] for i in range(n)])
        task = self._dev().create_reader(int(samples_in_buffer), *lists)
        return [task]  # like ffi.new("t_task *"): the methods use task[0]

    def task_set_buffer_overflow_mode(self, task, mode):
        task[0].overflow_mode = mode

    def task_get_buffer_overflows(self, task):
        return task[0].overflows

    def task_start(self, task, clock, frequency, num_samples):
        task[0].start(clock, float(frequency), num_samples)

    def task_read(self, task, num_samples, analog_buffer, encoder_buffer, digital_buffer, other_buffer):
        t = task[0]
        buffers = (_array(analog_buffer, "t_double", len(t.analog) * num_samples, True),
                   _array(encoder_buffer, "t_int32", len(t.encoder) * num_samples, True),
                   _array(digital_buffer, "t_boolean", len(t.digital) * num_samples, True),
                   _array(other_buffer, "t_double", len(t.other) * num_samples, True))
        return t.read(num_samples, *buffers)

    def task_stop(self, task):
        task[0].stop()

    def task_delete(self, task):
        task[0].delete()

    # -- watchdog -------------------------------------------------------------------------
    def watchdog_set_analog_expiration_state(self, channels, num_channels, voltages):
        ch, v = _array(channels, "t_uint32", num_channels), _array(voltages, "t_double", num_channels)
        self._dev().expiration["analog"] = {ch[i]: float(v[i]) for i in range(num_channels)}

    def watchdog_set_digital_expiration_state(self, channels, num_channels, states):
        ch, v = _array(channels, "t_uint32", num_channels), _array(states, "t_digital_state", num_channels)
        self._dev().expiration["digital"] = {ch[i]: int(v[i]) for i in range(num_channels)}

    def watchdog_set_other_expiration_state(self, channels, num_channels, states):
        ch, v = _array(channels, "t_uint32", num_channels), _array(states, "t_double", num_channels)
        self._dev().expiration["other"] = {ch[i]: float(v[i]) for i in range(num_channels)}

    def watchdog_start(self, timeout):
        self._dev().watchdog_start(float(timeout))

    def watchdog_stop(self):
        self._dev().watchdog_stop()

    def watchdog_reload(self):
        return self._dev().watchdog_reload()

    def watchdog_is_expired(self):
        return self._dev().watchdog_expired()

    def watchdog_clear(self):
        self._dev().watchdog_clear()
