"""The exceptions raised by heli; all derive from :class:`HeliError`."""

from __future__ import annotations

__all__ = [
    "HeliError", "ConfigError", "FileError", "DivergedError", "HardwareError", "SafeStopError",
    "MissingDependencyError",
    "HeliWarning", "InertNetworkWarning", "SuspiciousSettingWarning",
]


class HeliError(Exception):
    """Base class of every error heli raises."""


class ConfigError(HeliError, ValueError):
    """An illegal scenario: ``field`` is the dotted path (``"observer.P11"``),
    ``value`` the offending value, ``str()`` the full message
    (``"observer.P11 must be > 0, got -5"``)."""

    def __init__(self, field: str, value: object, message: str) -> None:
        super().__init__(field, value, message)  # args kept so the error pickles
        self.field = field
        self.value = value
        self.message = message

    def __str__(self) -> str:
        return self.message


class FileError(HeliError):
    """A file heli cannot read as what it should be, or may not write:
    ``path`` is the file, ``str()`` says which and what is wrong
    (``"'run.npz': not a heli result: x has shape (5, 3), expected (5, 4)"``)."""

    def __init__(self, path: object, message: str) -> None:
        super().__init__(path, message)  # args kept so the error pickles
        self.path = str(path)
        self.message = message

    def __str__(self) -> str:
        return self.message


class DivergedError(HeliError):
    """A run left the divergence limit (``simulation.divergence_limit``)."""


class HardwareError(HeliError):
    """The hardware backend failed (card, watchdog, missed samples)."""


class SafeStopError(HardwareError):
    """The safe stop at the end of a real-time run could not confirm 0 V and
    motors disabled (or could not close the backend). ``stop`` is the
    :class:`heli.realtime.safety.StopRecord` (also in the log's end record);
    ``run_error`` the error that ended the run, if any. ``heli run`` exits
    with status 3."""

    def __init__(self, message: str, stop: object = None, run_error: BaseException | None = None) -> None:
        super().__init__(message)
        self.stop, self.run_error = stop, run_error


class MissingDependencyError(HeliError, ImportError):
    """A feature needs an optional dependency that is not installed:
    ``module`` is the missing module, ``extra`` the heli extra that installs
    it (None when none does: Quanser's SDK); ``str()`` says both (``"heli.sweep needs pandas, which is not
    installed: pip install 'heli[sweep]'"``). Raised before any work is done
    (:mod:`heli.io.extras`). It is an ImportError too."""

    def __init__(self, module: str, extra: str | None, message: str) -> None:
        super().__init__(module, extra, message)  # args kept so the error pickles
        self.module = module
        self.extra = extra
        self.message = message

    def __str__(self) -> str:
        return self.message


class HeliWarning(UserWarning):
    """Base class of the warnings heli issues about suspicious settings."""


class InertNetworkWarning(HeliWarning):
    """An RBF network of a run has a share below 1 % in what it enters
    (:mod:`heli.run.networks`): it does nothing that matters."""


class SuspiciousSettingWarning(HeliWarning):
    """A run's settings make it say less than it seems to (:mod:`heli.run.diagnostics`):
    it ends before the fault time ``fault.Tf`` (the fault never happens), or
    the voltage saturation clamps the command for most of the run."""
