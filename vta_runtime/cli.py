"""The `vta` command line. Only this module reads argv and the environment."""
from __future__ import annotations

import argparse
import asyncio
import json
import logging
import sys
from pathlib import Path
from typing import Any

PACKAGE_DIR = Path(__file__).resolve().parent
DEMO_DIR = PACKAGE_DIR / "assets" / "commands"
DEMO_FILES = ("go_to_the_kitchen.wav", "pick_up_the_red_cup.wav")
DEFAULT_ROUTER = "tcp/127.0.0.1:7447"


def _setup_logging(verbose: int) -> None:
    level = min(max(logging.WARNING - 10 * verbose, logging.DEBUG), logging.CRITICAL)
    logging.basicConfig(level=level, format="%(asctime)s %(levelname)s %(name)s: %(message)s", stream=sys.stderr)


def _report_to_stdout(args: argparse.Namespace) -> bool:
    return bool(getattr(args, "json", False)) or getattr(args, "report", None) == "-"


def _human(args: argparse.Namespace) -> Any:
    """Where the human-readable lines go: stderr when stdout carries the JSON report."""
    return sys.stderr if _report_to_stdout(args) else sys.stdout


def _write_report(args: argparse.Namespace, report: dict[str, Any]) -> None:
    """--json / --report -: the report on stdout; --report PATH: to that file."""
    if _report_to_stdout(args):
        sys.stdout.write(json.dumps(report, indent=2) + "\n")
        sys.stdout.flush()
    if args.report and args.report != "-":
        Path(args.report).parent.mkdir(parents=True, exist_ok=True)
        Path(args.report).write_text(json.dumps(report, indent=2))
        print(f"report: {args.report}", file=_human(args))


def _json_object(text: str, flag: str) -> dict[str, Any]:
    try:
        value = json.loads(text)
    except json.JSONDecodeError as exc:
        raise _settings_error(f"{flag}: not valid JSON: {exc.msg} at column {exc.colno}") from None
    if not isinstance(value, dict):
        raise _settings_error(f"{flag}: must be a JSON object, e.g. '{{\"model\": \"base\"}}'")
    return value


def _settings_error(text: str) -> Exception:
    from vta_runtime.errors import SettingsError

    return SettingsError(text)


def _config(path: str | None) -> dict[str, Any]:
    """The --config TOML, checked strictly (a misspelled key is an error naming the nearest valid one)."""
    from vta_runtime.actor import read_toml
    from vta_runtime.config import check_settings

    if not path:
        return {}
    config = read_toml(path)
    check_settings(config, path)
    return config


# ---- vta run ---------------------------------------------------------------------------------------
def _check_audio_files(files: list[str]) -> None:
    for f in files:
        p = Path(f)
        if p.is_dir():
            raise _settings_error(f"--audio {f} is a directory: give audio files (e.g. --audio {f}/*.wav)")
        if not p.is_file():
            raise FileNotFoundError(f"audio file not found: {f}")


async def _run(args: argparse.Namespace) -> int:
    from vta_runtime.run import Assembly, Script, run_embedded

    config = _config(args.config)
    out = _human(args)
    audio_files = list(args.audio or [])
    if not audio_files and not args.text and not args.mic:
        audio_files = [str(DEMO_DIR / f) for f in DEMO_FILES]
        print(f"no --audio/--text given: playing the bundled demo ({', '.join(DEMO_FILES)})", file=out)
    _check_audio_files(audio_files)
    if args.serve_web and args.no_record:
        raise _settings_error("--serve-web serves the recording: drop --no-record")
    assembly = Assembly(audio=bool(audio_files) or args.mic, mic=args.mic, device=args.device, fast=args.fast,
                        record=not args.no_record, record_path=args.record, viewer=args.viewer,
                        serve_web=args.serve_web, web_port=args.web_port, domain=args.domain, model=args.model,
                        ros2=args.ros2, ros2_mirror=args.ros2_mirror, ros2_mapping=args.ros2_mapping)
    rt = assembly.runtime(config, args.robot or config.get("robot", "robot1"))
    script = Script(texts=list(args.text or []), audio=audio_files, mic=args.mic,
                    interrupt_after_s=args.interrupt_after, timeout_s=args.timeout, progress=not args.fast, out=out)
    return await run_embedded(rt, script, lambda report: _write_report(args, report), capture=args.capture,
                              serve_web=args.serve_web, verbose=bool(args.verbose))


