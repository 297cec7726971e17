"""``HILError``: the real one carries a Quanser error code and looks its
message up in the native library; the double keeps a few messages here."""

__all__ = ["HILError"]

MESSAGES = {
    -1: "invalid argument (double: a buffer or channel list the C API would refuse)",
    -2: "the board is not open",
    -3: "no such board (double: no simulated Aero 2 installed for this card type)",
    -4: "invalid channel for this board",
    -5: "the task buffer overflowed",
    -6: "the watchdog has expired: access to the outputs is protected until watchdog_clear",
    -7: "the task is not running",
    -8: "the write failed (double: injected with Aero2Device.fail_writes)",
}


class HILError(Exception):
    def __init__(self, error_code):
        super().__init__(error_code)
        self.error_code = error_code

    def get_error_message(self, locale=None, buffer_size=-1):
        return MESSAGES.get(self.error_code, f"error {self.error_code}")
