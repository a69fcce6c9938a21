"""Slot values as the grammar wrote them and as they are heard: the one article set, canonical values, and the keys
a value is found by (its words as the parser normalizes them, then the same without articles)."""
from __future__ import annotations

__all__ = ["ARTICLES", "BARE_ARTICLES", "canonical_value", "without_articles", "value_keys"]

# determiners that may stand before any slot value in speech ("pick up the cup", "with some milk"); they belong
# to a value only where the grammar's value itself begins with one ("a lot of milk", "some milk")
BARE_ARTICLES = frozenset({"the", "a", "an"})  # the articles proper: never part of a name ("the kitchen")
ARTICLES = BARE_ARTICLES | {"my", "our", "some"}


def canonical_value(raw) -> str:
    """The value a slot reports: the grammar's own words, exactly ("a lot of milk", "twelve ounce"), with runs
    of white space made one."""
    return " ".join(str(raw).split())


def without_articles(words: list[str]) -> list[str]:
    """The words less every article ("a lot of milk" -> "lot of milk")."""
    return [w for w in words if w not in ARTICLES]


def value_keys(words: list[str]) -> tuple[str, str]:
    """(exact key, article-free key) of a phrase's normalized words; the second may equal the first."""
    return " ".join(words), " ".join(without_articles(words))
