"""The bytes of a run log (``docs/realtime.md``, "The log"), shared by its
writer (:mod:`heli.realtime.writer`) and its reader (:mod:`heli.realtime.log`)::

    b"HELILOG\\x01"                          8 bytes: magic and format version 1
    frame*                                  until the end of the file
    frame = kind (1 byte) | length (uint32 LE) | crc32 of payload (uint32 LE) | payload
"""

from __future__ import annotations

import struct
import zlib

__all__ = ["MAGIC", "HEADER", "DATA", "END", "COLUMNS", "FLUSH_INTERVAL", "FRAME", "frame"]

MAGIC = b"HELILOG\x01"
FRAME = struct.Struct("<cII")
HEADER, DATA, END = b"H", b"D", b"E"

#: One row per period. The measurement is the healthy one (before software
#: fault injection); u is the controller's command, u_applied what was written.
COLUMNS = (
    "t", "theta", "psi", "theta_dot", "psi_dot", "y_f_theta", "y_f_psi",
    "x_hat_theta", "x_hat_psi", "x_hat_theta_dot", "x_hat_psi_dot", "x_d_theta", "x_d_psi",
    "u_pitch", "u_yaw", "u_applied_pitch", "u_applied_yaw", "lambda_hat", "zeta_hat",
    "current_0", "current_1", "rotor_speed_0", "rotor_speed_1", "start_error", "compute_time", "work_time", "overrun", "missed",
)
#: Default time span of buffered rows before they are written out, s.
FLUSH_INTERVAL = 0.1




def frame(kind: bytes, payload: bytes) -> bytes:
    """One frame of ``kind`` around ``payload``."""
    return FRAME.pack(kind, len(payload), zlib.crc32(payload)) + payload
