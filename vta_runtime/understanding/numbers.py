"""Spoken numbers with units: "two meters", "1.5 m", "half a meter", "ninety degrees", "move forward to meters";
ordinals ("third", "3rd") and the unit words any domain's values may hold ("16 oz" = "sixteen ounce")."""
from __future__ import annotations

import re

__all__ = ["normalize_numbers", "canonical_units", "units_in", "unit_forms", "digits_as_words", "ordinals_as_words", "NUMBER_RE", "NUMBER_WORDS", "FRACTION_HOMOPHONES",
           "GENERIC_UNITS"]

_UNITS_WORDS = {
    "zero": 0, "oh": 0, "one": 1, "two": 2, "three": 3, "four": 4, "five": 5, "six": 6, "seven": 7,
    "eight": 8, "nine": 9, "ten": 10, "eleven": 11, "twelve": 12, "thirteen": 13, "fourteen": 14,
    "fifteen": 15, "sixteen": 16, "seventeen": 17, "eighteen": 18, "nineteen": 19,
}
_TENS = {"twenty": 20, "thirty": 30, "forty": 40, "fourty": 40, "fifty": 50, "sixty": 60, "seventy": 70,
         "eighty": 80, "ninety": 90}
_FRACTIONS = {"half": 0.5, "quarter": 0.25, "third": 1 / 3}
# ASR homophones of digits, only trusted right before a unit ("forward to meters").
_HOMOPHONES = {"to": 2, "too": 2, "for": 4, "fore": 4, "won": 1, "ate": 8, "tree": 3, "free": 3}
# ASR homophones of fractions, only trusted as "<word> a <unit>" ("have a meter")
FRACTION_HOMOPHONES = _FRACTION_HOMOPHONES = {"have": "half", "halve": "half", "calf": "half"}
NUMBER_RE = r"-?\d+(?:\.\d+)?"
# words that can end a spoken number ("two", "fifty", "half a"): a unit is expected after them
NUMBER_WORDS = frozenset(_UNITS_WORDS) | frozenset(_TENS) | frozenset(_FRACTIONS) | {"hundred", "thousand"}
_NUM = re.compile(rf"^{NUMBER_RE}$")
# Ordinals as Whisper may write them ("3rd", "21st") become words ("third", "twenty first"): templates and values
# hold ordinals as words, so the words are the one form both sides share
_ORDINAL_WORDS = ["", "first", "second", "third", "fourth", "fifth", "sixth", "seventh", "eighth", "ninth", "tenth",
                  "eleventh", "twelfth", "thirteenth", "fourteenth", "fifteenth", "sixteenth", "seventeenth",
                  "eighteenth", "nineteenth"]
_ORDINAL_TENS = {20: "twentieth", 30: "thirtieth", 40: "fortieth", 50: "fiftieth", 60: "sixtieth", 70: "seventieth",
                 80: "eightieth", 90: "ninetieth"}
_TENS_BY_VALUE = {20: "twenty", 30: "thirty", 40: "forty", 50: "fifty", 60: "sixty", 70: "seventy", 80: "eighty",
                  90: "ninety"}
_ORDINAL_DIGITS = re.compile(r"(?<![\d.])(\d{1,2})(?:st|nd|rd|th)\b")
# Unit words a domain's *values* may hold ("twelve ounce", "1 liter") when the domain declares no such unit: the
# abbreviations and plurals a recognizer writes, after a number, become the singular word. Only after a number:
# "in", "l" or "g" alone are other words.
GENERIC_UNITS = {
    "ounce": ("oz", "ozs", "ounces"), "pound": ("lb", "lbs", "pounds"), "gram": ("g", "gr", "grams"),
    "kilogram": ("kg", "kgs", "kilo", "kilos", "kilograms"), "liter": ("l", "litre", "litres", "liters"),
    "milliliter": ("ml", "millilitre", "millilitres", "milliliters"), "inch": ("inches",),
    "minute": ("min", "mins", "minutes"), "second": ("sec", "secs", "seconds"), "hour": ("hr", "hrs", "hours"),
    "percent": ("pct",), "degree": ("degrees",), "meter": ("meters", "metre", "metres"),
    "centimeter": ("cm", "centimeters", "centimetres"), "foot": ("ft", "feet"), "shot": ("shots",),
    "cup": ("cups",), "spoon": ("spoons",), "piece": ("pieces",), "slice": ("slices",),
}
_GENERIC = {w: canon for canon, words in GENERIC_UNITS.items() for w in (canon, *words) if " " not in w}


