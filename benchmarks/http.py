"""HTTP benchmark: a real `vta serve` (the embedded robot, real time) on a loopback port, driven with httpx.

Run: .venv/bin/python benchmarks/http.py [--n 300] [--asr-n 15] [--clients 50] [--seconds 60] [--json OUT.json]
Targets (issue 17):
  * POST /api/v1/nlp/extract-intent p50 <= 5 ms, measured at the client over loopback (so it includes the
    server's HTTP handling; `processing_time` in the answer is the parse alone);
  * POST /api/v1/asr/transcribe on a 2 s command within 30 ms of the in-process transcription
    (Robot.transcribe on the same bytes with the same model, beam, bias and word timestamps), median of
    interleaved runs;
  * 50 concurrent clients for a minute: no error and no lost request (every request sent was answered 2xx).
"""
from __future__ import annotations

import sys
from pathlib import Path

# run as a script, this file's folder comes first on sys.path, and this file would hide the standard library's
# `http` package from httpx: take the folder out (nothing else of benchmarks/ is imported here)
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != Path(__file__).resolve().parent]

import argparse
import asyncio
import base64
import json
import random
import socket
import statistics
import subprocess
import tempfile
import time

import httpx

from vta_runtime.evaluation import percentile

ROOT = Path(__file__).resolve().parents[1]
COMMAND = ROOT / "vta_runtime" / "assets" / "commands" / "go_to_the_kitchen.wav"  # 1.92 s
TEXTS = ["go to the kitchen", "bring me the blue book", "turn left 90 degrees", "pick up the red cup",
         "um could you head over to the kitchin", "what is the weather like", "move forward two meters",
         "put the cup on the kitchen table"]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start_server(tmp: Path) -> tuple[subprocess.Popen, str]:
    port = free_port()
    # real time, as a robot runs (--fast steps the simulation flat out on the server's loop while anything moves)
    proc = subprocess.Popen([sys.executable, "-m", "vta_runtime.cli", "serve", "--port", str(port),
                             "--history-dir", str(tmp / "history")], cwd=tmp, stdout=subprocess.DEVNULL,
                            stderr=open(tmp / "serve.log", "w"))
    url = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + 240
    while time.monotonic() < deadline:
        try:
            if httpx.get(url + "/api/v1/robot/status", timeout=1).json()["connected"]:
                return proc, url
        except (httpx.HTTPError, ValueError, KeyError):
            pass
        if proc.poll() is not None:
            raise SystemExit(f"vta serve exited: {(tmp / 'serve.log').read_text()[-2000:]}")
        time.sleep(0.3)
    raise SystemExit("vta serve did not start")


def bench_extract(url: str, n: int) -> dict:
    rtt, server = [], []
    with httpx.Client(base_url=url) as c:
        for i in range(n + 20):
            body = {"text": TEXTS[i % len(TEXTS)]}
            t0 = time.perf_counter()
            r = c.post("/api/v1/nlp/extract-intent", json=body)
            dt = (time.perf_counter() - t0) * 1000.0
            assert r.status_code == 200, r.text
            if i >= 20:  # warm-up
                rtt.append(dt)
                server.append(r.json()["processing_time"] * 1000.0)
    return {"n": n, "round_trip_p50_ms": round(percentile(rtt, 50), 2), "round_trip_p95_ms": round(percentile(rtt, 95), 2),
            "parse_p50_ms": round(percentile(server, 50), 2), "parse_p95_ms": round(percentile(server, 95), 2)}


def bench_transcribe(url: str, n: int) -> dict:
    from vta_runtime import SyncRobot

    raw = COMMAND.read_bytes()
    body = {"audio_data": base64.b64encode(raw).decode(), "format": "wav"}
    # the in-process door: the same Robot.transcribe the server uses, on its own model with the same settings
    # and a world-biased prompt (a body in this process publishes the same home's names)
    http_ms, local_ms, wire_ms, texts = [], [], [], set()
    with SyncRobot(actors=["humanoid"]) as robot, httpx.Client(base_url=url, timeout=60) as c:
        robot.transcribe(raw)  # load the model
        c.post("/api/v1/asr/transcribe", json=body)
        for _ in range(n):
            t0 = time.perf_counter()
            res = robot.transcribe(raw, words=True)
            local_ms.append((time.perf_counter() - t0) * 1000.0)
            t0 = time.perf_counter()
            r = c.post("/api/v1/asr/transcribe", json=body)
            http_ms.append((time.perf_counter() - t0) * 1000.0)
            assert r.status_code == 200, r.text
            texts.add((res.text, r.json()["transcription"]))
            # what HTTP itself adds (base64, JSON, the socket): the round trip less the server's own decode + ASR
            wire_ms.append(http_ms[-1] - r.json()["processing_time"] * 1000.0)
    return {"n": n, "audio_s": 1.92, "http_p50_ms": round(statistics.median(http_ms), 1),
            "in_process_p50_ms": round(statistics.median(local_ms), 1),
            "overhead_p50_ms": round(statistics.median(http_ms) - statistics.median(local_ms), 1),
            "round_trip_minus_server_p50_ms": round(statistics.median(wire_ms), 1),
            "same_text": all(a.strip() == b.strip() for a, b in texts), "texts": sorted(texts)}


