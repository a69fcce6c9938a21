"""The ASR's bias prompt, built from any grammar's own vocabulary: its slot values, a filled-in command per intent,
its examples and the world's names, within the prompt budget."""
from __future__ import annotations

import re

from .template import Choice, SlotRef, Word, parse_template

__all__ = ["bias_prompt", "value_cover", "intent_phrases"]

# The recognizer keeps the end of its prompt (hearing.AsrSettings.max_prompt_tokens, 120 tokens): about 4
# characters a token for these lists of names (tiny.en's tokenizer on the coffee grammar: 470 characters, 119).
DEFAULT_MAX_CHARS = 480


def bias_prompt(parser, max_chars: int = DEFAULT_MAX_CHARS) -> str:
    """The prompt text for a parser's domain and world, most telling last (the recognizer keeps the end).

    In order: the slot values (a few phrases that hold every word of every value: `value_cover`), one filled-in
    command per intent, the domain's examples, the world's names. An imported grammar has no examples and no
    world, so its values carry the bias ("Americano, cappuccino ... light roast ...").
    """
    w = parser.world
    # the world's names only for a grammar whose slots hold them (an imported coffee menu has no use for "sofa")
    sources = {src for t in parser.domain.slot_types.values() for src in t.world}
    names = sorted({*(w.places if "places" in sources else ()), *(w.furniture if "furniture" in sources else ()),
                    *(w.objects if sources & {"object_kinds", "object_names", "object_colors"} else ())})
    sentences = [_sentence(p) for p in [*intent_phrases(parser), *parser.domain.examples]]
    values = [", ".join(vs) + "." for vs in value_cover(parser.domain).values() if vs]
    # a phrase said twice stays where it is said last: the end is what the recognizer keeps
    parts = _unique([*values, *sentences, (", ".join(names) + ".") if names else ""][::-1])[::-1]
    text = " ".join(_capital(p) for p in parts if p)
    if len(text) > max_chars:  # keep the end, from a whole phrase on
        cut = text[-max_chars:]
        text = cut[cut.find(" ") + 1:] if " " in cut else cut
    return text


def value_cover(domain) -> dict[str, list[str]]:
    """Per slot type with listed values: a few of its values that together hold every word any of them has,
    longest first ("a little bit of skim milk", "a lot of whole milk", "lots of soy milk", "almond milk", ...):
    every word the recognizer should know, in the grammar's own phrases, in far fewer tokens than all values."""
    out: dict[str, list[str]] = {}
    for tname, t in domain.slot_types.items():
        phrases = _unique([" ".join(str(p).split()) for v, syn in t.values.items() for p in (v, *syn)])
        left = {w.lower() for p in phrases for w in _words(p)}
        chosen: list[str] = []
        while left:
            best = max(phrases, key=lambda p: (len(left & set(_words(p.lower()))), -len(p)))
            gain = left & set(_words(best.lower()))
            if not gain:
                break
            chosen.append(best)
            left -= gain
        out[tname] = chosen
    return out


def intent_phrases(parser) -> list[str]:
    """One command per intent: its first expression, articles kept, optional parts left out, each slot filled
    with its first value or the world's first name of its kind ("pick up the cup", "turn left 90 degrees")."""
    w = parser.world
    names = {"location": sorted(w.places), "surface": sorted(w.furniture), "object": sorted(w.objects),
             "thing": sorted(w.objects), "person": ["me"]}
    dom = parser.domain

    def slot_value(ref: SlotRef) -> str | None:
        st = dom.slot_types.get(ref.type)
        vals = [str(v) for v in (st.values if st is not None else {})]
        if vals:
            return vals[0]
        if st is not None and st.number:
            return "2 " + (st.unit or "").strip() if st.unit else "2"
        got = names.get(ref.type) or []
        if not got:
            return None
        return got[0] if ref.type == "person" else "the " + got[0].replace("_", " ")

    out = []
    for intent in dom.intents.values():
        for tpl in intent.templates[:1]:
            try:
                spoken = parse_template(tpl.source, tpl.fixed, keep_articles=True)
            except ValueError:
                continue
            phrase = _fill(spoken, slot_value)
            if phrase:
                out.append(phrase)
    return out


def _fill(tpl, slot_value) -> str | None:
    words: list[str] = []
    for el in tpl.elements:
        if isinstance(el, Word):
            words.append(el.text)
        elif isinstance(el, Choice):
            if el.optional:
                continue
            for x in el.options[0]:
                v = x if isinstance(x, str) else slot_value(x)
                if v is None:
                    return None
                words.append(v)
        elif isinstance(el, SlotRef):
            v = slot_value(el)
            if v is None:
                return None
            words.append(v)
    return " ".join(words) or None


def _words(p: str) -> list[str]:
    return re.findall(r"[\w']+", p)


def _unique(items: list[str]) -> list[str]:
    seen, out = set(), []
    for x in items:
        k = x.lower()
        if k not in seen:
            seen.add(k)
            out.append(x)
    return out


def _sentence(p: str) -> str:
    p = re.sub(r"\s+", " ", str(p).replace("_", " ")).strip(" .,;")
    return p + "." if p else ""


def _capital(p: str) -> str:
    return p[:1].upper() + p[1:]