def _fmt(v: float) -> str:
    return str(int(v)) if float(v).is_integer() else f"{v:.4g}"


def _read_int(tokens: list[str], i: int) -> tuple[float | None, int]:
    """An integer in words from tokens[i:]: "one hundred and twenty five" -> (125, 5)."""
    total, cur, j, seen = 0.0, 0.0, i, False
    while j < len(tokens):
        t = tokens[j]
        if t in _UNITS_WORDS and t != "oh":
            if seen and cur % 10 != 0 and cur < 100:
                break
            if seen and 0 < cur < 10:
                break
            cur += _UNITS_WORDS[t]
        elif t in _TENS:
            if seen and cur % 100 != 0:
                break
            cur += _TENS[t]
        elif t == "hundred" and seen:
            cur *= 100
        elif t == "thousand" and seen:
            total += cur * 1000
            cur = 0
        elif t == "and" and seen and j + 1 < len(tokens) and (tokens[j + 1] in _UNITS_WORDS or tokens[j + 1] in _TENS) and cur >= 100:
            j += 1
            continue
        else:
            break
        seen = True
        j += 1
    return (total + cur, j) if seen else (None, i)


def normalize_numbers(tokens: list[str], unit_words: dict[str, str]) -> list[str]:
    """Rewrite number words as digits and unit words as canonical unit tokens (`m`, `deg`...)."""
    out: list[str] = []
    i, n = 0, len(tokens)

    def is_unit(k: int) -> bool:
        return k < n and tokens[k] in unit_words

    while i < n:
        t = tokens[i]
        # "half a meter", "a quarter meter", "a meter and a half", "one and a half meters"
        if t in ("a", "an") and i + 1 < n and tokens[i + 1] in _FRACTIONS and (is_unit(i + 2) or is_unit(i + 3)):
            i += 1
            continue
        if (t in _FRACTIONS or t in _FRACTION_HOMOPHONES) and i + 2 < n and tokens[i + 1] in ("a", "an") and is_unit(i + 2):
            out += [_fmt(_FRACTIONS[_FRACTION_HOMOPHONES.get(t, t)]), unit_words[tokens[i + 2]]]
            i += 3
            continue
        if t in _FRACTIONS and is_unit(i + 1):
            out += [_fmt(_FRACTIONS[t]), unit_words[tokens[i + 1]]]
            i += 2
            continue
        if t in ("a", "an", "one") and is_unit(i + 1):
            val, j = 1.0, i + 1
        elif _NUM.match(t):
            val, j = float(t), i + 1
        elif t in _HOMOPHONES and is_unit(i + 1):
            val, j = float(_HOMOPHONES[t]), i + 1
        else:
            val, j = _read_int(tokens, i)
            if val is None:
                out.append(unit_words.get(t, t) if out and _NUM.match(out[-1]) else t)
                i += 1
                continue
            if t == "one" and j == i + 1 and not is_unit(j) and not (j < n and tokens[j] in ("point", "and")):
                out.append(t)  # "the red one", "the other one": a pronoun, not a number
                i += 1
                continue
            # "one point five", "two point three"
            if j + 1 < n and tokens[j] == "point" and tokens[j + 1] in _UNITS_WORDS:
                frac = ""
                k = j + 1
                while k < n and tokens[k] in _UNITS_WORDS:
                    frac += str(_UNITS_WORDS[tokens[k]])
                    k += 1
                val, j = float(f"{int(val)}.{frac}"), k
        # "and a half" after the number, before or after the unit
        if j + 2 < n and tokens[j] == "and" and tokens[j + 1] in ("a", "an") and tokens[j + 2] in _FRACTIONS:
            val += _FRACTIONS[tokens[j + 2]]
            j += 3
        out.append(_fmt(val))
        if is_unit(j):
            out.append(unit_words[tokens[j]])
            j += 1
            if j + 2 < n and tokens[j] == "and" and tokens[j + 1] in ("a", "an") and tokens[j + 2] in _FRACTIONS:
                out[-2] = _fmt(float(out[-2]) + _FRACTIONS[tokens[j + 2]])
                j += 3
        i = j
    return out


