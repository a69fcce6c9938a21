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
    level = logging.WARNING - 10 * verbose
    logging.basicConfig(level=level, format="%(asctime)s %(levelname)s %(name)s: %(message)s", stream=sys.stderr)


def _config(path: str | None) -> dict[str, Any]:
    from vta_runtime.actor import read_toml

    return read_toml(path) if path else {}


# ---- vta run ---------------------------------------------------------------------------------------
async def _run(args: argparse.Namespace) -> int:
    from vta_runtime.bus import Bus, BusConfig
    from vta_runtime.runtime import (EMBEDDED_ORDER, DriveOptions, build_actor, drive, install_signal_handlers,
                                     start_all, stop_all)
    from vta_runtime.session import SessionObserver

    config = _config(args.config)
    audio_files = list(args.audio or [])
    if not audio_files and not args.text and not args.mic:
        audio_files = [str(DEMO_DIR / f) for f in DEMO_FILES]
        print(f"no --audio/--text given: playing the bundled demo ({', '.join(DEMO_FILES)})")
    for f in audio_files:
        if not Path(f).is_file():
            print(f"error: audio file not found: {f}", file=sys.stderr)
            return 2
    use_audio = bool(audio_files) or args.mic
    names = [n for n in EMBEDDED_ORDER if use_audio or n not in ("asr", "vad", "mic")]
    if args.no_record:
        names.remove("recorder")
    ros2: dict[str, Any] = {}
    if args.ros2 is not None or args.ros2_mirror:
        # as the body, the ROS 2 robot takes the simulation's place; mirrored, the simulation stays
        body = not args.ros2_mirror
        names.insert(names.index("humanoid") + 1, "ros2")
        if body:
            names.remove("humanoid")
        ros2 = {"ros2": {"body": body, "mapping": args.ros2_mapping, "connect": [args.ros2] if args.ros2 else None}}
        if body:
            ros2["controller"] = {"watch": ["ros2", "intent", "recovery"]}
    overrides: dict[str, dict[str, Any]] = {
        "humanoid": {"fast": args.fast or None},
        "mic": {"source": "mic" if args.mic else "none", "realtime": not args.fast, "device": args.device},
        "intent": {"domain": args.domain},
        "asr": {"model": args.model, "domain": args.domain},
        "recorder": {"path": args.record, "viewer": args.viewer or None, "serve_web": args.serve_web or None},
        **ros2,
    }
    robot = args.robot or config.get("robot", "robot1")
    bus = Bus.open(BusConfig(robot=robot, mode="embedded"))
    stop = asyncio.Event()
    install_signal_handlers(stop)
    obs = SessionObserver(bus)
    obs.start()
    capture = None
    if args.capture:
        from vta_runtime.replay import Capture

        capture = Capture(bus, args.capture)  # every message, for `vta replay`
    actors = []
    try:
        for n in names:
            actors.append(build_actor(n, bus, config, overrides.get(n)))
        await start_all(actors)
    except Exception as exc:
        print(f"error: could not start actor {n!r}: {exc}", file=sys.stderr)
        await stop_all(actors)
        bus.close()
        return 2
    mains = [asyncio.get_running_loop().create_task(a.main(), name=f"main:{a.name}") for a in actors]
    by_name = {a.name: a for a in actors}
    ok = True
    bad_input = False
    try:
        opts = DriveOptions(texts=list(args.text or []), audio=False, interrupt_after_s=args.interrupt_after,
                            settle_timeout_s=args.timeout)
        ok = await drive(bus, obs, opts, stop)
        mic = by_name.get("mic")
        if mic is not None and audio_files:
            for f in audio_files:
                if stop.is_set():
                    break
                if not await mic.play(f):
                    bad_input = True
                await obs.wait_all_settled(args.timeout)
            mic.end_of_stream()
            ok = await drive(bus, obs, DriveOptions(audio=True, settle_timeout_s=args.timeout), stop) and ok
        elif args.mic:
            print("listening on the microphone; Ctrl-C to stop")
            await stop.wait()
    finally:
        report = obs.report()
        rec = by_name.get("recorder")
        if rec is not None:
            report["recording"] = rec.path
        obs.close()
        await stop_all(actors)
        for t in mains:
            t.cancel()
        if capture is not None:
            capture.close()
        bus.close()
    obs.print_summary(sys.stdout)
    if rec is not None:
        print(f"recording: {rec.path}  (open it with: rerun {rec.path})")
    if capture is not None:
        print(f"messages: {capture.path} ({capture.count}; replay with: vta replay {capture.path})")
    if args.report:
        Path(args.report).parent.mkdir(parents=True, exist_ok=True)
        Path(args.report).write_text(json.dumps(report, indent=2))
        print(f"report: {args.report}")
    if bad_input:
        print("error: some audio could not be read (see above); nothing was done with it", file=sys.stderr)
        return 2
    return 0 if ok else 1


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
                     user=auth.get("user"), password=auth.get("password"))