async def bench_load(url: str, clients: int, seconds: float) -> dict:
    sent = answered = errors = 0
    lat: list[float] = []
    problems: list[str] = []
    stop_at = time.monotonic() + seconds
    limits = httpx.Limits(max_connections=clients, max_keepalive_connections=clients)

    async def client(i: int, c: httpx.AsyncClient) -> None:
        nonlocal sent, answered, errors
        rnd = random.Random(i)
        while time.monotonic() < stop_at:
            k = rnd.random()
            if k < 0.6:
                req = c.post("/api/v1/nlp/extract-intent", json={"text": rnd.choice(TEXTS)})
            elif k < 0.8:
                req = c.get("/api/v1/robot/status")
            elif k < 0.9:
                req = c.get("/api/v1/history", params={"limit": 5})
            elif k < 0.98:
                req = c.get("/api/v1/map")
            else:
                req = c.post("/api/v1/robot/execute", json={"command": rnd.choice(["turn left", "turn right"])})
            sent += 1
            t0 = time.perf_counter()
            try:
                r = await req
            except httpx.HTTPError as exc:
                errors += 1
                problems.append(f"{type(exc).__name__}: {exc}")
                continue
            lat.append((time.perf_counter() - t0) * 1000.0)
            answered += 1
            if r.status_code != 200:
                errors += 1
                problems.append(f"{r.status_code}: {r.text[:200]}")

    async with httpx.AsyncClient(base_url=url, limits=limits, timeout=30) as c:
        t0 = time.monotonic()
        await asyncio.gather(*(client(i, c) for i in range(clients)))
        wall = time.monotonic() - t0
    return {"clients": clients, "seconds": round(wall, 1), "sent": sent, "answered": answered, "errors": errors,
            "lost": sent - answered, "rps": round(answered / wall, 1), "p50_ms": round(percentile(lat, 50), 1),
            "p95_ms": round(percentile(lat, 95), 1), "p99_ms": round(percentile(lat, 99), 1), "problems": problems[:5]}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=300, help="extract-intent requests (default 300)")
    ap.add_argument("--asr-n", type=int, default=15, help="interleaved transcription pairs (default 15)")
    ap.add_argument("--clients", type=int, default=50, help="concurrent clients (default 50)")
    ap.add_argument("--seconds", type=float, default=60.0, help="load duration (default 60 s)")
    ap.add_argument("--json", metavar="OUT", help="write the results as JSON")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="vta-http-bench-") as tmp:
        proc, url = start_server(Path(tmp))
        try:
            out = {"extract_intent": bench_extract(url, args.n), "transcribe": bench_transcribe(url, args.asr_n),
                   "load": asyncio.run(bench_load(url, args.clients, args.seconds))}
        finally:
            proc.terminate()
            proc.wait(15)
    print(json.dumps(out, indent=2))
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=2))
    e, t, ld = out["extract_intent"], out["transcribe"], out["load"]
    ok = e["round_trip_p50_ms"] <= 5.0 and t["overhead_p50_ms"] <= 30.0 and ld["errors"] == 0 and ld["lost"] == 0
    print(f"SUMMARY http: extract-intent p50 {e['round_trip_p50_ms']} ms round trip (parse {e['parse_p50_ms']} ms; "
          f"target <= 5) | transcribe 2 s: http {t['http_p50_ms']} ms vs in-process {t['in_process_p50_ms']} ms "
          f"({t['overhead_p50_ms']:+} ms; target <= +30; HTTP itself {t['round_trip_minus_server_p50_ms']} ms) | {ld['clients']} clients {ld['seconds']} s: {ld['answered']}"
          f"/{ld['sent']} answered, {ld['errors']} errors, {ld['lost']} lost, {ld['rps']} req/s, p95 {ld['p95_ms']} ms"
          f" | {'all targets met' if ok else 'TARGET MISSED'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