# ---- vta actor / router / up / send --------------------------------------------------------------
def _bus_config(args: argparse.Namespace, config: dict[str, Any]):
    from vta_runtime.bus import BusConfig

    robot = args.robot or config.get("robot", "robot1")
    connect = args.connect or config.get("connect") or []
    if isinstance(connect, str):
        connect = [connect]
    auth = config.get("auth", {})
    return BusConfig(robot=robot, mode="client" if connect else "embedded", connect=list(connect),
                     config_file=args.zenoh_config or config.get("zenoh_config"),
                     user=auth.get("user"), password=auth.get("password"),
                     connect_timeout_s=getattr(args, "timeout", None))


async def _actor(args: argparse.Namespace) -> int:
    from vta_runtime.runtime import run_actor

    config = _config(args.config)
    overrides = _json_object(args.set, "--set") if args.set else {}
    return await run_actor(args.name, _bus_config(args, config), config, overrides)


def _router(args: argparse.Namespace) -> int:
    import zenoh

    from vta_runtime.router import log_denials_only, run_router

    zenoh.try_init_log_from_env()  # RUST_LOG shows zenoh's own log (e.g. access-control denials)
    if not args.log_permits:
        log_denials_only()
    return run_router(args.config, args.listen)


async def _send(args: argparse.Namespace) -> int:
    from vta_runtime.run import Script, send

    config = _config(args.config)
    cfg = _bus_config(args, config)
    if not cfg.connect:
        raise _settings_error("vta send talks to a running robot: give --connect tcp/HOST:PORT "
                              "(or `connect` in --config)")
    if not args.text and not args.audio:
        raise _settings_error("give what to send: --text COMMAND or --audio FILE (repeatable)")
    for f in args.audio or []:
        if not Path(f).is_file():
            raise _settings_error(f"audio file not found: {f}")
    script = Script(texts=list(args.text or []), audio=list(args.audio or []),
                    interrupt_after_s=args.interrupt_after, timeout_s=args.timeout, out=_human(args))
    return await send(cfg, script, lambda report: _write_report(args, report))


def _up(args: argparse.Namespace) -> int:
    from vta_runtime.supervisor import Supervisor

    if bool(args.file) == bool(args.profile):
        from vta_runtime.errors import SettingsError

        raise SettingsError("give a deployment file or --profile NAME (one of them: local, secure, ros2, ros2-secure)")
    if args.profile:
        from vta_runtime.profiles import profile_path

        args.file = str(profile_path(args.profile))
    sup = Supervisor.from_file(args.file, fast=args.fast)
    return sup.run(texts=args.text, report=args.report, timeout=args.timeout, once=bool(args.text))


def _schemas(args: argparse.Namespace) -> int:
    from vta_runtime.schema_export import check_schemas, write_schemas

    if args.write:
        for p in write_schemas(Path(args.dir)):
            print(f"wrote {p}")
        return 0
    stale = check_schemas(Path(args.dir))
    if stale:
        print("stale or missing schema files (run `vta schemas --write`): " + ", ".join(stale), file=sys.stderr)
        return 1
    print("schemas up to date")
    return 0


def _serve(args: argparse.Namespace) -> int:
    from vta_runtime.robot import RobotOptions
    from vta_runtime.web import ServeOptions, serve

    config = _config(args.config)
    secure = None
    if args.secure:
        from vta_runtime.security import Deployment

        secure = Deployment.load(args.secure)
    token_file = args.token_file or (str(secure.http_token) if secure else None)
    token = Path(token_file).read_text().strip() if token_file else None
    connect = list(args.connect or []) or ([secure.endpoint] if secure else [])
    opts = ServeOptions(host=args.host, port=args.port, token=token or None,
                        rate_limit=args.rate_limit if args.rate_limit is not None else (20 if secure else None),
                        allow_plans=secure is None)
    robot = RobotOptions(fast=args.fast, hearing=not args.no_hearing, connect=connect,
                         zenoh_config=args.zenoh_config or (str(secure.client_config("gateway")) if secure else None),
                         robot=args.robot or config.get("robot", "robot1"), name="gateway", domain=args.domain,
                         model=args.model, record=args.record or "", history_dir=args.history_dir, speak=True,
                         config=config)
    return asyncio.run(serve(opts, robot))


