"""Every error the HTTP API answers with: one table of codes, one JSON shape, the right HTTP status.

    {"error": "transcription_failed", "message": "the audio could not be decoded: ...", "code": "ASR_001"}

Bad input is always a 4xx with a message that says what to fix; a 500 would be a bug (and is logged).
docs/http-api.md prints this table (`vta_runtime.web.errors.markdown_table()` writes it).
"""
from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Any

log = logging.getLogger("vta.web")


@dataclass(frozen=True)
class ErrorCode:
    """One row of the table."""

    code: str
    status: int
    error: str
    meaning: str


_ROWS = (
    ErrorCode("REQ_001", 400, "invalid_request", "the body is not JSON, or a field is missing, unknown or of the wrong type"),
    ErrorCode("REQ_002", 413, "request_too_large", "the request body is over the size limit"),
    ErrorCode("REQ_003", 404, "not_found", "no such path"),
    ErrorCode("REQ_004", 405, "method_not_allowed", "the path exists, the method does not"),
    ErrorCode("AUTH_001", 401, "unauthorized", "a token is required (Authorization: Bearer TOKEN, or ?token= on a web socket)"),
    ErrorCode("AUTH_002", 429, "rate_limited", "too many requests from this client; the stop is never limited"),
    ErrorCode("ASR_001", 422, "transcription_failed", "the audio could not be decoded or transcribed"),
    ErrorCode("ASR_002", 400, "invalid_base64", "audio_data is not valid base64"),
    ErrorCode("ASR_003", 415, "unsupported_format", "format is not one of wav, flac, mp3, ogg"),
    ErrorCode("ASR_004", 400, "empty_audio", "no audio, or no samples in it"),
    ErrorCode("ASR_005", 413, "audio_too_long", "the audio is longer than the server's limit (default 30 s)"),
    ErrorCode("ASR_006", 400, "model_unavailable", "the model asked for is not the one this robot runs"),
    ErrorCode("ASR_007", 400, "language_unsupported", "the model does not transcribe this language"),
    ErrorCode("ASR_008", 504, "transcription_timeout", "the transcription took longer than the request's timeout"),
    ErrorCode("NLP_001", 400, "empty_text", "the text is empty or only spaces"),
    ErrorCode("NLP_002", 413, "text_too_long", "the text is longer than the limit (default 500 characters)"),
    ErrorCode("VLA_001", 503, "microphone_busy", "another audio command is being heard; retry after it"),
    ErrorCode("VLA_002", 504, "command_timeout", "the command did not reach a decision in time"),
    ErrorCode("ROBOT_001", 400, "invalid_plan",
              "give exactly one of command and plan; a plan needs 1-20 steps, each with its action's own parameters"),
    ErrorCode("ROBOT_002", 403, "plans_forbidden", "this server takes typed commands only (the secure profile)"),
    ErrorCode("ROBOT_003", 504, "stop_unconfirmed", "the stop went out, but no body confirmed zero velocity in time"),
    ErrorCode("ROBOT_004", 503, "robot_unavailable", "no robot state yet: no body is connected"),
    ErrorCode("EXEC_001", 404, "execution_not_found", "no execution with this id"),
    ErrorCode("SRV_001", 500, "internal_error", "a bug: the server logged it"),
)
CODES: dict[str, ErrorCode] = {r.code: r for r in _ROWS}


class ApiError(Exception):
    """An error answer: raise ApiError("ASR_002", "why") in a handler."""

    def __init__(self, code: str, message: str) -> None:
        super().__init__(message)
        self.row = CODES[code]
        self.message = message

    def body(self) -> dict[str, str]:
        return {"error": self.row.error, "message": self.message, "code": self.row.code}


def markdown_table() -> str:
    """The table of codes for the docs."""
    lines = ["| code | HTTP | error | meaning |", "| --- | --- | --- | --- |"]
    lines += [f"| `{r.code}` | {r.status} | `{r.error}` | {r.meaning} |" for r in _ROWS]
    return "\n".join(lines)


def _response(err: ApiError, req: Any = None) -> Any:
    from litestar import Response

    headers = {"Retry-After": "1"} if err.row.status == 429 else None
    body: dict[str, Any] = err.body()
    if req is not None and req.url.path.startswith("/v1/"):
        # OpenAI's error shape on the OpenAI-compatible paths, so that its clients show the message and code
        body = {"error": {"message": f"{err.message} ({err.row.code})", "type": err.row.error, "param": None,
                          "code": err.row.code}}
    return Response(body, status_code=err.row.status, headers=headers)


def exception_handlers() -> dict[Any, Any]:
    """Litestar exception handlers mapping everything to the one error shape."""
    from litestar.exceptions import HTTPException, ValidationException

    def on_api(req: Any, exc: ApiError) -> Any:
        return _response(exc, req)

    def on_validation(req: Any, exc: ValidationException) -> Any:
        extra = exc.extra if isinstance(exc.extra, list) else []
        detail = "; ".join(f"{e.get('key') or e.get('source') or ''}: {e.get('message', '')}".strip(": ")
                           for e in extra if isinstance(e, dict))
        return _response(ApiError("REQ_001", detail or str(exc.detail)), req)

    def on_http(req: Any, exc: HTTPException) -> Any:
        code = {401: "AUTH_001", 404: "REQ_003", 405: "REQ_004", 413: "REQ_002", 429: "AUTH_002"}.get(
            exc.status_code, "REQ_001" if 400 <= exc.status_code < 500 else "SRV_001")
        if code == "SRV_001":
            log.error("HTTP %s: %s", exc.status_code, exc.detail)
        return _response(ApiError(code, str(exc.detail)), req)

    def on_other(req: Any, exc: Exception) -> Any:
        log.error("internal error on %s %s: %r", req.method, req.url.path, exc, exc_info=exc)
        return _response(ApiError("SRV_001", f"{type(exc).__name__}: the server logged it"), req)

    return {ApiError: on_api, ValidationException: on_validation, HTTPException: on_http, Exception: on_other}
