"""Expression templates: `[a, b]` alternatives, `(optional)` words, `$type:name` slot references."""
from __future__ import annotations

import itertools
import re
from dataclasses import dataclass, field

from .values import BARE_ARTICLES

__all__ = ["TemplateError", "Word", "Choice", "SlotRef", "Template", "parse_template"]

_SLOT_RE = re.compile(r"^\$([A-Za-z_][A-Za-z0-9_]*)(?::([A-Za-z_][A-Za-z0-9_]*))?$")


class TemplateError(ValueError):
    """A template that cannot be read; the message says what is wrong."""


@dataclass(frozen=True)
class Word:
    """A literal word."""

    text: str


@dataclass(frozen=True)
class Choice:
    """One of several phrases (each a tuple of words); `optional` allows none."""

    options: tuple[tuple, ...]  # each a tuple of words (str) and SlotRefs
    optional: bool


@dataclass(frozen=True)
class SlotRef:
    """A slot: its type and the name it fills."""

    type: str
    name: str


Element = Word | Choice | SlotRef


@dataclass
class Template:
    """A parsed expression with its fixed slot values (`set`)."""

    source: str
    elements: list[Element]
    fixed: dict = field(default_factory=dict)

    @property
    def slots(self) -> list[SlotRef]:
        out = []
        for e in self.elements:
            if isinstance(e, SlotRef):
                out.append(e)
            elif isinstance(e, Choice):
                out.extend(x for o in e.options for x in o if isinstance(x, SlotRef) and x not in out)
        return out

    @property
    def has_literal(self) -> bool:
        """Whether a word (not a slot) must be spoken: a template of a bare slot would match anything."""
        return any(isinstance(e, Word) or (isinstance(e, Choice) and not e.optional and
                                           all(any(isinstance(x, str) for x in o) for o in e.options))
                   for e in self.elements)

    def regex(self, slot_patterns: dict[str, str]) -> str:
        """A regex over normalized text where every token is followed by one space."""
        # articles may come anywhere in speech ("pick up the cup"); templates never contain them
        art = "(?:(?:the|a|an|my|our|some) )*"
        parts = []
        for e in self.elements:
            parts.append(art)
            if isinstance(e, Word):
                parts.append(re.escape(e.text) + " ")
            elif isinstance(e, Choice):
                alts = "|".join("".join(f"(?P<{x.name}>{slot_patterns[x.type]})" if isinstance(x, SlotRef)
                                        else re.escape(x) + " " for x in o).replace(") (", f") {art}(")
                                for o in sorted(e.options, key=lambda o: -len(" ".join(map(str, o)))))
                parts.append(f"(?:{alts})" + ("?" if e.optional else ""))
            else:
                parts.append(f"(?P<{e.name}>{slot_patterns[e.type]})")
        parts.append(art)
        return "".join(parts)

    def skeletons(self, placeholder: str, limit: int = 400) -> list[tuple[str, tuple[SlotRef, ...]]]:
        """Every wording of the template with slots as `placeholder` (for fuzzy matching)."""
        choices = []
        for e in self.elements:
            if isinstance(e, Word):
                choices.append([(e.text,)])
            elif isinstance(e, Choice):
                opts = [tuple(o) for o in e.options]
                choices.append(opts + [()] if e.optional else opts)
            else:
                choices.append([e])
        out = []
        for combo in itertools.islice(itertools.product(*choices), limit):
            words, slots = [], []
            for c in combo:
                if isinstance(c, SlotRef):
                    words.append(placeholder)
                    slots.append(c)
                else:
                    for x in c:
                        if isinstance(x, SlotRef):
                            words.append(placeholder)
                            slots.append(x)
                        else:
                            words.append(x)
            if words:
                out.append((" ".join(words), tuple(slots)))
        return out


def _phrase(text: str, keep_articles: bool = False) -> tuple:
    # Articles are dropped from templates and from input alike, so "(the)" never matters.
    out = []
    for w in text.split():
        if w.startswith("$"):
            m = _SLOT_RE.match(w)
            if not m:
                raise TemplateError(f"bad slot reference {w!r} (use $type:name)")
            out.append(SlotRef(m.group(1), m.group(2) or m.group(1)))
        elif keep_articles or w.lower() not in BARE_ARTICLES:
            out.append(w.lower())
    return tuple(out)


def parse_template(text: str, fixed: dict | None = None, keep_articles: bool = False) -> Template:
    """Read one expression; raises TemplateError naming the problem.

    keep_articles: keep "a"/"the" as words (for saying a template back, not for matching).
    """
    if not isinstance(text, str) or not text.strip():
        raise TemplateError("empty expression")
    elements: list[Element] = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if c.isspace():
            i += 1
            continue
        if c in "[(":
            close = "]" if c == "[" else ")"
            j = text.find(close, i + 1)
            if j < 0:
                raise TemplateError(f"unclosed '{c}' at column {i + 1} in {text!r}")
            inner = text[i + 1:j]
            if any(b in inner for b in "[]()"):
                raise TemplateError(f"nested brackets at column {i + 1} in {text!r}")
            if not inner.strip(",  "):
                raise TemplateError(f"empty '{c}{close}' at column {i + 1} in {text!r}")
            opts = [_phrase(o, keep_articles) for o in inner.split(",")]
            kept = tuple(o for o in opts if o)
            if kept:  # a choice of articles only is no choice at all
                elements.append(Choice(kept, c == "(" or len(kept) < len(opts)))
            i = j + 1
            continue
        if c in "])":
            raise TemplateError(f"unexpected '{c}' at column {i + 1} in {text!r}")
        j = i
        while j < n and not text[j].isspace() and text[j] not in "[]()":
            j += 1
        tok = text[i:j]
        if tok.startswith("$") and not _SLOT_RE.match(tok):
            raise TemplateError(f"bad slot reference {tok!r} in {text!r} (use $type:name)")
        if True:
            for w in _phrase(tok, keep_articles):
                elements.append(Word(w) if isinstance(w, str) else w)
        i = j
    if not elements:
        raise TemplateError(f"expression {text!r} has no words")
    names = [e.name for e in elements if isinstance(e, SlotRef)]
    names += [x.name for e in elements if isinstance(e, Choice) for o in e.options for x in o if isinstance(x, SlotRef)]
    if len(names) != len(set(names)):
        raise TemplateError(f"a slot name is used twice in {text!r}")
    return Template(text, elements, dict(fixed or {}))
