"""What the words heard so far mean for the end of the turn, from any grammar."""
from pathlib import Path

import pytest

from vta_runtime.understanding import Parser, import_rhino, load_domain
from vta_runtime.understanding.turn_end import COMPLETE, CONTINUABLE, OPEN, UNKNOWN, TurnEnd

COFFEE = Path(__file__).resolve().parents[1] / "data" / "picovoice" / "coffee_maker.yaml"


@pytest.fixture(scope="module")
def coffee(tmp_path_factory):
    return TurnEnd(Parser(load_domain(str(import_rhino(COFFEE, tmp_path_factory.mktemp("c") / "coffee.yaml")))))


@pytest.mark.parametrize("heard,verdict,wait", [
    ("Make me a medium cappuccino with", OPEN, None),                # a trailing joining word
    ("Bruh a triple shot Americano with a lot of", OPEN, None),      # inside a multi-word value, after a mishearing
    ("Give me a double shot", OPEN, None),                           # a slot no sentence ends on
    ("Can I have a dark roast cappuccino?", CONTINUABLE, 1000.0),    # whole, "with ..." may follow: Rhino's 1 s
    ("Mm I have a double shot, large ice coffee.", CONTINUABLE, 1000.0),  # the same with a misheard head
    ("make me a latte with milk and sugar", COMPLETE, None),          # nothing can follow
    ("hello there", UNKNOWN, None),
    ("Gimme a small americano.", CONTINUABLE, 1000.0),  # "gimme" is "give me"
    ("Can I have a hog roast cappuccino?", UNKNOWN, 1000.0),  # the grammar's words, that the text alone cannot place:
    # the silence of a command that may go on (the audio's rescoring may place them), not the bare hangover
])
def test_an_imported_grammar_judges_its_orders(coffee, heard, verdict, wait):
    assert coffee.wait_ms(heard) == (verdict, wait)


@pytest.mark.parametrize("heard,verdict,wait", [
    ("go to the", OPEN, None), ("go", OPEN, None), ("go to the kitchen and", OPEN, None), ("pick up", OPEN, None),
    ("turn around", COMPLETE, None), ("put the glass on the desk", COMPLETE, None),
    ("go to the kitchen", CONTINUABLE, TurnEnd.SETTLE_MS),  # only "... now", "... please" may follow: ends soon
    ("turn left", CONTINUABLE, None),  # "... by 90 degrees" may follow: the VAD's continue_ms (the hangover)
    ("move forward", CONTINUABLE, None),  # "... two meters": a number would change the motion
    # what may follow only narrows a command acted on as it stands ("... from the table"): ends soon
    ("pick up the red cup", CONTINUABLE, TurnEnd.SETTLE_MS), ("bring me the blue book", CONTINUABLE, TurnEnd.SETTLE_MS),
    ("move forward two meters", COMPLETE, None),  # the number said: a wording nothing follows ("forward 2" is no
    # "forwards")
    ("bring me the cup", OPEN, None),  # which cup: more is coming, or the robot asks
    ("the blue one", UNKNOWN, None), ("kitchen", UNKNOWN, None), ("yes", UNKNOWN, None),
    ("tell me a story", UNKNOWN, None),  # (no command: a joke is one now)
])
def test_the_home_grammar_judges_commands_and_answers(parser, heard, verdict, wait):
    te = TurnEnd(parser)
    assert te.judge(heard) == verdict
    # the home domain asks for no waits of its own (the VAD's settings), but a whole command nothing but words may
    # follow ends after the settle time
    assert te.wait_ms(heard) == (verdict, wait)
    assert TurnEnd(parser, settle_ms=0).wait_ms(heard)[1] is None


@pytest.mark.parametrize("heard,exact", [
    ("make me a latte with milk and sugar", True),                # a wording of the grammar, every word its own
    ("Can I have a dark roast cappuccino?", True),
    ("Can I have a single shot, smallest espresso with sugar?", False),  # "smallest": the grammar must stretch
    ("Make me a medium cappuccino with", False),                  # the start of one: no command yet
    ("hello there", False),
])
def test_only_a_command_heard_exactly_needs_no_wider_search(coffee, heard, exact):
    verdict, wait, acts = coffee.assess(heard)
    assert (verdict, wait) == coffee.wait_ms(heard)
    assert acts is exact
