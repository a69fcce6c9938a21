"""Self-corrections inside one utterance: "go to the kitchen, no wait, the bedroom", "bring the red cup, I mean the
blue one", "actually, go to the office". The words after the last correction marker replace what they correct."""
from __future__ import annotations

__all__ = ["split_correction"]


def split_correction(tokens: list[str], markers: list[list[str]], negation_words: set[str] | frozenset = frozenset()
                     ) -> tuple[list[str], list[str]] | None:
    """(what was said before the last correction, what replaces it), or None when there is no correction.

    markers: the domain's correction phrases, longest first. A marker that starts the utterance only clears the
    way ("actually, go to the office"). "no" is a marker only between two parts and not before a negation
    ("go to the kitchen, no, the bedroom", but not "no don't go").
    """
    found = None
    i = 0
    while i < len(tokens):
        hit = next((m for m in markers if m and tokens[i:i + len(m)] == m), None)
        if hit is None and tokens[i] == "no" and 0 < i < len(tokens) - 1 and tokens[i - 1] == "," and \
                tokens[i + 1] not in negation_words and tokens[i + 1] != "no":
            hit = ["no"]
        if hit is not None:
            found = (i, i + len(hit))
            i += len(hit)
            continue
        i += 1
    if found is None:
        return None
    a, b = found
    before = [w for w in tokens[:a]]
    after = [w for w in tokens[b:]]
    while before and before[-1] == ",":
        before.pop()
    while after and after[0] in (",", "no"):
        after.pop(0)
    return before, after
