import yaml

from vta_runtime.understanding import Parser, import_rhino, load_domain

RHINO = """context:
  expressions:
    changeColor:
      - "[turn, make] (all) (the) lights $color:color"
      - "[change, set] (the) [light, lights] to $color:color"
    turnOff:
      - "[turn, switch] off (the) [light, lights]"
  slots:
    color:
      - red
      - blue
      - green
"""


def test_rhino_context_round_trip(tmp_path):
    src, dst = tmp_path / "lights.yaml", tmp_path / "lights_domain.yaml"
    src.write_text(RHINO)
    import_rhino(src, dst)
    dom = load_domain(str(dst))
    assert set(dom.intents) == {"changeColor", "turnOff"}
    p = Parser(dom)
    r = p.parse("please make all the lights blue")
    assert (r.outcome, r.intent, r.slots) == ("act", "changeColor", {"color": "blue"})
    assert p.parse("switch off the lights").intent == "turnOff"
    assert yaml.safe_load(dst.read_text())["intents"]["turnOff"]["expressions"][0] == "[turn, switch] off (the) [light, lights]"


def test_not_a_rhino_file_is_a_clear_error(tmp_path):
    import pytest

    from vta_runtime.understanding import DomainError
    src = tmp_path / "x.yaml"
    src.write_text("hello: world\n")
    with pytest.raises(DomainError, match="not a Rhino context"):
        import_rhino(src, tmp_path / "out.yaml")
