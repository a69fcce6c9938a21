"""Slot values on an imported grammar: numbers and units meet in one form both ways, and a slot reports the
grammar's own value, articles and all."""
from pathlib import Path

import pytest

from vta_runtime.understanding import Parser, import_rhino, load_domain

COFFEE = Path(__file__).resolve().parents[1] / "data" / "picovoice" / "coffee_maker.yaml"


@pytest.fixture(scope="module")
def coffee(tmp_path_factory):
    dst = tmp_path_factory.mktemp("coffee") / "coffee.yaml"
    import_rhino(COFFEE, dst)
    return Parser(load_domain(str(dst)))


@pytest.mark.parametrize("said", [
    "Can I have a 12-ounce coffee?", "can I have a twelve ounce coffee", "Can I have a 12 oz. coffee",
    "can I have a 12oz coffee", "Can I have a twelve-ounce coffee", "can I have a 12 ounces coffee",
])
def test_numbers_and_units_as_whisper_writes_them_are_the_grammars_value(coffee, said):
    r = coffee.parse(said)
    assert (r.outcome, r.intent, r.slots) == ("act", "orderDrink", {"size": "twelve ounce", "coffeeDrink": "coffee"})


@pytest.mark.parametrize("said,slots", [
    ("make me a drip coffee with a lot of milk", {"coffeeDrink": "drip coffee", "milkAmount": "a lot of milk"}),
    ("brew a latte with some milk", {"coffeeDrink": "latte", "milkAmount": "some milk"}),
    ("brew a latte with milk", {"coffeeDrink": "latte", "milkAmount": "milk"}),
    ("brew a latte with the milk", {"coffeeDrink": "latte", "milkAmount": "milk"}),
    ("I'd like a mocha with a little bit of skim milk and some brown sugar",
     {"coffeeDrink": "mocha", "milkAmount": "a little bit of skim milk", "sugarAmount": "some brown sugar"}),
])
def test_a_slot_holds_the_grammars_value_exactly(coffee, said, slots):
    r = coffee.parse(said)
    assert (r.outcome, r.intent, r.slots) == ("act", "orderDrink", slots)


DIGITS = """name: shop
version: 1
slot_types:
  size: {values: {"12 oz": [], "1 liter": []}}
  floor: {values: {"3rd floor": [], "ground floor": []}}
intents:
  order:
    expressions: ["[get, bring] me a $size:size bottle", "deliver it to the $floor:floor"]
    slots: {size: {type: size}, floor: {type: floor}}
"""


@pytest.mark.parametrize("said,slots", [
    ("get me a twelve ounce bottle", {"size": "12 oz"}), ("bring me a 12-ounce bottle", {"size": "12 oz"}),
    ("get me a one liter bottle", {"size": "1 liter"}), ("get me a 1 l bottle", {"size": "1 liter"}),
    ("deliver it to the third floor", {"floor": "3rd floor"}), ("deliver it to the 3rd floor", {"floor": "3rd floor"}),
])
def test_a_grammar_written_with_digits_meets_number_words(tmp_path, said, slots):
    (tmp_path / "shop.yaml").write_text(DIGITS)
    r = Parser(load_domain(str(tmp_path / "shop.yaml"))).parse(said)
    assert (r.outcome, r.slots) == ("act", slots)


def test_other_words_after_a_number_stay_as_heard(parser):
    # the home domain's values use no minutes: "5 minutes" is no unit to it
    assert parser.normalize("wait 5 minutes") == ["wait", "5", "minutes"]
    assert parser.normalize("the 2nd cup") == ["the", "second", "cup"]


@pytest.mark.parametrize("said", ["make me a latte with a lot of", "brew a mocha with a little bit of"])
def test_the_opening_words_of_a_value_name_no_value(coffee, said):
    # "a lot of" begins both "a lot of milk" and "a lot of sugar": the robot must not pick one and act on it
    r = coffee.parse(said)
    assert not ({"milkAmount", "sugarAmount"} & set(r.slots)), r.slots
    assert not (r.outcome == "act" and r.quality >= 1.0)


def test_grammar_candidates_keep_a_value_whole_and_its_own_article(coffee):
    from vta_runtime.understanding.candidates import GrammarCandidates

    g = GrammarCandidates(coffee)
    # a value of six words (slots absorbed at most three before); a value that begins with an article
    assert g.candidates(["Brew a moca with a little bit of almond milk"])[0] == \
        "Brew a mocha with a little bit of almond milk."
    assert g.candidates(["Brew a moka with some almond milk."])[0] == "Brew a mocha with some almond milk."


def test_a_value_that_runs_past_three_words_is_repaired_whole(coffee):
    # "lots of almonds milk": a four-word near miss of one value, not "a bit of almond milk" and a stray "lots"
    r = coffee.parse("Make me a medium latte with lots of almonds milk.")
    assert (r.outcome, r.slots) == ("act", {"size": "medium", "coffeeDrink": "latte", "milkAmount": "lots of almond milk"})


REPAIRED = "Make me a large priced coffee with some milk and sugar."  # "priced coffee" is repaired as iced coffee


def test_a_repaired_reading_the_sound_contradicts_is_asked_about_not_acted_on(coffee):
    assert coffee.parse(REPAIRED, asr_confidence=0.85).slots["coffeeDrink"] == "iced coffee"
    r = coffee.parse(REPAIRED, asr_confidence=0.85,
                     rescored=[("Make me a large drip coffee with some milk and sugar.", -0.2)])
    assert (r.outcome, r.slots["coffeeDrink"]) == ("confirm", "drip coffee")


def test_a_repaired_reading_the_sound_backs_nearly_as_well_is_kept(coffee):
    r = coffee.parse(REPAIRED, asr_confidence=0.85,
                     rescored=[("Make me a large drip coffee with some milk and sugar.", -0.2),
                               ("Make me a large iced coffee with some milk and sugar.", -0.4)])
    assert (r.outcome, r.slots["coffeeDrink"]) == ("act", "iced coffee")


@pytest.mark.parametrize("sentence", ["Make me a large drip coffee with milk and sugar.",  # "some milk" cut short
                                      "Make me a large drip coffee with some milk."])  # the sugar left out
def test_a_sentence_that_leaves_out_what_was_heard_never_stands_in(coffee, sentence):
    r = coffee.parse(REPAIRED, asr_confidence=0.85, rescored=[(sentence, 0.3)])
    assert (r.outcome, r.slots) == ("act", {"size": "large", "coffeeDrink": "iced coffee", "milkAmount": "some milk",
                                            "sugarAmount": "sugar"})
