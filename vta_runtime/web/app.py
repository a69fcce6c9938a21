"""The HTTP server on the bus: the contract's routes, the OpenAI-compatible transcription, the event
stream, the remote microphone and the console, as one Litestar application around a running Robot.

Litestar, because it takes msgspec Structs as request and response bodies natively (the runtime's
messages are msgspec already: one validation library, not two), builds the OpenAPI document from them,
and brings web sockets, multipart forms, static files and a rate limiter; uvicorn serves it.
"""
from __future__ import annotations

import asyncio
import base64
import binascii
import hmac
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any

import msgspec
import numpy as np
from litestar import Litestar, Request, Response, WebSocket, get, post, websocket
from litestar.datastructures import UploadFile
from litestar.enums import RequestEncodingType
from litestar.exceptions import WebSocketDisconnect
from litestar.openapi import OpenAPIConfig
from litestar.params import Body, Parameter
from litestar.static_files import create_static_files_router

from vta_runtime.web import contract
from vta_runtime.web import schemas as s
from vta_runtime.web.errors import ApiError, exception_handlers
from vta_runtime.web.events import EventHub

STATIC = Path(__file__).resolve().parent / "static"
FORMATS = ("wav", "flac", "mp3", "ogg")
#: paths anyone may read without a token: the console's files and the API's description (no robot data)
PUBLIC = ("/", "/docs", "/openapi.json", "/static/", "/favicon.ico")
STOP_PATH = "/api/v1/robot/stop"


@dataclass
class ServeOptions:
    """The HTTP server's settings.

    host / port: where to listen (default 127.0.0.1:8080; any other host needs a token).
    token: the bearer token every API request must carry (None: no token; only on loopback).
    rate_limit: requests per second per client (token or address), None for none; the stop is exempt.
    max_audio_s: the longest audio accepted (default 30 s).
    max_text_chars: the longest text accepted (default 500 characters).
    allow_plans: POST /api/v1/robot/execute takes plans (default True; the secure profile: typed commands only,
        because only the dialog may publish plans there).
    """

    host: str = "127.0.0.1"
    port: int = 8080
    token: str | None = None
    rate_limit: int | None = None
    max_audio_s: float = 30.0
    max_text_chars: int = 500
    allow_plans: bool = True


def _is_public(path: str) -> bool:
    return path in PUBLIC or path.startswith("/static/")


def _token_of(scope: dict[str, Any]) -> str:
    for k, v in scope.get("headers", []):
        if k == b"authorization":
            val = v.decode("latin-1")
            return val[7:].strip() if val.lower().startswith("bearer ") else val.strip()
        if k == b"x-api-key":
            return v.decode("latin-1").strip()
    from urllib.parse import parse_qs

    qs = parse_qs(scope.get("query_string", b"").decode("latin-1"))
    return (qs.get("token") or [""])[0]


def token_middleware(token: str) -> Any:
    """ASGI middleware: every non-public path needs the token (constant-time compare)."""
    from litestar.middleware import DefineMiddleware

    expected = token.encode()

    def factory(app: Any) -> Any:
        async def mw(scope: dict[str, Any], receive: Any, send: Any) -> None:
            if scope["type"] in ("http", "websocket") and not _is_public(scope["path"]):
                if not hmac.compare_digest(_token_of(scope).encode(), expected):
                    if scope["type"] == "websocket":
                        # accept, then close with 4401: the client learns why (a refused handshake is only a 403)
                        await receive()
                        await send({"type": "websocket.accept"})
                        await send({"type": "websocket.close", "code": 4401, "reason": "missing or wrong token"})
                        return
                    body = msgspec.json.encode(ApiError("AUTH_001", "missing or wrong token").body())
                    await send({"type": "http.response.start", "status": 401,
                                "headers": [(b"content-type", b"application/json"),
                                            (b"www-authenticate", b"Bearer")]})
                    await send({"type": "http.response.body", "body": body})
                    return
            await app(scope, receive, send)
        return mw

    return DefineMiddleware(factory)


@dataclass
class TranscriptionForm:
    """OpenAI's multipart transcription form."""

    file: UploadFile
    model: str = "whisper-1"
    language: str | None = None
    prompt: str | None = None
    response_format: str = "json"
    temperature: float | None = None
    timestamp_granularities: list[str] | None = None


