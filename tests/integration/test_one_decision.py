"""One parse decides: the intent actor's ParseResult is what the dialog turn does, for every utterance, in every
dialog state, on the home domain and on an imported grammar."""
from __future__ import annotations

from pathlib import Path

from vta_runtime import messages as m
from vta_runtime.testing import EmbeddedRobot
from vta_runtime.understanding import import_rhino

COFFEE = Path(__file__).resolve().parents[1] / "data" / "picovoice" / "coffee_maker.yaml"


def _collect(robot):
    parses: dict[str, m.ParseResult] = {}
    turns: dict[str, m.DialogTurn] = {}

    def on(key, msg):
        if isinstance(msg, m.ParseResult):
            parses[msg.utterance_id] = msg
        elif isinstance(msg, m.DialogTurn) and msg.utterance_id:
            turns.setdefault(msg.utterance_id, msg)

    robot.listen(on)
    return parses, turns


def _agree(parses, turns, uids):
    for uid in uids:
        p, t = parses[uid], turns[uid]
        assert (t.outcome, t.intent, t.slots) == (p.outcome, p.intent, p.slots), (p.text, p, t)
        assert t.action == p.action and t.reply == p.say, (p.text, p, t)
        if t.action == "execute":
            assert t.plan == p.plan


async def test_the_published_parse_is_what_the_dialog_does(tmp_path):
    async with EmbeddedRobot(fast=True, workdir=tmp_path) as robot:
        parses, turns = _collect(robot)
        said = ["pick up the cup", "the blue one",            # clarify, then the answer merged into it
                "move forward 5 meters", "yes",               # confirm, then yes: the confirmed plan runs
                "move forward 5 meters", "no",                # confirm, then no: cancelled
                "tell me a story",                            # not a command
                "go to the kitchen", "stop"]
        records = [await robot.say(text) for text in said]
        uids = [r.utterance_id for r in records]
        _agree(parses, turns, uids)
        actions = [turns[u].action for u in uids]
        assert actions == ["ask", "execute", "ask", "execute", "ask", "cancelled", "reject", "execute", "stop"]
        # the answer's parse is the merged command, not the fragment "the blue one"
        assert (parses[uids[1]].intent, parses[uids[1]].slots.get("color")) == ("pick", "blue")
        assert robot.world.objects["blue cup"].held


async def test_an_imported_grammar_is_the_dialogs_grammar(tmp_path):
    """`vta run --domain coffee.yaml`: the dialog answers from the coffee grammar, never from the home one."""
    dom = import_rhino(COFFEE, tmp_path / "coffee.yaml")
    async with EmbeddedRobot(fast=True, workdir=tmp_path, settings={"intent": {"domain": str(dom)},
                                                                   "recovery": {"domain": str(dom)}}) as robot:
        parses, turns = _collect(robot)
        r = await robot.say("Can I get a double shot house coffee with cream?")
        _agree(parses, turns, [r.utterance_id])
        assert (r.outcome, r.intent, r.slots) == ("act", "orderDrink", {"numberOfShots": "double shot",
                                                                         "coffeeDrink": "house coffee",
                                                                         "milkAmount": "cream"})
        assert turns[r.utterance_id].action == "execute"
        assert "can't do that" not in (turns[r.utterance_id].reply or "").lower()
