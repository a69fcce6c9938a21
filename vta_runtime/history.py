"""The dialog history: every utterance's transcript, outcome, plan and result, one JSON line each.

Lines are flushed one by one (a crash loses nothing already written) and the file rotates at a
size limit. Rejected and not-understood utterances also go to `rejected.jsonl`: data to improve
the grammar. `vta history [-n N]` prints the latest.
"""
from __future__ import annotations

import json
import logging
import os
import sys
import time
from pathlib import Path
from typing import Any

import msgspec

MAIN = "history.jsonl"
REJECTED = "rejected.jsonl"

log = logging.getLogger("vta.history")


class JsonlLog:
    """An append-only JSONL file, flushed and fsync-free per line, rotated at `max_bytes`."""

    def __init__(self, path: Path, max_bytes: int = 5_000_000, keep: int = 5, max_line: int = 64_000) -> None:
        self.path = path
        self.max_bytes = max_bytes
        self.max_line = max_line
        self.keep = keep
        path.parent.mkdir(parents=True, exist_ok=True)
        close_torn_line(path)
        self._f = open(path, "a", encoding="utf-8")

    def write(self, record: dict[str, Any]) -> None:
        line = json.dumps(record, ensure_ascii=False, default=str)
        if len(line) > self.max_line:  # one absurd record must not push the real history out of rotation
            line = json.dumps({k: record.get(k) for k in ("time", "kind", "utterance_id", "plan_id", "status")
                               if k in record} | {"truncated": True, "bytes": len(line)})
        self._f.write(line + "\n")
        self._f.flush()
        if self._f.tell() >= self.max_bytes:
            self._rotate()

    def _rotate(self) -> None:
        self._f.close()
        for i in range(self.keep - 1, 0, -1):
            src = self.path.with_name(f"{self.path.name}.{i}")
            if src.exists():
                os.replace(src, self.path.with_name(f"{self.path.name}.{i + 1}"))
        os.replace(self.path, self.path.with_name(f"{self.path.name}.1"))
        self._f = open(self.path, "a", encoding="utf-8")

    def close(self) -> None:
        self._f.close()


def close_torn_line(path: Path) -> bool:
    """End a last line that a crash cut off mid-write, so that the next record starts a line of its own
    (glued onto the torn one it would be unreadable too). True when there was one."""
    try:
        with open(path, "rb+") as f:
            if f.seek(0, os.SEEK_END) == 0:
                return False
            f.seek(-1, os.SEEK_END)
            if f.read(1) == b"\n":
                return False
            f.write(b"\n")
    except FileNotFoundError:
        return False
    log.warning("%s: the last line was cut off (a crash mid-write); closed it, it will read as skipped", path)
    return True


class History:
    """The recovery actor's log of turns and results."""

    def __init__(self, directory: str | Path) -> None:
        d = Path(directory)
        self.main = JsonlLog(d / MAIN)
        self.rejected = JsonlLog(d / REJECTED)

    def append_turn(self, utterance_id: str, turn: Any, note: str = "") -> None:
        rec = {"time": time.time(), "kind": "turn", "utterance_id": utterance_id,
               **msgspec.to_builtins(turn)}
        if note:
            rec["note"] = note
        for k in ("t_mono", "t_wall", "schema_version", "type"):
            rec.pop(k, None)
        self.main.write(rec)
        if turn.action in ("reject", "none", "timeout") or turn.outcome in ("reject", ""):
            self.rejected.write(rec)

    def append_result(self, utterance_id: str, turn: Any, result: Any) -> None:
        """A plan's end; `turn` is the DialogTurn that started it, None when another process did."""
        self.main.write({"time": time.time(), "kind": "result", "utterance_id": utterance_id,
                         "text": turn.text if turn is not None else "",
                         "intent": turn.intent if turn is not None else "", "plan_id": result.plan_id,
                         "status": result.status, "results": list(result.results)})

    def append_unheard(self, utterance_id: str, reason: str) -> None:
        """An utterance nobody could hear (no speech recognizer took it)."""
        self.main.write({"time": time.time(), "kind": "unheard", "utterance_id": utterance_id, "reason": reason})

    def close(self) -> None:
        self.main.close()
        self.rejected.close()


