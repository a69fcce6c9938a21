"""Domain file loading on generated and mutated YAML: a Domain or a DomainError naming the file, never
a crash or a hang."""
from __future__ import annotations

import signal
import tempfile
from pathlib import Path

import pytest
import yaml
from hypothesis import given
from hypothesis import strategies as st

from tests.fuzz.conftest import fuzz_settings
from vta_runtime.understanding import Domain, DomainError, load_domain
from vta_runtime.understanding.domain import domain_path

SMALL = """\
name: tiny
slot_types:
  location: {world: [places, furniture, user], pronouns: [there]}
  linear_direction: {values: {forward: [ahead, forwards], backward: [back]}}
  distance: {number: length, unit: m, min: 0.05, max: 3.0, hard_max: 20.0}
units:
  m: {words: [m, meter, meters], dimension: length, scale: 1.0}
risk_classes: {low: {}, motion: {}}
intents:
  navigate:
    slots: {location: {type: location, required: true}}
    expressions: ["[go, walk] to $location:location"]
  move:
    risk: motion
    slots:
      direction: {type: linear_direction, required: true}
      distance_m: {type: distance, default: 1.0}
    expressions:
      - "[move, go, step] (you) $linear_direction:direction ($distance:distance_m)"
      - {text: "[back up, reverse] ($distance:distance_m)", set: {direction: backward}}
"""
HOME = domain_path("home_robot").read_text(encoding="utf-8")


def _load(text: str | bytes) -> None:
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / "fuzz.yaml"
        p.write_bytes(text if isinstance(text, bytes) else text.encode("utf-8", "surrogatepass"))
        try:
            dom = load_domain(p)
        except DomainError as exc:
            assert str(p) in str(exc), f"the error does not name the file: {exc}"
            return
        assert isinstance(dom, Domain)


def _mutate(text: str, data) -> str:
    lines = text.splitlines()
    for _ in range(data.draw(st.integers(1, 4))):
        if not lines:
            break
        i = data.draw(st.integers(0, len(lines) - 1))
        op = data.draw(st.sampled_from(["drop", "dup", "swap", "char", "indent"]))
        if op == "drop":
            del lines[i]
        elif op == "dup":
            lines.insert(i, lines[i])
        elif op == "swap":
            j = data.draw(st.integers(0, len(lines) - 1))
            lines[i], lines[j] = lines[j], lines[i]
        elif op == "indent":
            lines[i] = " " * data.draw(st.integers(0, 6)) + lines[i].lstrip()
        elif lines[i]:
            k = data.draw(st.integers(0, len(lines[i]) - 1))
            lines[i] = lines[i][:k] + data.draw(st.sampled_from(list("[]{}():,$&*!|>-'\"#\t x0é"))) + lines[i][k + 1:]
    return "\n".join(lines)


def test_the_small_domain_loads():
    assert isinstance(load_domain(_write_tmp(SMALL)), Domain)


def _write_tmp(text: str) -> Path:
    f = tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False, encoding="utf-8")
    f.write(text)
    f.close()
    return Path(f.name)


@fuzz_settings()
@given(text=st.text(max_size=400))
def test_random_text(text):
    _load(text)


@fuzz_settings(examples=60)
@given(raw=st.binary(max_size=300))
def test_random_bytes(raw):
    _load(raw)


yaml_values = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=12),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner, max_size=4),
    max_leaves=15)


@fuzz_settings()
@given(name=yaml_values, slot_types=yaml_values, intents=yaml_values,
       extra=st.dictionaries(st.sampled_from(["units", "risk_classes", "decision", "fillers", "answers", "zzz"]),
                             yaml_values, max_size=3))
def test_structured_but_wrong(name, slot_types, intents, extra):
    _load(yaml.safe_dump({"name": name, "slot_types": slot_types, "intents": intents, **extra}, allow_unicode=True))


@fuzz_settings()
@given(data=st.data())
def test_mutated_small_domain(data):
    _load(_mutate(SMALL, data))


@fuzz_settings(examples=15, deadline_ms=5000)
@given(data=st.data())
def test_mutated_shipped_domain(data):
    _load(_mutate(HOME, data))


def test_alias_bomb_is_refused_quickly():
    lines = ['a0: &a0 ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]']
    lines += [f"a{i}: &a{i} [" + ",".join([f"*a{i - 1}"] * 9) + "]" for i in range(1, 9)]
    lines.append("name: x\nslot_types: *a8\nintents: *a8")
    path = _write_tmp("\n".join(lines))

    def too_slow(*_):
        raise TimeoutError("load_domain still busy after 5 s")

    # a bound, not a speed target: a fixed loader refuses this file in milliseconds
    old = signal.signal(signal.SIGALRM, too_slow)
    signal.alarm(5)
    try:
        with pytest.raises(DomainError):
            load_domain(path)
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