# ---- understanding -------------------------------------------------------------------------------
def _world(spec: str):
    """The world a parse sees: "home" the shipped MuJoCo home (what `vta run` publishes), "none" the domain's
    defaults, else a saved WorldState (msgspec JSON)."""
    if spec == "none":
        return None
    if spec == "home":
        from vta_runtime.sim import HomeSim

        return HomeSim().world_state()
    import msgspec

    from vta_runtime import messages as m

    try:
        return msgspec.json.decode(Path(spec).read_bytes(), type=m.WorldState)
    except (OSError, msgspec.DecodeError, msgspec.ValidationError) as exc:
        raise SystemExit(f"error: --world {spec}: not a readable WorldState JSON ({exc})") from None


def _parse(args: argparse.Namespace) -> int:
    from vta_runtime.understanding import Parser, load_domain

    parser = Parser(load_domain(args.domain))
    parser.update_world(_world(args.world))
    if args.text == "-":
        # hassil's convention: one utterance per line in, one JSON object per line out, flushed as it goes
        for line in sys.stdin:
            text = line.strip()
            if text:
                print(json.dumps(parser.parse(text).to_json()), flush=True)
        return 0
    res = parser.parse(args.text).to_json()
    if args.json:
        print(json.dumps(res))
    else:
        print(f"{res['outcome']}: {res['intent']} {res['slots']}  plan={res['plan']}  "
              f"confidence={res['confidence']:.2f}\n  reply: {res['reply']}")
    return 0


def _eval_text(args: argparse.Namespace) -> int:
    from vta_runtime.evaluation import eval_text

    report = eval_text(args.domain, args.cases, world_state=_world(args.world))
    if args.out:
        Path(args.out).mkdir(parents=True, exist_ok=True)
        (Path(args.out) / "eval_text.json").write_text(json.dumps(report, indent=2))
    summary = {k: v for k, v in report.items() if not isinstance(v, (list, dict))}
    if args.json:
        print(json.dumps(summary, indent=2))
        return 0

    def pct(x: float | None) -> str:
        return "-" if x is None else f"{x:.1%}"

    print(f"accuracy {pct(summary.get('accuracy'))} ({summary.get('accepted')}/{summary.get('commands')} commands); "
          f"false acceptance {pct(summary.get('false_acceptance'))} "
          f"({summary.get('false_accepts')}/{summary.get('out_of_domain')} out of domain)")
    lat = report.get("latency_ms") or {}
    print(f"parse latency ms: p50 {lat.get('p50', 0):.1f}, p95 {lat.get('p95', 0):.1f}, max {lat.get('max', 0):.1f}")
    fails = report.get("failures", [])
    for f in fails[:20]:
        print(f"  FAIL {f['text']!r}: {f['why']}")
    if len(fails) > 20:
        print(f"  ... {len(fails) - 20} more failures" + (f" in {args.out}/eval_text.json" if args.out else ""))
    return 0


def _eval_audio(args: argparse.Namespace) -> int:
    from vta_runtime.evaluation import run_eval

    import contextlib

    kw = dict(domain=args.domain, audio_dir=args.audio_dir, labels=args.labels, noise=args.noise,
              snrs=args.snr, seed=args.seed, out=args.out, model=args.model, limit=args.limit)
    if not args.json:
        return run_eval(**kw)
    with contextlib.redirect_stdout(sys.stderr):  # the table is for people; stdout carries only the JSON
        rc = run_eval(**kw)
    if rc == 0:
        report = json.loads((Path(args.out) / "eval.json").read_text())
        print(json.dumps({k: v for k, v in report.items() if k not in ("results", "failures")}, indent=2))
    return rc


def _import_rhino(args: argparse.Namespace) -> int:
    from vta_runtime.understanding import import_rhino

    import_rhino(args.src, args.output)
    print(f"wrote {args.output}")
    return 0


def _deploy_file(args: argparse.Namespace) -> str:
    """--profile NAME or a deployment TOML: the file `vta up` (or a systemd unit) reads."""
    from vta_runtime.profiles import profile_path

    if args.file and args.profile:
        raise _settings_error("give a deployment file or --profile, not both")
    return args.file or str(profile_path(args.profile or "local"))


