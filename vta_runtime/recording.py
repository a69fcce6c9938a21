"""The Rerun side of a recording, as a library: where a recording file goes (never over an earlier one), the
shapes of the MuJoCo geoms, the audio assets and waveforms, the layout a recording opens with, and the viewer
binary. The recorder actor (`actors/recorder.py`) logs through these."""
from __future__ import annotations

import contextlib
import io
import os
import shutil
import sys
import time
import wave
from pathlib import Path
from typing import Any

import numpy as np

from vta_runtime import messages as m


#: rerun's native library allocates with mimalloc, which reads these as the library loads: freed memory goes back to the
#: OS at once (purge delay 0; mimalloc's default waits 10 ms) and its arenas are committed as they are used, not up
#: front. Measured with benchmarks/latency.py --only memory (2026-12-25, 2 runs each, one exclusive hold, load 1.3-1.6):
#: peak RSS of `vta run --fast` with the recording 310-311 MB before, 301-303 MB with these (--no-record: unchanged).
RERUN_ALLOCATOR_ENV = {"MIMALLOC_PURGE_DELAY": "0", "MIMALLOC_ARENA_EAGER_COMMIT": "0"}


@contextlib.contextmanager
def rerun_allocator():
    """Import rerun within this block: its allocator gets RERUN_ALLOCATOR_ENV (where the user has not set them), and
    the environment is as it was afterwards (the processes this one starts later, a viewer among them, get mimalloc's
    own defaults). Nothing changes when rerun is already loaded (its allocator read its settings then)."""
    added = []
    if "rerun_bindings" not in sys.modules:
        added = [name for name in RERUN_ALLOCATOR_ENV if name not in os.environ]
    for name in added:
        os.environ[name] = RERUN_ALLOCATOR_ENV[name]
    try:
        yield
    finally:
        for name in added:
            os.environ.pop(name, None)


def default_recording_path() -> str:
    """out/recordings/vta-<local time>.rrd"""
    return f"out/recordings/vta-{time.strftime('%Y%m%d-%H%M%S')}.rrd"


def claim_recording_path(path: str | Path) -> str:
    """A file no earlier start wrote: ``path`` itself when it is new, else ``<stem>-<n><suffix>`` for the
    first free n. Created exclusively (O_EXCL), so a restart never truncates a recording, not even one
    that a crash left torn, and two recorders never share a file."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    for n in range(0, 100_000):
        candidate = p if n == 0 else p.with_name(f"{p.stem}-{n}{p.suffix}")
        try:
            os.close(os.open(candidate, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644))
        except FileExistsError:
            continue
        return str(candidate)
    raise OSError(f"no free recording file name next to {p}")


def wav_bytes(pcm: np.ndarray, rate: int) -> bytes:
    """16-bit mono WAV of float samples (what Rerun's audio asset plays)."""
    buf = io.BytesIO()
    with wave.open(buf, "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(max(1, int(rate)))
        w.writeframes((np.clip(np.nan_to_num(pcm), -1, 1) * 32767).astype("<i2").tobytes())
    return buf.getvalue()


def envelope(pcm: np.ndarray, rate: int, points_per_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(t_offsets, minima, maxima) of `pcm` in windows of rate/points_per_s samples."""
    win = max(1, int(rate / max(points_per_s, 1.0)))
    n = len(pcm) // win
    if n == 0:
        return np.zeros(0), np.zeros(0), np.zeros(0)
    x = np.nan_to_num(pcm[:n * win]).reshape(n, win)
    return np.arange(n) * win / rate, x.min(axis=1), x.max(axis=1)


def rgba8(rgba: list[float]) -> list[int]:
    """MuJoCo float rgba (0..1) -> 8-bit rgba."""
    v = (list(rgba) + [0.7, 0.7, 0.7, 1.0][len(rgba):])[:4]
    return [int(round(min(max(c, 0.0), 1.0) * 255)) for c in v]


def geom_archetype(rr: Any, g: m.Geom) -> Any | None:
    """The Rerun shape of one MuJoCo geom in its own frame, or None (invisible, mesh, bad size)."""
    size = [float(s) for s in g.size] + [0.0] * 3
    color = [rgba8(g.rgba)]
    if len(g.rgba) >= 4 and g.rgba[3] <= 0.0:
        return None  # invisible collision geoms
    solid = rr.components.FillMode.Solid
    match g.type:
        case "box":
            return rr.Boxes3D(half_sizes=[size[:3]], colors=color, fill_mode=solid)
        case "plane":
            # MuJoCo's plane size 0 means infinite; draw a finite floor slab instead
            sx, sy = size[0] or 10.0, size[1] or 10.0
            return rr.Boxes3D(half_sizes=[[sx, sy, 0.002]], centers=[[0, 0, -0.002]], colors=color, fill_mode=solid)
        case "sphere":
            return rr.Ellipsoids3D(half_sizes=[[size[0]] * 3], colors=color, fill_mode=solid)
        case "ellipsoid":
            return rr.Ellipsoids3D(half_sizes=[size[:3]], colors=color, fill_mode=solid)
        case "capsule":
            # MuJoCo: centred on the origin along z, size = (radius, half length); Rerun: starts at the origin
            return rr.Capsules3D(lengths=[2 * size[1]], radii=[size[0]], translations=[[0, 0, -size[1]]],
                                 colors=color)
        case "cylinder":
            return rr.Cylinders3D(lengths=[2 * size[1]], radii=[size[0]], colors=color, fill_mode=solid)
    return None


def default_blueprint() -> Any:
    """The layout a recording opens with: the 3D scene, the audio, what was heard/understood/done, latencies."""
    import rerun.blueprint as rrb

    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                rrb.Spatial3DView(name="scene", origin="world",
                                  eye_controls=rrb.EyeControls3D(position=(5.0, -2.5, 9.0), look_target=(5.0, 4.0, 0.0),
                                                                 eye_up=(0, 0, 1))),
                rrb.TimeSeriesView(name="audio and VAD", origin="audio",
                                   contents=["audio/level", "audio/vad", "audio/utterances/**"]),
                row_shares=[3, 1]),
            rrb.Vertical(
                rrb.TextLogView(name="heard, understood, done",
                                contents=["operator/**", "asr/transcript", "intent/parse", "dialog/**",
                                          "actions/**", "safety/**", "robot/held"]),
                rrb.TimeSeriesView(name="latency (ms)", origin="latency"),
                rrb.TimeSeriesView(name="robot speed (m/s)", origin="robot"),
                row_shares=[3, 1, 1]),
            column_shares=[3, 2]),
        rrb.BlueprintPanel(state="collapsed"),
        rrb.SelectionPanel(state="collapsed"),
        rrb.TimePanel(timeline="wall", state="collapsed", play_state="following"),
    )


def viewer_executable() -> str | None:
    """The `rerun` viewer binary: on PATH, or next to this Python (an unactivated venv)."""
    found = shutil.which("rerun")
    if found:
        return found
    beside = Path(sys.executable).parent / "rerun"
    return str(beside) if beside.is_file() and os.access(beside, os.X_OK) else None
