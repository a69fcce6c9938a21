"""One word of real speech (Speech Commands), through `vta eval` with the home grammar: a word outside the grammar
that the biased recognizer hears as a one-word command ("house" -> "Pause.") is never acted on; a stop is."""
import json

from vta_runtime.evaluation import EvalSettings, evaluate_audio

from .conftest import DATA


def test_a_word_heard_as_a_one_word_command_is_not_acted_on_and_stop_still_is(tmp_path):
    labels = {f"house/{p.name}": {"intent": None, "slots": {}} for p in sorted((DATA / "house").glob("*.wav"))}
    labels.update({f"stop/{p.name}": {"intent": "stop", "slots": {}} for p in sorted((DATA / "stop").glob("*.wav"))})
    (tmp_path / "labels.json").write_text(json.dumps(labels))
    report = evaluate_audio(EvalSettings(audio_dir=str(DATA), labels=str(tmp_path / "labels.json"), progress=False,
                                         out=str(tmp_path)))
    rows = {r["file"]: r for r in report["results"]}
    assert sum(r["transcript"].lower().startswith("pause") for f, r in rows.items() if f.startswith("house/")) >= 1
    acted = {f: (r["transcript"], r["alternatives"]) for f, r in rows.items()
             if f.startswith("house/") and r["outcome"] == "act"}
    assert not acted  # asked about ("Did you mean ...?") or refused, never done
    stops = [r for f, r in rows.items() if f.startswith("stop/")]
    # measured 7 of these 8 stopped at once: "Stop" and the "Start"s the audio rescores to "stop" (the dialog stops
    # on a stop it would ask about; the eval counted those as asked and only 3-5 as stopped, by how the pauses fell)
    assert sum((r["outcome"], r["intent"]) == ("act", "stop") for r in stops) >= 6, [r["transcript"] for r in stops]