def create_app(robot: Any, opts: ServeOptions | None = None) -> Any:
    """The Litestar application serving one started Robot."""
    from vta_runtime.hearing import AudioError

    opts = opts or ServeOptions()
    hub = EventHub(robot)

    # ---- shared checks ---------------------------------------------------------------------------------
    def check_text(text: str | None) -> str:
        t = (text or "").strip()
        if not t:
            raise ApiError("NLP_001", "text is empty")
        if len(t) > opts.max_text_chars:
            raise ApiError("NLP_002", f"text is {len(t)} characters; the limit is {opts.max_text_chars}")
        return t

    def model_name() -> str:
        return str(robot.transcriber.settings.model)

    def check_model(model: str | None, language: str | None, openai: bool = False) -> None:
        name = model_name()
        if model and model != name and not (openai and model == "whisper-1"):
            raise ApiError("ASR_006", f"this robot runs {name!r}" + (" (or say 'whisper-1')" if openai else ""))
        lang = robot.transcriber.settings.language
        if language and language not in (lang, "auto") and not (lang == "auto"):
            raise ApiError("ASR_007", f"model {name!r} transcribes {lang!r}, not {language!r}")

    async def decode_audio(raw: bytes, fmt: str) -> np.ndarray:
        from vta_runtime.robot import audio_pcm

        fmt = (fmt or "").lower().lstrip(".")
        if fmt not in FORMATS:
            raise ApiError("ASR_003", f"format {fmt!r} is not one of {', '.join(FORMATS)}")
        if not raw:
            raise ApiError("ASR_004", "no audio data")
        # a generous byte bound before decoding anything (48 kHz stereo float32 of the longest audio, x2)
        if len(raw) > opts.max_audio_s * 48000 * 2 * 4 * 2 + 65536:
            raise ApiError("ASR_005", f"{len(raw)} bytes of audio is over the {opts.max_audio_s:g} s limit")
        try:
            pcm = await asyncio.to_thread(audio_pcm, bytes(raw), 16000, f".{fmt}")
        except AudioError as exc:
            raise ApiError("ASR_001", f"the audio could not be decoded: {exc}") from None
        if pcm.size == 0:
            raise ApiError("ASR_004", "the audio holds no samples")
        if pcm.size / 16000.0 > opts.max_audio_s:
            raise ApiError("ASR_005", f"the audio is {pcm.size / 16000.0:.1f} s; the limit is {opts.max_audio_s:g} s")
        return pcm

    def b64(data: str) -> bytes:
        try:
            return base64.b64decode(data, validate=True)
        except (binascii.Error, ValueError) as exc:
            raise ApiError("ASR_002", f"audio_data is not valid base64: {exc}") from None

    async def transcribe(pcm: np.ndarray, timeout: float, words: bool) -> Any:
        try:
            return await asyncio.wait_for(robot.transcribe_pcm(pcm, words=words), timeout)
        except asyncio.TimeoutError:
            raise ApiError("ASR_008", f"no transcription within {timeout:g} s") from None
        except AudioError as exc:
            raise ApiError("ASR_001", str(exc)) from None

    def execution(uid: str) -> s.Execution:
        try:
            rec = robot.record(uid)
        except KeyError:
            raise ApiError("EXEC_001", f"no execution {uid!r}") from None
        return contract.execution_of(rec, robot.state, robot.world)

    async def settle(uids: list[str], timeout: float, wait: bool) -> s.CommandResponse:
        """Wait for each utterance's decision (or its end, with wait) and answer for them."""
        deadline = time.monotonic() + timeout
        for uid in uids:
            rec = robot.record(uid)
            ev = rec.settled if wait else rec.decided
            try:
                await asyncio.wait_for(ev.wait(), max(0.0, deadline - time.monotonic()))
            except asyncio.TimeoutError:
                raise ApiError("VLA_002", f"utterance {uid} reached no {'end' if wait else 'decision'} "
                                          f"in {timeout:g} s (GET /api/v1/executions/{uid} tells more)") from None
        return contract.command_response([robot.record(u) for u in uids], robot.state, robot.world)

    def current_execution() -> str | None:
        for rec in robot.history(20):
            if contract.status_of_record(rec) == "executing":
                return rec.utterance_id
        return None

    # ---- the contract ----------------------------------------------------------------------------------
    @post("/api/v1/asr/transcribe", status_code=200, tags=["asr"])
    async def asr_transcribe(data: s.TranscribeRequest) -> s.TranscribeResponse:
        """Transcribe audio (base64 of a wav/flac/mp3/ogg file) with the robot's own model and bias. Acts on nothing."""
        t0 = time.perf_counter()
        check_model(data.model, data.language)
        pcm = await decode_audio(b64(data.audio_data), data.format)
        res = await transcribe(pcm, data.timeout, data.word_timestamps)
        return s.TranscribeResponse(
            transcription=res.text.strip(), confidence=round(res.confidence, 4), language=res.language or "en",
            processing_time=round(time.perf_counter() - t0, 4), audio_duration=round(pcm.size / 16000.0, 3),
            word_timestamps=[s.WordTimestamp(w, a, b) for w, a, b in res.words if any(c.isalnum() for c in w)],
            model=model_name(), no_speech="" if res.is_speech else (res.reason or "no speech"))

    @post("/api/v1/nlp/extract-intent", status_code=200, tags=["nlp"])
    async def nlp_extract_intent(data: s.ExtractIntentRequest) -> s.ExtractIntentResponse:
        """Understand one utterance against the robot's world (the intent actor's parse). Executes nothing."""
        text = check_text(data.text)
        t0 = time.perf_counter()
        parse = robot.parse(text)
        return contract.extract_response(parse, (time.perf_counter() - t0) * 1000.0, data.robot_capabilities)

    @post("/api/v1/vla/process-voice-command", status_code=200, tags=["vla"])
    async def vla_process_voice_command(data: s.VoiceCommandRequest) -> s.CommandResponse:
        """Hear a spoken command as from the robot's microphone (VAD, ASR, parse, dialog) and execute it.
        Answers at the dialog's decision, or at the command's end with wait=true."""
        check_model(None, data.language)
        pcm = await decode_audio(b64(data.audio_data), data.format)
        try:
            # an uploaded file needs no live pacing: as fast as the VAD keeps up, whatever the simulation's pace
            uids = await asyncio.wait_for(robot.play(pcm, realtime=False), data.timeout)
        except asyncio.TimeoutError:
            raise ApiError("VLA_001", f"the microphone stayed busy for {data.timeout:g} s") from None
        if not uids:
            empty = s.Execution(execution_id="", status="no_speech", source="audio", text="", transcription="",
                                intent=None, outcome="", reply="", plan=[], steps_total=0, steps_done=0,
                                progress=0.0, current_action="", results=[], latency_ms={})
            return s.CommandResponse(status="no_speech", transcription="", intent=None, execution_id="",
                                     estimated_completion=None, reply="", outcome="", execution=empty)
        return await settle(uids, data.timeout, data.wait)

    @post("/api/v1/robot/execute", status_code=200, tags=["robot"])
    async def robot_execute(data: s.ExecuteRequest) -> s.CommandResponse:
        """A typed command (understood and decided as if it were said) or a plan (checked by the controller)."""
        from vta_runtime.messages.actions import ACTIONS, DomainStep, as_action, plan_step

        if (data.command is None) == (data.plan is None):
            raise ApiError("ROBOT_001", "give exactly one of 'command' and 'plan'")
        if data.command is not None:
            uid = robot.send(check_text(data.command))
        else:
            if not opts.allow_plans:
                raise ApiError("ROBOT_002", "plans are refused here: send a typed command")
            if not 1 <= len(data.plan or []) <= 20:
                raise ApiError("ROBOT_001", "a plan needs 1 to 20 steps")
            steps = []
            for i, st in enumerate(data.plan or []):
                step = plan_step(st.action, {contract.INV_PARAMETER_NAMES.get(k, k): v for k, v in st.parameters.items()})
                if isinstance(step, DomainStep) and step.name in ACTIONS:  # an action of ours that does not fit
                    try:
                        as_action(step.name, step.args)
                    except ValueError as exc:
                        raise ApiError("ROBOT_001", f"step {i + 1}: {exc}") from None
                steps.append(step)  # an action no body here knows: the controller refuses it, saying so
            uid = await robot.execute(steps, text=f"plan: {', '.join(st.action for st in steps)}")
        return await settle([uid], data.timeout, data.wait)

    @get("/api/v1/robot/status", tags=["robot"])
    async def robot_status() -> s.RobotStatus:
        """Pose, room, held object and what the robot is doing."""
        return contract.robot_status(robot.state, current_execution())

    @post(STOP_PATH, status_code=200, tags=["robot"])
    async def robot_stop(data: Annotated[s.StopRequest | None, Body()] = None) -> s.StopResponse:
        """The e-stop. Answered once the body has handled it (zero velocity commanded); never rate-limited."""
        from vta_runtime.robot import StopTimeout

        t0 = time.perf_counter()
        try:
            st = await robot.stop((data.reason if data else "") or "stop (HTTP)")
        except StopTimeout as exc:
            raise ApiError("ROBOT_003", str(exc)) from None
        return s.StopResponse(stopped=True, latency_ms=round((time.perf_counter() - t0) * 1000.0, 2),
                              status=contract.robot_status(st, None))

    @get("/api/v1/executions/{execution_id:str}", tags=["robot"])
    async def get_execution(execution_id: str) -> s.Execution:
        """Progress and results of one command."""
        return execution(execution_id)

    @get("/api/v1/history", tags=["robot"])
    async def history(limit: Annotated[int, Parameter(ge=1, le=500)] = 20) -> s.HistoryResponse:
        """The latest commands this server has seen, newest first."""
        return s.HistoryResponse(executions=[contract.execution_of(r, robot.state, robot.world)
                                             for r in robot.history(limit)])

    @get("/api/v1/map", tags=["robot"])
    async def home_map() -> dict[str, Any]:
        """The home in 2D (metres): walls, furniture, places, objects, the user and the robot."""
        return contract.map_of(robot.world, robot.state, robot.scene, robot.poses)

    @get("/api/v1/replies/{reply_id:str}", tags=["robot"], media_type="audio/wav")
    async def reply_audio(reply_id: str) -> Response[bytes]:
        """The robot's voice for one reply (WAV), as announced on the event stream."""
        wav = hub.replies.get(reply_id)
        if wav is None:
            raise ApiError("EXEC_001", f"no reply audio {reply_id!r} (only the latest are kept)")
        return Response(wav, media_type="audio/wav")

    # ---- OpenAI-compatible ---------------------------------------------------------------------------------
    @post("/v1/audio/transcriptions", status_code=200, tags=["openai"])
    async def openai_transcriptions(
            data: Annotated[TranscriptionForm, Body(media_type=RequestEncodingType.MULTI_PART)]) -> Response[Any]:
        """OpenAI's transcription API (multipart file, model, language, prompt, response_format json/text/
        verbose_json): point OpenAI's client at this server's /v1 and get the robot's domain-biased transcription.
        `prompt` is accepted and not used: the robot's own bias prompt (its domain and world) is."""
        fmt = data.response_format
        if fmt not in ("json", "text", "verbose_json"):
            raise ApiError("REQ_001", f"response_format {fmt!r}: use json, text or verbose_json")
        check_model(data.model, data.language, openai=True)
        if not isinstance(data.file, UploadFile):
            raise ApiError("REQ_001", "'file' must be an uploaded file")
        raw = await data.file.read()
        suffix = Path(data.file.filename or "audio.wav").suffix.lstrip(".").lower() or "wav"
        pcm = await decode_audio(raw, suffix if suffix in FORMATS else "wav")
        res = await transcribe(pcm, 60.0, fmt == "verbose_json")
        text = res.text.strip()
        if fmt == "text":
            return Response(text + "\n", media_type="text/plain")
        if fmt == "json":
            return Response(s.OpenAITranscription(text=text))
        dur = round(pcm.size / 16000.0, 3)
        words = [s.OpenAIWord(w, a, b) for w, a, b in res.words if any(c.isalnum() for c in w)]
        seg = s.OpenAISegment(id=0, seek=0, start=0.0, end=dur, text=text, tokens=[], temperature=0.0,
                              avg_logprob=round(res.avg_logprob, 4), compression_ratio=round(res.compression_ratio, 4),
                              no_speech_prob=round(res.no_speech_prob, 4))
        return Response(s.OpenAIVerboseTranscription(task="transcribe", language="english" if res.language == "en"
                                                     else res.language, duration=dur, text=text,
                                                     segments=[seg] if text else [], words=words))

    # ---- streams -----------------------------------------------------------------------------------------------
    @websocket("/api/v1/events")
    async def events(socket: WebSocket) -> None:
        """What happens, as JSON events: command, transcript, parse, turn, prompt, reply, reply_audio, action,
        plan_result, estop, robot (5 Hz), world (1 Hz), path. The first event is a 'map'."""
        await socket.accept()
        q = hub.connect()
        try:
            await socket.send_text(msgspec.json.encode({"type": "map", **contract.map_of(
                robot.world, robot.state, robot.scene, robot.poses)}).decode())
            while True:
                await socket.send_text(await q.get())
        except (WebSocketDisconnect, RuntimeError, OSError):
            pass
        finally:
            hub.disconnect(q)

    @websocket("/api/v1/mic")
    async def mic(socket: WebSocket) -> None:
        """A remote microphone: {"type": "start"}, then binary frames of 16 kHz mono float32 little-endian,
        then {"type": "end"}. While one is talking, others wait (one audio source at a time)."""
        await socket.accept()
        talking = False
        buf = np.zeros(0, np.float32)
        try:
            while True:
                msg = await socket.receive()
                if msg.get("type") == "websocket.disconnect":
                    break
                raw, text = msg.get("bytes"), msg.get("text")
                if text:
                    try:
                        kind = msgspec.json.decode(text).get("type")
                    except (msgspec.DecodeError, AttributeError):
                        kind = None
                    if kind == "start" and not talking:
                        await robot.begin_talking()
                        talking = True
                        await socket.send_text('{"type": "listening"}')
                    elif kind == "end" and talking:
                        if buf.size:
                            robot.publish_chunk(buf)
                            buf = np.zeros(0, np.float32)
                        robot.end_audio()
                        robot.end_talking()
                        talking = False
                        await socket.send_text('{"type": "ended"}')
                elif raw and talking and len(raw) % 4 == 0 and len(raw) <= 1 << 20:
                    pcm = np.nan_to_num(np.frombuffer(raw, "<f4").astype(np.float32), nan=0.0, posinf=0.0, neginf=0.0)
                    buf = np.concatenate([buf, pcm])
                    while buf.size >= 512:
                        robot.publish_chunk(buf[:512])
                        buf = buf[512:]
        except (WebSocketDisconnect, RuntimeError, OSError):
            pass
        finally:
            if talking:
                robot.end_audio()
                robot.end_talking()

    # ---- pages ---------------------------------------------------------------------------------------------------
    @get("/", include_in_schema=False, media_type="text/html")
    async def console() -> Response[bytes]:
        return Response((STATIC / "index.html").read_bytes(), media_type="text/html")

    @get("/openapi.json", include_in_schema=False)
    async def openapi(request: Request[Any, Any, Any]) -> Response[Any]:
        return Response(request.app.openapi_schema.to_schema())

    @get("/docs", include_in_schema=False, media_type="text/html")
    async def docs(request: Request[Any, Any, Any]) -> Response[str]:
        from vta_runtime.web.docs import docs_page

        return Response(docs_page(request.app.openapi_schema.to_schema()), media_type="text/html")

    middleware: list[Any] = []
    if opts.token:
        middleware.append(token_middleware(opts.token))
    if opts.rate_limit:
        from litestar.middleware.rate_limit import RateLimitConfig

        def who(request: Request[Any, Any, Any]) -> str:
            tok = _token_of(request.scope)
            return "token:" + tok if tok else "addr:" + (request.client.host if request.client else "?")

        middleware.append(RateLimitConfig(rate_limit=("second", opts.rate_limit), exclude=[STOP_PATH, "/static"],
                                          identifier_for_request=who).middleware)

    app = Litestar(
        route_handlers=[asr_transcribe, nlp_extract_intent, vla_process_voice_command, robot_execute, robot_status,
                        robot_stop, get_execution, history, home_map, reply_audio, openai_transcriptions, events, mic,
                        console, openapi, docs, create_static_files_router(path="/static", directories=[STATIC],
                                                                           include_in_schema=False)],
        exception_handlers=exception_handlers(), middleware=middleware,
        openapi_config=OpenAPIConfig(title="vta_runtime HTTP API", version="1",
                                     description="The robot on the web: hear, understand, execute, stop. "
                                                 "Errors: {error, message, code}; see /docs for the table.",
                                     path="/schema", render_plugins=[], enabled_endpoints={"openapi.json"}),
        request_max_body_size=24 * 1024 * 1024, debug=False, on_shutdown=[hub.close])
    app.state.hub = hub
    return app
