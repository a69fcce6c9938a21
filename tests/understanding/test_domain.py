import json
from pathlib import Path

import jsonschema
import pytest
import yaml

from vta_runtime.understanding import DomainError, Parser, load_domain
from vta_runtime.understanding.domain import domain_path

ROOT = Path(__file__).resolve().parents[2]


def test_shipped_domain_is_valid_against_the_schema():
    schema = json.loads((ROOT / "schemas" / "domain.schema.json").read_text())
    raw = yaml.safe_load(domain_path("home_robot").read_text())
    jsonschema.validate(raw, schema)


def test_home_robot_has_exactly_the_canonical_intents(domain):
    assert set(domain.intents) == {"navigate", "move", "turn", "pick", "place", "give", "bring", "find", "look_at",
                                   "follow", "gesture", "say", "stop", "pause", "resume", "return_home", "status",
                                   "guide", "find_person", "tell", "answer", "cancel", "pour"}
    assert domain.intents["move"].slots["distance_m"].default == 1.0
    assert domain.intents["turn"].slots["angle_deg"].default == 90


def _write(tmp_path, text):
    p = tmp_path / "bad.yaml"
    p.write_text(text)
    return p


GOOD = """name: t
slot_types:
  place: {values: {kitchen: []}}
intents:
  go:
    slots: {where: {type: place, required: true}}
    expressions: ["go to $place:where"]
"""


def test_a_minimal_domain_loads_and_parses(tmp_path):
    p = Parser(str(_write(tmp_path, GOOD)))
    r = p.parse("go to the kitchen")
    assert (r.outcome, r.intent, r.slots) == ("act", "go", {"where": "kitchen"})


@pytest.mark.parametrize("text,line,words", [
    (GOOD.replace("expressions: [", "expressions: [[["), 8, "YAML syntax: expected"),
    (GOOD.replace("  go:", "  go:\n\tbad: 1"), 6, "YAML syntax"),
    (GOOD.replace("type: place, required", "type: room, required"), 6, "unknown slot type 'room'"),
    (GOOD.replace('"go to $place:where"', '"go to [the $place:where"'), 7, "unclosed '['"),
    (GOOD.replace('"go to $place:where"', '"go to $place:there"'), 7, "does not declare"),
    (GOOD.replace("name: t", "name: t\nbogus: 1"), 2, "bogus"),
    ("- just a list\n", 1, "mapping"),
])
def test_malformed_domain_files_name_file_line_and_problem(tmp_path, text, line, words):
    path = _write(tmp_path, text)
    with pytest.raises(DomainError) as e:
        load_domain(str(path))
    assert e.value.path == str(path)
    assert e.value.line == line
    assert words in str(e.value)
    assert str(e.value).startswith(f"{path}:{line}:")


def test_missing_domain_file_is_a_clear_error(tmp_path):
    with pytest.raises(DomainError, match="cannot read"):
        load_domain(str(tmp_path / "nope.yaml"))