def _deploy_init(args: argparse.Namespace) -> int:
    if not args.dir and not args.systemd:
        raise _settings_error("give the folder for the secure profile's credentials (e.g. out/secure), "
                              "--systemd DIR for systemd units, or both")
    if args.dir:
        from vta_runtime.security import ALL_ACTORS, ROS2_BRIDGE, init_deployment

        actors = args.actors.split(",") if args.actors else list(ALL_ACTORS)
        if (args.ros2 or args.ros2_mapping) and ROS2_BRIDGE not in actors:
            actors.append(ROS2_BRIDGE)
        for p in init_deployment(Path(args.dir), actors=actors, host=args.host, ros2_mapping=args.ros2_mapping or ""):
            print(f"wrote {p}")
    if args.systemd:
        from vta_runtime.systemd import write_units

        paths = write_units(args.systemd, _deploy_file(args), python=args.python, workdir=args.workdir)
        for p in paths:
            print(f"wrote {p}")
        print(f"install: cp {args.systemd}/vta* /etc/systemd/system/ && systemctl daemon-reload && "
              "systemctl enable --now vta.target   (see deploy/README.md)")
    return 0


def _history(args: argparse.Namespace) -> int:
    from vta_runtime.history import print_history

    return print_history(args.dir, args.n, rejected=args.rejected, as_json=args.json)


def _record(args: argparse.Namespace) -> int:
    from vta_runtime.replay import record

    config = _config(args.config)
    return asyncio.run(record(_bus_config(args, config), args.file, duration=args.duration))


def _replay(args: argparse.Namespace) -> int:
    from vta_runtime.replay import replay

    config = _config(args.config)
    return asyncio.run(replay(_bus_config(args, config), args.file, speed=args.speed, from_stage=args.from_stage))


def _add_net(p: argparse.ArgumentParser, timeout_help: str | None = None) -> None:
    p.add_argument("--connect", action="append", metavar="ENDPOINT",
                   help="zenoh endpoint of a router, e.g. tcp/127.0.0.1:7447 (repeatable)")
    p.add_argument("--robot", help="robot id (default robot1)")
    p.add_argument("--config", metavar="TOML", help="TOML settings file")
    p.add_argument("--zenoh-config", metavar="JSON5", help="a zenoh JSON5 config file (TLS, auth)")
    if timeout_help:
        p.add_argument("--timeout", type=float, metavar="S", help=timeout_help)


def _add_parse_world(p: argparse.ArgumentParser) -> None:
    """--domain and --world: what a parse without a robot understands, and the world it sees."""
    p.add_argument("--domain", default="home_robot", help="domain name or YAML file (default home_robot)")
    p.add_argument("--world", default="home", metavar="home|none|FILE",
                   help="the world it sees: the shipped home (default, as `vta run`), none (the domain's defaults) or a "
                        "saved WorldState JSON")


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("vta-runtime")
    except PackageNotFoundError:  # run from a source tree that was never installed
        return "unknown"


