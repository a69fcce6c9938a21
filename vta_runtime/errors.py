"""Which exceptions are the user's to fix (a clear message, no traceback), and the exit code of each."""
from __future__ import annotations

import difflib
from collections.abc import Iterable


class UserError(Exception):
    """A mistake the user can fix from the message alone; `vta` prints it without a traceback."""

    exit_code = 2


class SettingsError(UserError, ValueError):
    """A settings file, table or value that does not fit (unknown key, wrong type, unknown actor)."""


class Unreachable(UserError):
    """Nothing answered in time (no router at the endpoint, no robot on it): exit code 1, like a timeout."""

    exit_code = 1


def is_user_error(exc: BaseException) -> bool:
    """True for bad input: missing files, bad settings, malformed domains, missing models."""
    names = {"DomainError", "AudioError", "ModelNotFound", "MicrophoneUnavailable", "RecordingError", "TtsError",
             "CasesError", "ServeError"}
    return isinstance(exc, (UserError, FileNotFoundError, KeyError)) or type(exc).__name__ in names


def did_you_mean(word: str, choices: Iterable[str]) -> str:
    """' (did you mean X?)' for the closest choice, or '' when nothing is close."""
    close = difflib.get_close_matches(word, sorted(choices), n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def exit_code(exc: BaseException) -> int:
    """The exit code of a user error: 2 (bad input) unless the error says otherwise."""
    return int(getattr(exc, "exit_code", 2))