async def _actor(args: argparse.Namespace) -> int:
    from vta_runtime.bus import Bus
    from vta_runtime.runtime import build_actor, install_signal_handlers

    config = _config(args.config)
    bus = Bus.open(_bus_config(args, config))
    stop = asyncio.Event()
    install_signal_handlers(stop)
    overrides = json.loads(args.set) if args.set else {}
    actor = build_actor(args.name, bus, config, overrides)
    try:
        await actor.start()
    except Exception as exc:
        print(f"error: actor {args.name} failed to start: {exc}", file=sys.stderr)
        bus.close()
        return 2
    print(f"actor {args.name} running on robot {bus.robot}", flush=True)
    main = asyncio.get_running_loop().create_task(actor.main())
    stopper = asyncio.get_running_loop().create_task(stop.wait())
    await asyncio.wait({main, stopper}, return_when=asyncio.FIRST_COMPLETED)
    failed = main.done() and not main.cancelled() and main.result() is False
    if failed:
        print(f"error: actor {args.name} failed; exiting so that a supervisor restarts it", file=sys.stderr)
    elif not stop.is_set():
        await stop.wait()
    await actor.shutdown()
    main.cancel()
    stopper.cancel()
    bus.close()
    return 1 if failed else 0


def _router(args: argparse.Namespace) -> int:
    import zenoh

    from vta_runtime.router import run_router

    zenoh.try_init_log_from_env()  # RUST_LOG shows zenoh's own log (e.g. access-control denials)
    return run_router(args.config, args.listen)


async def _send(args: argparse.Namespace) -> int:
    from vta_runtime.bus import Bus
    from vta_runtime.runtime import DriveOptions, drive, install_signal_handlers
    from vta_runtime.session import SessionObserver

    config = _config(args.config)
    bus = Bus.open(_bus_config(args, config))
    stop = asyncio.Event()
    install_signal_handlers(stop)
    obs = SessionObserver(bus)
    obs.start()
    try:
        ok = await drive(bus, obs, DriveOptions(texts=list(args.text), interrupt_after_s=args.interrupt_after,
                                                settle_timeout_s=args.timeout), stop)
    finally:
        obs.close()
    report = obs.report()
    bus.close()
    obs.print_summary(sys.stdout)
    if args.report:
        Path(args.report).write_text(json.dumps(report, indent=2))
    return 0 if ok else 1


def _up(args: argparse.Namespace) -> int:
    from vta_runtime.supervisor import Supervisor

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


# ---- understanding -------------------------------------------------------------------------------
def _parse(args: argparse.Namespace) -> int:
    from vta_runtime.understanding import Parser, load_domain

    parser = Parser(load_domain(args.domain))
    res = parser.parse(args.text).to_json()
    if args.json:
        print(json.dumps(res))
    else:
        print(f"{res['outcome']}: {res['intent']} {res['slots']}  plan={res['plan']}  "
              f"confidence={res['confidence']:.2f}\n  reply: {res['reply']}")
    return 0


def _eval_text(args: argparse.Namespace) -> int:
    from vta_runtime.understanding import eval_text

    report = eval_text(args.domain, args.cases)
    out = json.dumps(report, indent=2)
    if args.out:
        Path(args.out).mkdir(parents=True, exist_ok=True)
        (Path(args.out) / "eval_text.json").write_text(out)
    summary = {k: v for k, v in report.items() if not isinstance(v, (list, dict))}
    print(json.dumps(summary, indent=2))
    return 0


def _eval_audio(args: argparse.Namespace) -> int:
    from vta_runtime.evaluation import run_eval

    return run_eval(domain=args.domain, audio_dir=args.audio_dir, labels=args.labels, noise=args.noise,
                    snrs=args.snr, seed=args.seed, out=args.out, model=args.model, limit=args.limit)


