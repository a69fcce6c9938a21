"""Reading a task's clauses: where an utterance is cut (separators, subordinate clauses, a purpose, a new verb after
a whole phrase) and in which order the deeds happen, the phrases of a clause (objects with their superlatives and
relations, people with gestures and postures, places with their prepositions), and the step a clause says."""
from __future__ import annotations

from dataclasses import replace

from .lexicon import (BARE_PEOPLE, COLORS, DETERMINERS, FROM_PREPS, FUNCTION_WORDS, LEADING,
                      PERSON_PRONOUNS, ROLE_PREPS, TO_PREPS, prep_before)
from .references import ORDINALS, ObjectQuery, PersonQuery
from .steps import PERSON_TOPICS, PERSON_TRAITS, Phrase, Step, Tok

_ORDINAL_WORDS = frozenset(ORDINALS)

__all__ = ["ClauseReading"]


def _after_where(clause: list[Tok], k: int) -> bool:
    """The place at k is said after "where" ("show her where the nightstand is")."""
    j = k - 1
    while j >= 0 and clause[j].kind in ("word", "pron") and clause[j].text in DETERMINERS:
        j -= 1
    return j >= 0 and clause[j].text == "where"

SEPARATORS = [("and", "then"), ("and", "after", "that"), ("after", "that"), ("and", "also"), ("then",), ("and",),
              (",",), ("afterwards",), ("next",), ("also",), ("plus",), ("so",)]
SUBORDINATE = [("when", "you", "find"), ("once", "you", "find"), ("after", "you", "find"), ("as", "you"),
               ("while", "you"), ("when", "you"), ("once", "you"), ("after",), ("before",)]
CUT_WORDS = frozenset(s[0] for s in SUBORDINATE + SEPARATORS)