def ordinals_as_words(text: str) -> str:
    """ "the 3rd floor", "21st" -> "the third floor", "twenty first" (on text, before digits and letters are split)."""
    return _ORDINAL_DIGITS.sub(lambda m: " ".join(_ordinal_words(int(m.group(1)))) if int(m.group(1)) else m.group(0),
                               text)


def ordinal_name(v: int) -> str:
    """3 -> "third", 20 -> "twentieth", 21 -> "twenty first"."""
    return " ".join(_ordinal_words(v))


def _ordinal_words(v: int) -> list[str]:
    """21 -> ["twenty", "first"], 3 -> ["third"], 40 -> ["fortieth"]."""
    if v < 20:
        return [_ORDINAL_WORDS[v]]
    if v % 10 == 0:
        return [_ORDINAL_TENS[v]]
    return [_TENS_BY_VALUE[v - v % 10], _ORDINAL_WORDS[v % 10]]


def unit_forms(units) -> dict[str, str]:
    """Every form of the given generic units -> its singular word ("ozs" -> "ounce"), for normalize_numbers."""
    return {w: canon for w, canon in _GENERIC.items() if canon in units}


def units_in(phrases) -> frozenset[str]:
    """The generic units (GENERIC_UNITS keys) that the given phrases use, in any of their forms."""
    return frozenset(_GENERIC[w] for p in phrases for w in str(p).lower().replace("-", " ").split() if w in _GENERIC)


def canonical_units(tokens: list[str], units: frozenset[str] | set[str]) -> list[str]:
    """After a number, the forms of the given generic units become the singular word ("16 oz" -> "16 ounce",
    "2 shots" -> "2 shot"), so the grammar's values and what was heard meet in one form. units: the generic units
    a domain's values use (`units_in`); other words stay as heard ("5 minutes" in a domain without minutes)."""
    out: list[str] = []
    for t in tokens:
        canon = _GENERIC.get(t)
        out.append(canon if canon in units and out and _NUM.match(out[-1]) else t)
    return out


_UNIT_NAMES = [w for w, _ in sorted(_UNITS_WORDS.items(), key=lambda kv: kv[1]) if w != "oh"]
_TEN_NAMES = {v: w for w, v in _TENS.items() if w != "fourty"}


def _int_words(v: int) -> str:
    if v < 20:
        return _UNIT_NAMES[v]
    if v < 100:
        return _TEN_NAMES[v - v % 10] + ("" if v % 10 == 0 else " " + _UNIT_NAMES[v % 10])
    if v < 1000:
        return _UNIT_NAMES[v // 100] + " hundred" + ("" if v % 100 == 0 else " " + _int_words(v % 100))
    return str(v)


def digits_as_words(text: str) -> str:
    """Whole numbers below 1000 written out ("8 ounce" -> "eight ounce"): for comparing how things sound."""
    return re.sub(r"(?<![\d.])\d{1,3}(?![\d.])", lambda m: _int_words(int(m.group(0))), text)
