"""Which exceptions `vta` reports as the user's to fix (one line, exit code 2) and which as a fault."""
from __future__ import annotations

from vta_runtime.errors import SettingsError, exit_code, is_user_error
from vta_runtime.hearing.audio import AudioError
from vta_runtime.hearing.microphone import MicrophoneUnavailable
from vta_runtime.hearing.models import ModelNotFound
from vta_runtime.hearing.tts import TtsError
from vta_runtime.replay import RecordingError
from vta_runtime.understanding.domain import DomainError
from vta_runtime.evaluation import CasesError
from vta_runtime.web.server import ServeError


def test_bad_input_is_the_users_and_a_fault_is_not():
    mine = [AudioError("truncated"), MicrophoneUnavailable("no device"), ModelNotFound("tiny.en"),
            TtsError("no voice"), RecordingError("not a recording"), DomainError("d.yaml", 3, "bad"),
            CasesError("not JSON"), ServeError("unsafe"), SettingsError("unknown key"), FileNotFoundError("x")]
    assert all(is_user_error(e) and exit_code(e) == 2 for e in mine), [e for e in mine if not is_user_error(e)]
    lookalike = type("AudioError", (RuntimeError,), {})("a bug")  # a class name is no proof: the declared kind is
    assert not any(is_user_error(e) for e in (RuntimeError("bug"), ValueError("bug"), lookalike))
