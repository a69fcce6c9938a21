import json
from importlib import resources
from pathlib import Path

import numpy as np

from vta_runtime.evaluation import eval_text, evaluate_cases, load_cases, mix_at_snr, score_case
from vta_runtime.understanding import ParseOutcome, Parser
from vta_runtime.understanding.domain import domain_path

DATA = resources.files("vta_runtime.understanding") / "data"
COFFEE = Path(__file__).resolve().parents[1] / "data" / "picovoice" / "coffee_maker.yaml"


def test_scoring_rules():
    ok = ParseOutcome("x", "act", "navigate", {"location": "kitchen"})
    assert score_case(ok, {"intent": "navigate", "slots": {"location": " kitchen "}})[0]
    assert not score_case(ok, {"intent": "navigate", "slots": {"location": "bedroom"}})[0]  # wrong slot
    assert not score_case(ok, {"intent": "navigate", "slots": {}})[0]  # extra slot
    assert not score_case(ok, {"intent": "move", "slots": {"location": "kitchen"}})[0]
    rej = ParseOutcome("x", "reject")
    assert not score_case(rej, {"intent": "navigate", "slots": {"location": "kitchen"}})[0]
    assert score_case(rej, {"intent": None})[0] and not score_case(ok, {"intent": None})[0]
    num = ParseOutcome("x", "act", "move", {"direction": "forward", "distance_m": 2.0})
    assert score_case(num, {"intent": "move", "slots": {"direction": "forward", "distance_m": "2"}})[0]


def test_robot_text_set_meets_the_accuracy_target(parser):
    cases = load_cases(DATA / "robot_text_cases.json")
    assert len(cases) >= 200
    r = evaluate_cases(parser, cases)
    assert r["accuracy"] >= 0.97, r["failures"]


def test_out_of_domain_set_is_not_acted_on(parser):
    cases = load_cases(DATA / "ood_text_cases.json")
    r = evaluate_cases(parser, cases)
    assert r["false_acceptance"] <= 0.01, r["failures"]


def test_eval_text_reports(tmp_path):
    p = tmp_path / "cases.json"
    p.write_text(json.dumps({"go to the kitchen": {"intent": "navigate", "slots": {"location": "kitchen"}},
                             "do a backflip": {"intent": None}}))
    r = eval_text(domain_path("home_robot"), p)
    assert r["accuracy"] == 1.0 and r["false_acceptance"] == 0.0 and r["latency_ms"]["p95"] > 0


def test_noise_is_mixed_at_the_requested_snr():
    rng = np.random.default_rng(0)
    t = np.arange(16000) / 16000
    speech = (0.3 * np.sin(2 * np.pi * 220 * t)).astype(np.float32)
    noise = rng.normal(0, 0.1, 48000).astype(np.float32)
    for snr in (6, 12, 24):
        mixed = mix_at_snr(speech, noise, snr, np.random.default_rng(1))
        n = mixed - speech
        got = 10 * np.log10(np.mean(speech ** 2) / np.mean(n ** 2))
        assert abs(got - snr) < 0.1
    a = mix_at_snr(speech, noise, 9, np.random.default_rng(5))
    b = mix_at_snr(speech, noise, 9, np.random.default_rng(5))
    assert np.array_equal(a, b)


def test_eval_with_n_best_asr_settings_understands_the_commands(tmp_path):
    """EvalSettings.asr reaches the recognizer: beam 5 hands its n-best to the parser, as the ASR actor would."""
    from pathlib import Path

    from vta_runtime.evaluation import EvalError, EvalSettings, evaluate_audio
    from vta_runtime.hearing import AsrSettings

    eval_dir = Path(__file__).resolve().parents[1] / "data" / "eval"
    s = EvalSettings(audio_dir=str(eval_dir), labels=str(eval_dir / "labels.json"), out=str(tmp_path),
                     asr=AsrSettings(beam_size=5), progress=False)
    r = evaluate_audio(s)
    assert r["asr_settings"]["beam_size"] == 5
    assert r["overall"]["acceptance"] == 1.0 and r["overall"]["false_accepts"] == 0, r["failures"]
    assert any(row["alternatives"] for row in r["results"])  # the n-best reached the parser
    import pytest

    with pytest.raises(EvalError, match="AsrSettings"):
        evaluate_audio(EvalSettings(audio_dir=str(eval_dir), labels=str(eval_dir / "labels.json"),
                                    asr={"beam_size": 5}, progress=False))


def test_a_failure_is_put_down_to_the_ears_when_a_value_was_never_heard_in_words_of_its_own(tmp_path):
    from vta_runtime.evaluation.audio import _holds_values
    from vta_runtime.understanding import import_rhino, load_domain

    coffee = Parser(load_domain(str(import_rhino(COFFEE, tmp_path / "coffee.yaml"))))
    label = {"intent": "orderDrink", "slots": {"size": "medium", "roast": "medium roast", "coffeeDrink": "latte"}}
    # "medium" once: the roast's, no word was left for the size (misheard, not misunderstood)
    assert not _holds_values(coffee, label, ["Can I have a medium roast latte?"])
    assert _holds_values(coffee, label, ["Can I have a medium, medium roast latte?"])