class ClauseReading:
    """The task parser's clauses (a mixin: the TaskParser holds world, pourable and containers)."""

    # ---- clauses --------------------------------------------------------------------------------------
    def _clauses(self, toks: list[Tok]) -> tuple[list[list[Tok]], list[int]]:
        """Cut at separators ("and", ",", "then"), before subordinate clauses ("as you look for ...") and before
        a purpose ("go to the microwave to give ..."), where what follows can stand as a clause. In the order of
        the deeds: "A after you B", "A when you B", "before B, A" are B then A. Also: the indices of the clauses
        moved in front of the one they followed (their pronouns may point forward)."""
        out: list[list[Tok]] = [[]]
        first: set[int] = set()  # clauses that happen before the one said before them
        texts = [t.text for t in toks]
        k = 0
        while k < len(toks):
            cut = None
            if texts[k] in CUT_WORDS:
                for s in SUBORDINATE + SEPARATORS:
                    if tuple(texts[k:k + len(s)]) == s:
                        cut = len(s)
                        break
            if cut is None and toks[k].text == "to" and k + 1 < len(toks) and toks[k + 1].kind == "verb" and \
                    any(t.kind == "verb" for t in out[-1]):
                cut = 1
            said = out[-1]
            if cut is None and toks[k].kind == "verb" and said and \
                    (any(t.kind == "verb" for t in said) or (any(t.kind in ("name", "person", "object") for t in said)
                                                             and said[-1].kind == "place")) and \
                    said[-1].kind in ("place", "name", "object", "category", "thing", "person", "pron", "user"):
                out.append([])  # "go to the bedroom find a girl": a new verb after a whole phrase
                out[-1].append(toks[k])
                k += 1
                continue
            # ", who's at the cabinet": a relative clause stays with its person
            nxt = texts[k + 1] if k + 1 < len(toks) else ""
            said_someone = any(t.kind in ("name", "person") for t in out[-1])
            rel = texts[k] == "," and bool(out[-1]) and (
                (nxt in ("who", "who's", "whos", "which", "that", "that's", "where") and
                 (out[-1][-1].kind in ("name", "person", "object", "thing", "category") or said_someone)) or
                (nxt in ("over", "at", "in", "by", "near") and said_someone and out[-1][-1].kind in ("name", "person")))
            bare = bool(out[-1]) and all(t.kind == "verb" or (t.kind == "word" and t.text in LEADING)
                                         for t in out[-1])
            if cut is not None and out[-1] and not rel and not (bare and texts[k] == "and") and \
                    (toks[k].text == "," or self._clause_like(toks[k + cut:])):
                if texts[k] in ("after", "when", "once") and (texts[k + 1:k + 2] == ["you"] or
                                                              toks[k + 1:k + 2] and toks[k + 1].kind == "verb"):
                    first.add(len(out))
                out.append([])
                k += cut
                continue
            out[-1].append(toks[k])
            k += 1
        clauses = [[t for t in c if t.kind != "sep"] for c in out]
        if len(clauses) > 1 and clauses[0][:1] and clauses[0][0].text == "before" and 1 not in first:
            first.add(1)  # "before you go to the kitchen, bring me the apple"
            moved_back = True
        else:
            moved_back = False
        moved = []
        for k in sorted(first):
            if 0 < k < len(clauses) and clauses[k] and clauses[k - 1]:
                clauses[k - 1], clauses[k] = clauses[k], clauses[k - 1]
                if not moved_back:
                    moved.append(k - 1)
        keep = [k for k, c in enumerate(clauses) if any(t.kind != "sep" for t in c)]
        return [clauses[k] for k in keep], [keep.index(k) for k in moved if k in keep and k + 1 in keep]

    @staticmethod
    def _clause_like(rest: list[Tok]) -> bool:
        for t in rest[:5]:
            if t.kind in ("verb", "qword", "topic"):
                return True
            if t.kind == "word" and t.text in LEADING:
                continue
            if t.kind == "pron" and t.value == "person":
                continue
            return False
        return False

    # ---- one clause -------------------------------------------------------------------------------------
    def _phrases(self, toks: list[Tok]) -> list[Phrase]:
        """The clause's objects, people, the user and places, with descriptors folded in: superlatives and
        relations into objects, gestures, postures and gender words into people; places get their preposition
        and the phrase they locate."""
        out: list[Phrase] = []
        sup, rank, nth, rel = "", 1, 1, ""
        pend: dict[str, str] = {}
        last: Phrase | None = None  # the object or person a following place belongs to
        for i, t in enumerate(toks):
            prev = toks[i - 1] if i else None
            if t.kind == "superlative":
                sup, nth = t.value, 1
                j = i - 1
                while j >= 0 and toks[j].kind == "word" and toks[j].text in DETERMINERS | {"most", "the"} | _ORDINAL_WORDS:
                    nth = ORDINALS.get(toks[j].text, nth)  # "the second heaviest"
                    j -= 1
                rank = int(toks[j].value) if j >= 0 and toks[j].kind == "number" else 1
                nxt = next((x for x in toks[i + 1:i + 4] if x.kind in ("object", "thing", "category")), None)
                if nxt is None:
                    if last is not None and last.kind == "obj" and not last.obj.superlative and not last.pronoun:
                        last.obj.superlative, last.obj.rank, last.obj.nth = sup, max(rank, last.obj.rank), nth
                    else:
                        last = Phrase("obj", obj=ObjectQuery(superlative=sup, rank=rank, nth=nth))
                        out.append(last)
                    sup, rank, nth = "", 1, 1
            elif t.kind == "relation":
                nxt = next((x for x in toks[i + 1:] if x.kind in ("object", "place", "thing", "category")), None)
                target = last if last is not None and last.kind == "obj" else None
                if nxt is not None and nxt.kind == "place":
                    if t.value in ("left_of", "right_of"):
                        # "the object to the left of the bar": the leftmost one there
                        if target is None or target.obj.superlative:
                            target = Phrase("obj", obj=ObjectQuery())
                            out.append(target)
                        target.obj.superlative = "leftmost" if t.value == "left_of" else "rightmost"
                        last = target
                    # "on top of the table": where it is (the place then takes it)
                elif nxt is not None:
                    if target is None:
                        target = Phrase("obj", obj=ObjectQuery())
                        out.append(target)
                        last = target
                    rel = t.value
            elif t.kind in ("object", "thing", "category"):
                q = ObjectQuery(name=t.value if t.kind == "object" else "",
                                category=t.value if t.kind == "category" else "", color=t.extra.get("color", ""),
                                kinds=self.category_includes.get(t.value, ()) if t.kind == "category" else (),
                                among=tuple(t.extra.get("among", ())), claim=t.extra.get("claim", ""))
                count = prev
                if prev is not None and prev.kind == "word" and prev.text in COLORS:
                    q.color = prev.text
                    count = toks[i - 2] if i >= 2 else None  # "two red cups"
                if sup:
                    q.superlative, q.rank, q.nth = sup, rank, nth
                    sup, rank, nth = "", 1, 1
                plural = bool(t.extra.get("plural"))
                if rel and last is not None and last.kind == "obj":
                    last.obj.relation, last.obj.reference = rel, q
                    rel = ""
                    continue
                if last is not None and last.kind == "obj" and not last.pronoun and t.kind != "thing" and \
                        not last.obj.name and not last.obj.category and not last.obj.relation and \
                        prev is not None and prev.kind in ("thing", "superlative"):
                    last.obj.name, last.obj.category = q.name, q.category  # "the biggest drink"
                    continue
                if t.kind == "thing" and last is not None and last.kind == "obj" and prev is not None and \
                        prev.kind in ("object", "category") and last.obj.name:
                    continue  # "the coke object"
                last = Phrase("obj", obj=q, plural=plural)
                if count is not None and count.kind == "number":
                    last.plural = True
                    last.obj.rank = max(last.obj.rank, 1)
                    out.append(last)
                    out[-1].obj = q
                    last.quantity = int(count.value)
                    continue
                out.append(last)
            elif t.kind == "pron":
                nxt = toks[i + 1] if i + 1 < len(toks) else None
                if nxt is not None and nxt.kind in ("object", "thing", "category", "person") and t.text in DETERMINERS:
                    continue  # "that melon", "this bowl": a determiner
                if t.text in ("that", "which", "who", "this") and last is not None:
                    continue  # "the object that is ...", "the person who is ..."
                is_person = t.value == "person"
                same = next((ph for ph in reversed(out) if ph.kind == "person" and not ph.pronoun), None)
                if is_person and same is not None and t.text in ("she", "he", "they", "she's", "he's", "they're", "him",
                                                                 "her", "them", "hes", "shes", "theyre"):
                    last = same  # the same person, said again
                    continue
                last = Phrase("person" if is_person else "obj", pronoun=True,
                              person=PersonQuery() if is_person else None, obj=None if is_person else ObjectQuery())
                last.text = t.text
                out.append(last)
            elif t.kind in ("name", "person"):
                if t.kind == "person" and prev is not None and prev.text in ("and", "then", ",") and \
                        t.text not in BARE_PEOPLE:
                    continue  # "and men wave": a misheard "then", not a person (the word stays unexplained)
                p = PersonQuery(name=t.value if t.kind == "name" else "", gender=t.value if t.kind == "person" else "")
                if last is not None and last.kind == "person" and not last.pronoun and t.kind == "person" and \
                        not last.person.name and (prev is not None and prev.kind in ("gesture", "posture", "place")
                                                  or not last.person.gender):
                    last.person.gender = p.gender or last.person.gender  # "the person ... a girl"
                    continue
                for k, v in pend.items():
                    setattr(p, k, v)
                pend = {}
                last = Phrase("person", person=p, plural=bool(t.extra.get("plural")))
                out.append(last)
            elif t.kind in ("gesture", "posture"):
                tgt = next((ph for ph in reversed(out) if ph.kind == "person"), None)
                if tgt is not None and not getattr(tgt.person, t.kind):
                    setattr(tgt.person, t.kind, t.value)
                else:
                    pend[t.kind] = t.value
            elif t.kind == "user":
                out.append(Phrase("user"))
            elif t.kind == "place":
                if i + 1 < len(toks) and toks[i + 1].kind == "place":
                    continue  # "the kitchen counter", "the bathroom sink": the second names it, the first says where
                ph = Phrase("place", place=t.value, prep=prep_before(toks, i - 1 if prev is not None and
                                                                       prev.kind == "place" else i), owner=last)
                ph.room = bool(t.extra.get("room"))
                out.append(ph)
        if pend and (any(ph.kind == "person" for ph in out) or not any(ph.kind == "obj" for ph in out)):
            # "a sitting person", "someone raising their left arm"; but "the items sitting on the table" is no one
            tgt = next((ph for ph in reversed(out) if ph.kind == "person"), None)
            if tgt is None:
                tgt = Phrase("person", person=PersonQuery())
                out.append(tgt)
            for k, v in pend.items():
                if not getattr(tgt.person, k):
                    setattr(tgt.person, k, v)
        if sup:
            out.append(Phrase("obj", obj=ObjectQuery(superlative=sup, rank=rank, nth=nth)))
        return out

    def _read(self, clause: list[Tok]) -> Step | None:
        """A clause -> a step: its verb (or question) and what the phrases are to it."""
        verbs = [t for t in clause if t.kind == "verb"]
        lead = [t for t in clause if not (t.kind == "word" and t.text in LEADING)]
        qw = next((t for t in clause if t.kind == "qword" and t.value in ("how many", "number of")), None) or \
            next((t for t in clause if t.kind == "qword" and (t.value in ("how many", "number of", "how much") or
                                                              (lead and t is lead[0]) or
                                                              (len(lead) > 1 and t is lead[1] and lead[0].kind == "verb"))),
                  None)
        phrases = self._phrases(clause)
        objs = [p for p in phrases if p.kind == "obj"]
        people = [p for p in phrases if p.kind == "person"]
        users = [p for p in phrases if p.kind == "user"]
        places = [p for p in phrases if p.kind == "place"]
        for a, b in zip(places, places[1:]):
            if b.room and not a.room and self.world.furniture.get(a.place) == b.place and b.prep not in TO_PREPS and \
                    b.prep not in FROM_PREPS:
                places.remove(b)  # "on the desk in the office": the room only says where the desk is
                break
        topic = next((t.value for t in clause if t.kind in ("topic", "pquestion", "holding")), "")
        if topic == "name" and not any(t.kind in ("person", "name", "pron") for t in clause) and \
                any(t.kind in ("thing", "object", "category", "superlative") for t in clause):
            topic = "which"  # "tell me the name of the largest item"
        numbers = [int(t.value) for t in clause if t.kind == "number"]
        unknown = [t.text for k, t in enumerate(clause) if t.kind == "word" and t.text not in FUNCTION_WORDS and
                   not (t.text in COLORS and k + 1 < len(clause) and  # "two red cups": the colour of them
                        clause[k + 1].kind in ("object", "thing", "category")) and
                   not (t.text in ORDINALS and k + 1 < len(clause) and clause[k + 1].kind == "superlative")]
        lost = any(t.kind == "word" and t.text not in FUNCTION_WORDS and k > 0 and
                   (clause[k - 1].kind == "verb" or clause[k - 1].text in ROLE_PREPS or
                    (k > 1 and clause[k - 1].text in DETERMINERS and clause[k - 2].text in ROLE_PREPS))
                   for k, t in enumerate(clause))
        vclass = verbs[0].value if verbs else ""
        if any(t.text in ("go with", "come with", "walk with") for t in verbs):
            unknown.append("with")  # going with someone: following them or leading them? ask
        fetch = vclass == "fetch"
        vclass = "take" if fetch else vclass
        # "go find", "go get", "go tell", "find and follow": the second verb says what
        gap = clause.index(verbs[1]) - clause.index(verbs[0]) if len(verbs) > 1 else 0
        if len(verbs) > 1 and (vclass in ("go", "meet", "find") or (gap == 1 and fetch) or
                               (gap == 2 and clause[clause.index(verbs[0]) + 1].text == "and")) \
                and verbs[1].value not in ("go",) and clause.index(verbs[1]) - clause.index(verbs[0]) <= 2:
            vclass = verbs[1].value
            fetch = vclass == "fetch"
            vclass = "take" if fetch else vclass
        # a pronoun after an object verb is the object ("bring them to me", "give them to Alex"), after a person
        # verb the person
        for p in list(people):
            if p.pronoun and not objs and (vclass in ("take", "bring", "put") or
                                           (vclass == "give" and (len(people) > 1 or users))):
                people.remove(p)
                p.kind, p.obj, p.person = "obj", ObjectQuery(), None  # the places it owns now belong to the object
                objs.append(p)
        step = Step("none", unknown=unknown, text=" ".join(t.text for t in clause), fetch=fetch, lost=lost)
        if vclass == "answer" or (vclass == "tell" and verbs[0].text == "ask" and not topic and not objs):
            topic = "question"  # "answer what they ask", "ask him something"
        if vclass == "take" and people and not objs and not users and not any(p.kind == "place" and p.prep in TO_PREPS
                                                                             for p in places):
            vclass = "meet"  # "get a girl": go and find her
        if topic in ("count",) or (qw is not None and qw.value in ("how many", "number of", "how much")):
            step.kind, step.topic = "tell", "count"
        elif topic == "holding":
            step.kind, step.topic = "tell", "holding"
        elif qw is not None and not verbs or (qw is not None and vclass in ("tell", "find", "go", "meet", "count")
                                               and topic in PERSON_TOPICS + ("",)):
            step.kind = "tell"
            step.topic = topic or ("where" if qw.value in ("where", "where is", "where are") else
                                   "name" if qw.value in ("who", "whos", "who's") else "which")
        elif vclass and topic in ("time", "day", "tomorrow", "date", "joke", "yourself") and \
                vclass in ("go", "meet", "find", "take", "give", "bring"):
            step.kind, step.topic = "tell", topic  # "come up with a joke", "find the time"
        elif vclass:
            step.kind = vclass
        elif topic:
            step.kind, step.topic = "tell", topic
        else:
            if people or objs or places:
                step.kind = "mention"  # a phrase alone ("The person in the bathroom raising their arm, ...")
            else:
                return None
        if topic == "result" and any(t.kind == "topic" and t.value == "question" for t in clause):
            topic = "question"  # "give the answer to a question"
        if vclass in ("find", "meet") and topic in PERSON_TOPICS:
            step.kind, step.topic = "tell", topic  # "identify the pose of the person in the living room"
        if topic == "question" and step.kind in ("tell", "answer", "meet", "find", "none", "mention", "go", "give",
                                                "bring"):
            step.kind, step.topic = "answer", ""
            if step.person is None and people:
                step.person, step.person_ref = people[0].person, people[0].pronoun
        if step.kind == "tell" and not step.topic:
            step.topic = topic or ("which" if objs and objs[0].obj.described else
                                   "where" if objs else "")
        if step.kind in ("find", "take", "put", "bring", "give", "meet", "guide", "follow", "count") and \
                not (objs or people or places or users or topic or numbers):
            return Step("none")  # a verb alone ("take a look", "find"): the templates ask what
        if step.kind in ("meet", "find", "go") and users and not people and not objs:
            return Step("none")  # "greet me", "come to me": the templates' commands
        said_of = any(t.kind == "pquestion" and set(t.words) & PERSON_PRONOUNS for t in clause)
        if step.kind == "tell" and step.topic in PERSON_TOPICS and not people and \
                not places and not step.via and said_of:
            step.person_ref = True  # "(find the person in the office and) tell me their name": the one said before
        elif step.kind == "tell" and step.topic == "name" and not people and not places and not step.via:
            if not any("there" in t.words for t in clause):
                return Step("none")  # "who are you": not about anyone in the home
            step.about = PersonQuery()  # "(go to the living room and) tell me who is there": the place before
        # verbs that take a person or an object, by what they got
        if step.kind == "go" and people and not objs:
            with_them = any(t.text == "with" for t in clause) and people[0].pronoun
            step.kind = "follow" if with_them else "meet"  # "go to the sink with them"
        elif step.kind == "go" and objs and not people and any(t.text == "with" for t in clause):
            step.kind = "put"  # "go to the dishwasher with the pringles": take them there
        if step.kind == "find":
            if people and not objs:
                step.kind = "meet"
            elif places and not objs and not people:
                step.kind = "go"  # "find the bedroom"
        if step.kind in ("take", "bring") and people and not objs and not users and verbs and \
                direct_object(clause, verbs[0], people[0]):
            step.kind = "guide"  # "take Robin to the kitchen" (but "deliver to Jordan" is a delivery)
        if step.kind == "count":
            step.kind, step.topic = "tell", "count"
        if step.kind == "tell" and step.topic == "count" and objs and objs[0].obj is not None and \
                objs[0].obj.superlative:
            step.topic = "which"  # "count the three biggest objects": which they are
        if step.kind == "guide" and users and objs and not people:
            step.kind, step.topic = "tell", "which" if objs[0].obj and objs[0].obj.described else "where"  # "show me"
        # roles
        if objs:
            o = objs[0]
            if len(objs) > 1 and o.pronoun and step.kind == "give":
                o = objs[1]
            step.obj, step.obj_ref = (o.obj or ObjectQuery()), o.pronoun
            if o.quantity and step.kind in ("find", "take", "bring", "put", "give"):
                step.quantity = o.quantity
        if people:
            p = next((x for x in people if not x.pronoun), people[0])
            step.person, step.person_ref = p.person, p.pronoun
        step.user = bool(users)
        pour = self._pouring(clause, objs, vclass)
        if pour is not None:
            step.kind, step.obj, step.obj_ref, step.container = "pour", pour[0], False, pour[1]
            objs = [o for o in objs if o.obj is pour[0]]
        used = [o for o in objs if not o.pronoun]
        if len(used) > 1 and step.kind not in ("pour",):
            step.unknown.append(used[1].obj.name or used[1].obj.category or "object")  # a second object: unsure
        if step.kind == "tell" and step.topic in PERSON_TOPICS and not people and places:
            about = PersonQuery()
            self._locate(about, places[0].place)  # "who is in the kitchen"
            step.about = about
            places = places[1:]
        if step.topic in ("count",) + PERSON_TOPICS and people:
            step.about, step.person, step.person_ref = people[0].person, None, False
            if people[0].pronoun:
                step.about = None
                step.person_ref = step.kind == "tell" and step.topic != "count"  # "what is he doing": who was said
        if step.kind == "tell" and step.topic in PERSON_TRAITS and step.about is None and \
                not step.person_ref and not places and not step.via:
            return Step("none")  # "what are you doing": not about anyone in the home
        if step.kind in ("tell",) and step.topic in ("count",) and step.obj is None and step.about is None:
            step.about = PersonQuery() if any(t.kind == "person" for t in clause) else None
        if step.kind == "tell" and step.topic in ("which",) and numbers and step.obj is not None and \
                step.obj.rank == 1 and step.obj.superlative:
            step.obj.rank = numbers[0]
        to_somewhere = any(pl.prep in TO_PREPS for pl in places)
        if step.kind in ("guide", "bring", "take", "follow", "go") and not to_somewhere and \
                (not places or step.kind == "guide") and any(t.text in ("back", "here", "return") for t in clause):
            step.back = True  # "escort her back", "bring him here": to where the command was given
            if step.kind == "guide":
                step.place = "user"  # "guide Jamie from the cabinet back to here"
        if step.kind == "guide" and people and not to_somewhere and not step.place:
            if any(t.kind == "user" and k and clause[k - 1].text in TO_PREPS for k, t in enumerate(clause)):
                step.place = "user"  # "guide Jamie from the cabinet to me"
            shown = next((t.value for k, t in enumerate(clause) if t.kind == "place" and
                          _after_where(clause, k)), "")
            if shown:  # "show her where the nightstand is": take her there
                step.place = shown
                places = [pl for pl in places if pl.place != shown]
        if step.kind == "put" and not any(pl.prep in TO_PREPS for pl in places) and step.obj is not None and \
                step.obj.relation in ("next_to", "left_of", "right_of", "behind", "in_front_of", "on_top_of") and \
                step.obj.reference is not None and step.obj.reference.name:
            # "put the apple next to the phone (on the coffee table)": it goes onto what the phone stands on
            ref = step.obj.reference
            on = {o.on for o in self.world.objects.values() if o.kind == ref.name and
                  (not ref.color or o.color == ref.color) and o.on in self.world.furniture}
            where = next(iter(on)) if len(on) == 1 else ""
            if where and all(pl.place in (where, self.world.furniture[where]) for pl in places):
                step.place, places = where, []
                step.obj = replace(step.obj, relation="", reference=None)
        # places: where to, and where things and people are
        for pl in places:
            owner = pl.owner
            if pl.prep in TO_PREPS and step.kind == "meet" and step.person is not None and \
                    not (step.person.room or step.person.location):
                self._locate(step.person, pl.place)  # "go to the baby chair where Hayden is"
                continue
            if pl.prep in TO_PREPS and not (step.kind in ("meet", "find") and owner is not None):
                if not step.place and not (pl.prep == "for" and step.kind not in ("go",)):
                    step.place = pl.place
                    continue
            if owner is not None and owner.kind == "person" and owner.person is not None:
                if not (owner.person.room or owner.person.location):
                    self._locate(owner.person, pl.place)
                    continue
            if owner is not None and owner.kind == "obj" and owner.obj is not None and not owner.obj.place and \
                    not (step.kind == "put" and pl.prep in ("on", "onto", "in", "into", "on top of", "inside", "")
                         and (owner.obj.place or step.via or pl is places[-1] and len(places) == 1)):
                owner.obj.place = pl.place
                continue
            before_all = not any(phrases.index(x) < phrases.index(pl) for x in phrases if x.kind in ("obj", "person",
                                                                                                     "user"))
            if step.kind in ("put", "go", "guide", "follow", "bring") and not step.place and not \
                    (before_all and step.kind != "go") and \
                    (pl.prep in ("", "on", "onto", "in", "into", "on top of", "inside", "at") or step.kind == "go"):
                if step.kind != "bring" or pl.prep in ("", "on", "onto", "into", "at"):
                    step.place = pl.place
                    continue
            # said before anything it could belong to ("In the kitchen, find ..."): where it all happens
            if not step.via:
                step.via = pl.place
        return step

    def _pouring(self, clause: list[Tok], objs: list[Phrase], vclass: str):
        """(what, into what) when the clause pours: "pour the cereal into the bowl", "put some cereal in the
        bowl", "fill a bowl with milk"; None otherwise."""
        if vclass not in ("pour", "put") or not objs:
            return None
        stuff = [o for o in objs if o.obj is not None and o.obj.name in self.pourable]
        holders = [o for o in objs if o.obj is not None and (o.obj.name in self.containers or o.pronoun)]
        if not stuff or (vclass != "pour" and not holders):
            return None
        what = stuff[0]
        into = next((h for h in holders if h is not what and objs.index(h) > objs.index(what)), None)
        if into is None and vclass == "pour":
            into = next((h for h in holders if h is not what), None)  # "fill the bowl with cereal"
        if into is not None and vclass != "pour" and not any(t.text in ("in", "into", "inside") for t in clause):
            return None  # "put the milk on the bowl" is no pouring
        if into is None:
            return (what.obj, None) if vclass == "pour" else None
        return what.obj, (into.obj if not into.pronoun else None)

    def _locate(self, p: PersonQuery, place: str) -> None:
        if place in self.world.rooms and place not in self.world.furniture:
            p.room = place
        else:
            p.location = place


def direct_object(clause: list[Tok], verb: Tok, person: Phrase) -> bool:
    """The person stands right after the verb ("take Robin", "bring the girl"), not after a preposition."""
    k = clause.index(verb) + 1
    while k < len(clause) and clause[k].kind == "word" and clause[k].text in DETERMINERS:
        k += 1
    return k < len(clause) and clause[k].kind in ("name", "person", "pron")