def build_parser() -> argparse.ArgumentParser:
    # -v/-q work before and after the subcommand (`vta -v run` and `vta run -v`); the two counts add up
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("-v", "--verbose", action="count", default=0, dest="verbose_sub",
                        help="more log output (-vv: debug); also shows tracebacks of user errors")
    common.add_argument("-q", "--quiet", action="count", default=0, dest="quiet_sub",
                        help="less log output (errors only)")
    ap = argparse.ArgumentParser(prog="vta", description="voice-to-action runtime for humanoid robots")
    ap.add_argument("--version", action="version", version=f"vta {_version()}", help="print the version and exit")
    ap.add_argument("-v", "--verbose", action="count", default=0,
                    help="more log output (-vv: debug); also shows tracebacks of user errors")
    ap.add_argument("-q", "--quiet", action="count", default=0, help="less log output (errors only)")
    sub = ap.add_subparsers(dest="cmd", required=True, metavar="COMMAND")

    def command(name: str, help: str, **kw: Any) -> argparse.ArgumentParser:
        return sub.add_parser(name, help=help, description=help, parents=[common], **kw)

    report_help = "write the report as JSON to this file ('-': to stdout, the summary then goes to stderr)"
    json_help = "print the result as JSON on stdout (the human summary goes to stderr); same as --report -"

    p = command("run", "run every actor in one process (embedded: no router, no network)")
    p.add_argument("--audio", action="append", metavar="FILE", help="audio file to play as the microphone (repeatable)")
    p.add_argument("--text", action="append", help="a typed command that skips the ASR (repeatable, in order)")
    p.add_argument("--mic", action="store_true", help="listen on the live microphone (needs libportaudio2)")
    p.add_argument("--device", help="microphone device (a name or an index; default: the system default)")
    p.add_argument("--fast", action="store_true", help="simulate and play files as fast as possible")
    p.add_argument("--report", metavar="PATH", help=report_help)
    p.add_argument("--json", action="store_true", help=json_help)
    p.add_argument("--record", metavar="PATH", help="Rerun recording path (default out/recordings/vta-<time>.rrd)")
    p.add_argument("--no-record", action="store_true", help="write no Rerun recording")
    p.add_argument("--capture", metavar="FILE", help="also record every message to FILE for `vta replay`")
    p.add_argument("--viewer", action="store_true", help="spawn the Rerun viewer")
    p.add_argument("--serve-web", action="store_true",
                   help="serve the Rerun web viewer; it keeps serving after the run until Ctrl-C")
    p.add_argument("--web-port", type=int, metavar="PORT", help="HTTP port of the web viewer (default 9090)")
    p.add_argument("--domain", help="domain name or YAML file (default home_robot)")
    p.add_argument("--model", help="ASR model: tiny.en (default), base, or a CTranslate2 folder")
    p.add_argument("--config", metavar="TOML", help="TOML settings file")
    p.add_argument("--robot", help="robot id (default robot1)")
    p.add_argument("--interrupt-after", type=float, metavar="SIM_S",
                   help="send each next --text this many sim seconds after the previous one's first command "
                        "(instead of after it finished): e.g. a stop during navigation")
    p.add_argument("--timeout", type=float, default=240.0, metavar="S",
                   help="seconds to wait for one utterance to settle (default 240)")
    p.add_argument("--ros2", nargs="?", const="", metavar="ENDPOINT",
                   help="a ROS 2 robot (rmw_zenoh) is the body instead of the simulation; ENDPOINT: its zenoh "
                        "router (default: the mapping's, tcp/127.0.0.1:7447)")
    p.add_argument("--ros2-mirror", action="store_true",
                   help="keep the simulation as the body and mirror transcripts, intents and the stop to ROS 2")
    p.add_argument("--ros2-mapping", metavar="TOML", help="the ROS 2 mapping file (default: a stock Nav2 robot)")
    p.set_defaults(func=lambda a: asyncio.run(_run(a)), robot_process=True)

    p = command("actor", "run one actor, connected to a router")
    p.add_argument("name", help="the actor: mic, vad, asr, intent, recovery, controller, humanoid, recorder, gateway, ros2")
    p.add_argument("--set", metavar="JSON", help="JSON object of settings overrides, e.g. '{\"model\": \"base\"}'")
    _add_net(p, "seconds to wait for the router before giving up (rc 1; default: wait forever)")
    p.set_defaults(func=lambda a: asyncio.run(_actor(a)), robot_process=True)

    p = command("router", "run eclipse-zenoh's router (router mode) on the packaged zenoh-router.json5")
    p.add_argument("--config", default=None, metavar="JSON5",
                   help="zenoh JSON5 config (default: the packaged deploy/zenoh-router.json5)")
    p.add_argument("--listen", action="append", metavar="ENDPOINT",
                   help="endpoint to listen on, e.g. tcp/0.0.0.0:7447 (repeatable; overrides the config)")
    p.add_argument("--log-permits", action="store_true",
                   help="with access control traced in RUST_LOG: log every allowed operation too, not only the "
                        "denials (hundreds of lines a second)")
    p.set_defaults(func=_router)

    p = command("up", "start the router and one process per actor from a deployment file or profile")
    p.add_argument("file", nargs="?", help="deployment TOML, e.g. my-robot.toml (or use --profile)")
    p.add_argument("--profile", help="a packaged deployment: local (plain tcp), secure (TLS, auth, ACL), ros2 (a ROS 2 "
                   "robot as the body) or ros2-secure")
    p.add_argument("--text", action="append", help="send these commands once all actors are up, then stop")
    p.add_argument("--report", metavar="PATH", help="with --text: " + report_help)
    p.add_argument("--fast", action="store_true", help="run the simulation as fast as possible")
    p.add_argument("--timeout", type=float, default=240.0, metavar="S",
                   help="with --text: seconds to wait for one utterance to settle (default 240)")
    p.set_defaults(func=_up)

    p = command("send", "send typed or spoken commands to a running robot and report what happened")
    p.add_argument("--text", action="append", help="a command to send (repeatable, in order)")
    p.add_argument("--audio", action="append", metavar="FILE",
                   help="an audio file to stream in real time as the robot's microphone (repeatable, after the texts)")
    p.add_argument("--report", metavar="PATH", help=report_help)
    p.add_argument("--json", action="store_true", help=json_help)
    p.add_argument("--interrupt-after", type=float, metavar="SIM_S",
                   help="send each next --text this many sim seconds after the previous one's first command")
    _add_net(p, "seconds to wait for the router, and for each command to settle (default 240)")
    p.set_defaults(func=lambda a: asyncio.run(_send(a)), timeout=240.0)

    p = command("serve", "the HTTP API, the OpenAI-compatible transcription and the web console")
    p.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1; others need a token)")
    p.add_argument("--port", type=int, default=8080, help="port to listen on (default 8080; 0 picks a free one)")
    _add_net(p)
    p.add_argument("--secure", metavar="DIR", help="the secure profile made by `vta deploy init DIR`: join its "
                                                    "router as 'gateway', require its HTTP token, rate-limit")
    p.add_argument("--token-file", metavar="FILE", help="require this bearer token (the file's contents) on every "
                                                        "API request")
    p.add_argument("--rate-limit", type=int, metavar="N", help="requests per second per client (the stop is exempt)")
    p.add_argument("--fast", action="store_true", help="embedded: simulate as fast as possible")
    p.add_argument("--no-hearing", action="store_true", help="embedded: no VAD/ASR (text only, starts faster)")
    p.add_argument("--domain", help="domain name or YAML file (default home_robot)")
    p.add_argument("--model", help="ASR model (default tiny.en)")
    p.add_argument("--record", metavar="PATH", help="embedded: also write a Rerun recording here")
    p.add_argument("--history-dir", default="out/history", metavar="DIR",
                   help="embedded: the dialog history (default out/history)")
    p.set_defaults(func=_serve, robot_process=True)

    p = command("schemas", "export (or check) the JSON Schemas of the messages and the domain format")
    p.add_argument("--write", action="store_true", help="write the schema files (default: check they are current)")
    p.add_argument("--dir", default="schemas", help="the schema folder (default schemas)")
    p.set_defaults(func=_schemas)

    p = command("parse", "parse one command (or, with '-', one per line from stdin, one JSON per line out)")
    p.add_argument("text", help="the command text, or '-' to read one utterance per line from stdin")
    _add_parse_world(p)
    p.add_argument("--json", action="store_true", help="print the parse result as JSON (always so with '-')")
    p.set_defaults(func=_parse)

    p = command("eval-text", "score the parser on labelled text cases")
    _add_parse_world(p)
    p.add_argument("--cases", required=True, metavar="JSON",
                   help="labelled cases: {\"text\": {\"intent\", \"slots\"}} or [{\"text\", \"intent\", \"slots\"}]")
    p.add_argument("--out", metavar="DIR", help="also write the full report to DIR/eval_text.json")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=_eval_text)

    p = command("eval", "score file -> VAD -> ASR -> parse on labelled audio")
    p.add_argument("--domain", default="home_robot", help="domain name or YAML file (default home_robot)")
    p.add_argument("--audio-dir", required=True, metavar="DIR", help="folder of the audio files named in --labels")
    p.add_argument("--labels", required=True, metavar="JSON",
                   help="{\"FILE\": {\"intent\", \"slots\"}} (intent null: out of domain, must not act)")
    p.add_argument("--noise", metavar="FILE", help="a noise recording to mix in at each --snr")
    p.add_argument("--snr", default="", help="comma-separated SNRs in dB, e.g. 6,9,12 (needs --noise)")
    p.add_argument("--seed", type=int, default=0, help="seed of the noise offsets (default 0)")
    p.add_argument("--out", default="out/eval", metavar="DIR", help="where eval.json and eval.png go (default out/eval)")
    p.add_argument("--model", default="tiny.en", help="ASR model: tiny.en (default), base, or a CTranslate2 folder")
    p.add_argument("--limit", type=int, metavar="N", help="evaluate only the first N files")
    p.add_argument("--json", action="store_true", help="print the summary as JSON (the table goes to stderr)")
    p.set_defaults(func=_eval_audio, robot_process=True)

    p = command("domain", "domain tools")
    dsub = p.add_subparsers(dest="domain_cmd", required=True, metavar="TOOL")
    q = dsub.add_parser("import-rhino", help="convert a Picovoice Rhino context YAML", parents=[common])
    q.add_argument("src", help="the Rhino context YAML")
    q.add_argument("-o", "--output", required=True, help="the domain YAML to write")
    q.set_defaults(func=_import_rhino)

    p = command("deploy", "deployment tools")
    dsub = p.add_subparsers(dest="deploy_cmd", required=True, metavar="TOOL")
    q = dsub.add_parser("init", help="generate a local CA, certificates, credentials and ACL for a secure deployment",
                        parents=[common])
    q.add_argument("dir", nargs="?", help="where to write the secure profile's credentials (e.g. out/secure; "
                                          "nothing of it is meant to be committed)")
    q.add_argument("--actors", help="comma-separated actor names (default: all)")
    q.add_argument("--host", default="127.0.0.1", help="the router's host name or address for its certificate")
    q.add_argument("--ros2", action="store_true", help="add the ROS 2 bridge: its credential, the ROS 2 robot's "
                                                       "(ros2-robot) and the ROS 2 domain's rules (docs/ros2.md)")
    q.add_argument("--ros2-mapping", metavar="TOML", help="the bridge's mapping whose ROS 2 names the rules cover "
                                                          "(default: the default mapping; implies --ros2)")
    q.add_argument("--systemd", metavar="DIR", help="write systemd units here: the router and one per actor, "
                                                   "restarted on failure, never on exit code 2, plus vta.target")
    q.add_argument("--profile", help="with --systemd: the packaged deployment the units run (local, secure, "
                                     "ros2, ros2-secure; default local)")
    q.add_argument("--file", metavar="TOML", help="with --systemd: a deployment TOML instead of a profile")
    q.add_argument("--python", metavar="PATH", help="with --systemd: the Python with vta_runtime installed "
                                                    "(default: this one)")
    q.add_argument("--workdir", metavar="DIR", help="with --systemd: the units' working directory, where relative "
                                                    "paths (out/...) resolve (default: the current one)")
    q.set_defaults(func=_deploy_init)

    p = command("history", "print the latest utterances from the history log")
    p.add_argument("-n", type=int, default=10, metavar="N", help="how many utterances (default 10; 0: all)")
    p.add_argument("--dir", default="out/history", help="the history folder (default out/history)")
    p.add_argument("--rejected", action="store_true", help="show the rejected/not-understood log")
    p.add_argument("--json", action="store_true", help="one JSON object per utterance and line")
    p.set_defaults(func=_history)

    p = command("record", "record every message of a robot to a file")
    p.add_argument("file", help="the .vtarec file to write")
    p.add_argument("--duration", type=float, metavar="S", help="stop after S seconds (default: at Ctrl-C)")
    _add_net(p, "seconds to wait for the router before giving up (rc 1; default: wait forever)")
    p.set_defaults(func=_record)

    p = command("replay", "republish a recorded session (or, without --connect, replay it into fresh actors)")
    p.add_argument("file", help="a .vtarec file from `vta record` or `vta run --capture`")
    p.add_argument("--speed", type=float, default=1.0, help="pace: 2 = twice as fast, 0 = as fast as possible")
    p.add_argument("--from-stage", default="mic", help="replay from this stage on: mic, vad, asr, intent")
    _add_net(p, "seconds to wait for the router before giving up (rc 1; default: wait forever)")
    p.set_defaults(func=_replay, robot_process=True)
    return ap


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    args.verbose += args.verbose_sub
    args.quiet += args.quiet_sub
    _setup_logging(args.verbose - args.quiet)
    if getattr(args, "robot_process", False):  # before any thread: a robot's threads share a few malloc arenas
        from vta_runtime.hearing.memory import limit_malloc_arenas

        limit_malloc_arenas()
    try:
        rc = args.func(args)
    except KeyboardInterrupt:
        rc = 130
    except Exception as exc:
        from vta_runtime.errors import exit_code, is_user_error

        if not is_user_error(exc) or args.verbose:
            raise
        print(f"error: {exc}", file=sys.stderr)
        rc = exit_code(exc)
    if "vta_runtime.connection" in sys.modules:  # a router never reached: zenoh may still be opening
        sys.modules["vta_runtime.connection"].exit_now_if_abandoned(int(rc or 0))
    return int(rc or 0)


if __name__ == "__main__":
    sys.exit(main())