def _import_rhino(args: argparse.Namespace) -> int:
    from vta_runtime.understanding import import_rhino

    import_rhino(args.src, args.output)
    print(f"wrote {args.output}")
    return 0


def _deploy_init(args: argparse.Namespace) -> int:
    from vta_runtime.security import init_deployment

    actors = args.actors.split(",") if args.actors else None
    for p in init_deployment(Path(args.dir), actors=actors, host=args.host):
        print(f"wrote {p}")
    return 0


def _history(args: argparse.Namespace) -> int:
    from vta_runtime.history import print_history

    return print_history(args.dir, args.n, rejected=args.rejected)


def _record(args: argparse.Namespace) -> int:
    from vta_runtime.replay import record

    config = _config(args.config)
    return asyncio.run(record(_bus_config(args, config), args.file, duration=args.duration))


def _replay(args: argparse.Namespace) -> int:
    from vta_runtime.replay import replay

    config = _config(args.config)
    return asyncio.run(replay(_bus_config(args, config), args.file, speed=args.speed, from_stage=args.from_stage))


def _add_net(p: argparse.ArgumentParser) -> None:
    p.add_argument("--connect", action="append", help="zenoh endpoint of a router, e.g. tcp/127.0.0.1:7447")
    p.add_argument("--robot", help="robot id (default robot1)")
    p.add_argument("--config", help="TOML settings file")
    p.add_argument("--zenoh-config", help="a zenoh JSON5 config file (TLS, auth)")


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="vta", description="voice-to-action runtime for humanoid robots")
    ap.add_argument("-v", "--verbose", action="count", default=0)
    sub = ap.add_subparsers(dest="cmd", required=True)

    p = sub.add_parser("run", help="run every actor in one process (embedded: no router, no network)")
    p.add_argument("--audio", action="append", help="audio file to play as the microphone (repeatable)")
    p.add_argument("--text", action="append", help="a typed command that skips the ASR (repeatable, in order)")
    p.add_argument("--mic", action="store_true", help="listen on the live microphone (needs libportaudio2)")
    p.add_argument("--device", help="microphone device")
    p.add_argument("--fast", action="store_true", help="simulate and play files as fast as possible")
    p.add_argument("--report", help="write the run's report as JSON here")
    p.add_argument("--record", help="Rerun recording path (default out/recordings/vta-<time>.rrd)")
    p.add_argument("--no-record", action="store_true", help="write no Rerun recording")
    p.add_argument("--capture", metavar="FILE", help="also record every message to FILE for `vta replay`")
    p.add_argument("--viewer", action="store_true", help="spawn the Rerun viewer")
    p.add_argument("--serve-web", action="store_true", help="serve the Rerun web viewer")
    p.add_argument("--domain", help="domain name or YAML file (default home_robot)")
    p.add_argument("--model", help="ASR model: tiny.en (default), base, or a CTranslate2 folder")
    p.add_argument("--config", help="TOML settings file")
    p.add_argument("--robot", help="robot id (default robot1)")
    p.add_argument("--interrupt-after", type=float, metavar="SIM_S",
                   help="send each next --text this many sim seconds after the previous one's first command "
                        "(instead of after it finished): e.g. a stop during navigation")
    p.add_argument("--timeout", type=float, default=240.0, help="seconds to wait for one utterance to settle")
    p.add_argument("--ros2", nargs="?", const="", metavar="ENDPOINT",
                   help="a ROS 2 robot (rmw_zenoh) is the body instead of the simulation; ENDPOINT: its zenoh "
                        "router (default: the mapping's, tcp/127.0.0.1:7447)")
    p.add_argument("--ros2-mirror", action="store_true",
                   help="keep the simulation as the body and mirror transcripts, intents and the stop to ROS 2")
    p.add_argument("--ros2-mapping", metavar="TOML", help="the ROS 2 mapping file (default: a stock Nav2 robot)")
    p.set_defaults(func=lambda a: asyncio.run(_run(a)))

    p = sub.add_parser("actor", help="run one actor, connected to a router")
    p.add_argument("name")
    p.add_argument("--set", help="JSON object of settings overrides")
    _add_net(p)
    p.set_defaults(func=lambda a: asyncio.run(_actor(a)))

    p = sub.add_parser("router", help="run eclipse-zenoh's router (router mode) on deploy/zenoh-router.json5")
    p.add_argument("--config", default=None, help="zenoh JSON5 config (default deploy/zenoh-router.json5)")
    p.add_argument("--listen", action="append", help="endpoint to listen on (overrides the config)")
    p.set_defaults(func=_router)

    p = sub.add_parser("up", help="start the router and one process per actor from a deployment file")
    p.add_argument("file", help="deployment TOML, e.g. deploy/local.toml")
    p.add_argument("--text", action="append", help="send these commands once all actors are up, then stop")
    p.add_argument("--report", help="with --text: write the report here")
    p.add_argument("--fast", action="store_true")
    p.add_argument("--timeout", type=float, default=240.0)
    p.set_defaults(func=_up)

    p = sub.add_parser("send", help="send typed commands to a running robot and report what happened")
    p.add_argument("--text", action="append", required=True)
    p.add_argument("--report")
    p.add_argument("--interrupt-after", type=float)
    p.add_argument("--timeout", type=float, default=240.0)
    _add_net(p)
    p.set_defaults(func=lambda a: asyncio.run(_send(a)))

    p = sub.add_parser("schemas", help="export (or check) the messages' JSON Schema in schemas/")
    p.add_argument("--write", action="store_true")
    p.add_argument("--dir", default="schemas")
    p.set_defaults(func=_schemas)

    p = sub.add_parser("parse", help="parse one command")
    p.add_argument("text")
    p.add_argument("--domain", default="home_robot")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=_parse)

    p = sub.add_parser("eval-text", help="score the parser on labelled text cases")
    p.add_argument("--domain", default="home_robot")
    p.add_argument("--cases", required=True)
    p.add_argument("--out")
    p.set_defaults(func=_eval_text)

    p = sub.add_parser("eval", help="score file -> VAD -> ASR -> parse on labelled audio")
    p.add_argument("--domain", default="home_robot")
    p.add_argument("--audio-dir", required=True)
    p.add_argument("--labels", required=True)
    p.add_argument("--noise")
    p.add_argument("--snr", default="", help="comma-separated SNRs in dB, e.g. 6,9,12")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", default="out/eval")
    p.add_argument("--model", default="tiny.en")
    p.add_argument("--limit", type=int)
    p.set_defaults(func=_eval_audio)

    p = sub.add_parser("domain", help="domain tools")
    dsub = p.add_subparsers(dest="domain_cmd", required=True)
    q = dsub.add_parser("import-rhino", help="convert a Picovoice Rhino context YAML")
    q.add_argument("src")
    q.add_argument("-o", "--output", required=True)
    q.set_defaults(func=_import_rhino)

    p = sub.add_parser("deploy", help="deployment tools")
    dsub = p.add_subparsers(dest="deploy_cmd", required=True)
    q = dsub.add_parser("init", help="generate a local CA, certificates, credentials and ACL for a secure deployment")
    q.add_argument("dir")
    q.add_argument("--actors", help="comma-separated actor names (default: all)")
    q.add_argument("--host", default="127.0.0.1", help="the router's host name or address for its certificate")
    q.set_defaults(func=_deploy_init)

    p = sub.add_parser("history", help="print the latest utterances from the history log")
    p.add_argument("-n", type=int, default=10)
    p.add_argument("--dir", default="out/history")
    p.add_argument("--rejected", action="store_true", help="show the rejected/not-understood log")
    p.set_defaults(func=_history)

    p = sub.add_parser("record", help="record every message of a robot to a file")
    p.add_argument("file")
    p.add_argument("--duration", type=float)
    _add_net(p)
    p.set_defaults(func=_record)

    p = sub.add_parser("replay", help="republish a recorded session")
    p.add_argument("file")
    p.add_argument("--speed", type=float, default=1.0)
    p.add_argument("--from-stage", default="mic", help="replay from this stage on: mic, vad, asr, intent")
    _add_net(p)
    p.set_defaults(func=_replay)
    return ap


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    _setup_logging(args.verbose)
    try:
        rc = args.func(args)
    except KeyboardInterrupt:
        rc = 130
    except Exception as exc:
        from vta_runtime.errors import is_user_error

        if not is_user_error(exc) or args.verbose:
            raise
        print(f"error: {exc}", file=sys.stderr)
        rc = 2
    return int(rc or 0)


if __name__ == "__main__":
    sys.exit(main())
