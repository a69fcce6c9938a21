"""Which exceptions are the user's to fix (a clear message, no traceback), and the exit code of each."""
from __future__ import annotations


class UserError(Exception):
    """A mistake the user can fix from the message alone; `vta` prints it without a traceback."""

    exit_code = 2


class Unreachable(UserError):
    """Nothing answered in time (no router at the endpoint, no robot on it): exit code 1, like a timeout."""

    exit_code = 1


def is_user_error(exc: BaseException) -> bool:
    """True for bad input: missing files, bad settings, malformed domains, missing models."""
    from vta_runtime.actor import SettingsError

    names = {"DomainError", "AudioError", "ModelNotFound", "MicrophoneUnavailable", "RecordingError", "TtsError",
             "CasesError", "ServeError"}
    return isinstance(exc, (UserError, SettingsError, FileNotFoundError, KeyError)) or type(exc).__name__ in names


def exit_code(exc: BaseException) -> int:
    """The exit code of a user error: 2 (bad input) unless the error says otherwise."""
    return int(getattr(exc, "exit_code", 2))