def read_records(path: Path) -> tuple[list[dict[str, Any]], int]:
    """(every readable record, the number of unreadable lines skipped: torn by a crash, or damaged)."""
    if not path.is_file():
        return [], 0
    out: list[dict[str, Any]] = []
    skipped = 0
    with open(path, encoding="utf-8", errors="replace") as f:
        for line in f:
            if not line.strip():
                continue
            try:
                rec = json.loads(line)
            except json.JSONDecodeError:
                skipped += 1
                continue
            if isinstance(rec, dict):
                out.append(rec)
            else:
                skipped += 1
    return out, skipped


def read_latest(path: Path, n: int) -> list[dict[str, Any]]:
    """The last n readable records (unreadable lines are skipped, not fatal; read_records counts them)."""
    out, _skipped = read_records(path)
    return out[-n:] if n > 0 else out


def latest_utterances(path: Path, n: int, skipped: dict[str, int] | None = None) -> list[list[dict[str, Any]]]:
    """The records of the last n utterances (0: all), grouped by utterance in order of first appearance.

    Rotated files (``history.jsonl.1`` ... older) are read too when the current one holds fewer than n.
    ``skipped`` (when given) gets the number of unreadable lines per file read.
    """
    files = [path] + [path.with_name(f"{path.name}.{i}") for i in range(1, 100)]
    rows: list[dict[str, Any]] = []
    for f in files:
        if not f.is_file():
            break
        recs, bad = read_records(f)
        if bad and skipped is not None:
            skipped[str(f)] = bad
        rows = recs + rows
        if n > 0 and len({r.get("utterance_id") for r in rows}) > n:
            break
    groups: dict[Any, list[dict[str, Any]]] = {}
    for r in rows:
        groups.setdefault(r.get("utterance_id"), []).append(r)
    utterances = list(groups.values())
    return utterances[-n:] if n > 0 else utterances


def _line(r: dict[str, Any]) -> str:
    when = time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(r.get("time", 0)))
    if r.get("kind") == "unheard":
        return f"{when}  [{r.get('utterance_id')}] not heard: {r.get('reason')}"
    if r.get("kind") == "result":
        return (f"{when}  [{r.get('utterance_id')}] result {r.get('status')}: "
                + "; ".join(f"{x.get('action')} {x.get('status')} {x.get('reason', '')}".strip()
                            for x in r.get("results", [])))
    return (f"{when}  [{r.get('utterance_id')}] {r.get('text')!r} -> {r.get('action')} "
            f"{r.get('intent') or ''} {json.dumps(r.get('slots') or {})}"
            + (f"  says: {r.get('reply')!r}" if r.get("reply") else ""))


def print_history(directory: str, n: int, rejected: bool = False, as_json: bool = False) -> int:
    """`vta history`: the last n utterances (every record of each), as lines or one JSON object per utterance."""
    path = Path(directory) / (REJECTED if rejected else MAIN)
    skipped: dict[str, int] = {}
    utterances = latest_utterances(path, n, skipped)
    for f, bad in skipped.items():  # on stderr: --json output stays one object per line
        print(f"{f}: skipped {bad} unreadable line{'s' if bad != 1 else ''} (cut off by a crash, or damaged)",
              file=sys.stderr)
    if not utterances:
        print(f"no history in {path}", file=sys.stderr if as_json else sys.stdout)
        return 0
    for records in utterances:
        if as_json:
            print(json.dumps({"utterance_id": records[0].get("utterance_id"),
                              "turns": [r for r in records if r.get("kind") != "result"],
                              "results": [r for r in records if r.get("kind") == "result"]}, ensure_ascii=False))
        else:
            for r in records:
                print(_line(r))
    sys.stdout.flush()
    return 0
