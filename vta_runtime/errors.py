"""Which exceptions are the user's to fix (a clear message, no traceback)."""
from __future__ import annotations


def is_user_error(exc: BaseException) -> bool:
    """True for bad input: missing files, bad settings, malformed domains, missing models."""
    from vta_runtime.actor import SettingsError

    names = {"DomainError", "AudioError", "ModelNotFound", "MicrophoneUnavailable", "RecordingError", "TtsError", "ServeError"}
    return isinstance(exc, (SettingsError, FileNotFoundError, KeyError)) or type(exc).__name__ in names
