from vta_runtime.understanding import DialogManager, DialogSettings


def dm(parser):
    return DialogManager(parser, DialogSettings(timeout_s=8.0, failures_before_help=3, help_cooldown_s=60.0))


def test_missing_slot_then_answer_then_act(parser):
    d = dm(parser)
    t = d.on_utterance("go", 0.0)
    assert t.action == "ask" and t.reply == "Where should I go?"
    t = d.on_utterance("the kitchen", 1.0)
    assert t.action == "execute" and t.plan == [{"action": "navigate", "location": "kitchen"}]


def test_ambiguous_object_then_the_blue_one_picks_the_blue_cup(parser):
    d = dm(parser)
    t = d.on_utterance("pick up the cup", 0.0)
    assert t.action == "ask" and t.reply == "The red cup or the blue cup?"
    t = d.on_utterance("the blue one", 2.0)
    assert t.action == "execute" and t.plan == [{"action": "pick", "object": "cup", "color": "blue"}]


def test_numeric_answer_fills_a_distance(parser):
    d = dm(parser)
    assert d.on_utterance("move forward", 0.0).action == "execute"  # default 1 m
    t = d.on_utterance("move", 1.0)
    assert t.action == "ask"
    t = d.on_utterance("backward", 2.0)
    assert t.action == "execute" and t.plan == [{"action": "move", "direction": "backward", "distance_m": 1.0}]


def test_risky_command_then_no_moves_nothing(parser):
    d = dm(parser)
    t = d.on_utterance("move forward 5 meters", 0.0)
    assert t.action == "ask" and "yes or no" in t.reply
    t = d.on_utterance("no", 1.0)
    assert t.action == "cancelled" and t.plan == []
    # a later "yes" must not resurrect it
    assert d.on_utterance("yes", 2.0).plan == []


def test_risky_command_then_yes_executes(parser):
    d = dm(parser)
    d.on_utterance("move forward 5 meters", 0.0)
    t = d.on_utterance("yes", 1.0)
    assert t.action == "execute" and t.plan[0]["distance_m"] == 5.0 and t.reply.startswith("Moving")


def test_stop_during_a_confirmation_stops_and_drops_it(parser):
    d = dm(parser)
    d.on_utterance("move forward 5 meters", 0.0)
    t = d.on_utterance("stop", 1.0)
    assert t.action == "stop" and t.plan == [{"action": "stop"}]
    assert d.pending is None and d.on_utterance("yes", 2.0).plan == []


def test_cancel_during_a_clarification(parser):
    d = dm(parser)
    d.on_utterance("pick up the cup", 0.0)
    assert d.on_utterance("never mind", 1.0).action == "cancelled"
    assert d.on_utterance("the blue one", 2.0).action != "execute"


def test_timeout_drops_the_pending_question(parser):
    d = dm(parser)
    d.on_utterance("pick up the cup", 0.0)
    assert d.on_tick(5.0).action == "none"
    t = d.on_tick(8.5)
    assert t.action == "timeout" and t.reply
    assert d.on_utterance("the blue one", 9.0).action != "execute"


def test_a_new_full_command_replaces_the_pending_one(parser):
    d = dm(parser)
    d.on_utterance("pick up the cup", 0.0)
    t = d.on_utterance("go to the bedroom", 1.0)
    assert t.action == "execute" and t.plan == [{"action": "navigate", "location": "bedroom"}]
    assert d.pending is None


def test_repeated_failures_offer_examples_with_a_cooldown(parser):
    d = dm(parser)
    replies = [d.on_utterance("blah blah blah", float(i)).reply for i in range(6)]
    assert "having trouble" in replies[2] and replies[2].count("'") >= 8
    assert not any("having trouble" in r for r in replies[3:])  # cooldown: no nagging


def test_multi_step_with_a_question_in_the_middle(parser):
    d = dm(parser)
    assert d.on_utterance("go to the kitchen and pick up the cup", 0.0).action == "ask"
    t = d.on_utterance("red", 1.0)
    assert t.action == "execute"
    assert t.plan == [{"action": "navigate", "location": "kitchen"}, {"action": "pick", "object": "cup", "color": "red"}]


def test_controller_failures_become_explanations(parser):
    d = dm(parser)
    r = d.on_action_result("pick", "failed", "the red cup is out of reach")
    assert "out of reach" in r and "closer" in r
    r = d.on_action_result("navigate", "failed", "the way to the bedroom is blocked")
    assert "blocked" in r and "another way" in r
    assert d.on_action_result("pick", "succeeded") is None
    assert d.on_action_result("wave", "failed", "") .startswith("I couldn't")
