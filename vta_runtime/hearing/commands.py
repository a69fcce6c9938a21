"""The bundled demo commands: espeak-ng speech with silence around it, and their labels."""
from __future__ import annotations

import json
from importlib import resources
from pathlib import Path

import numpy as np

from .audio import SAMPLE_RATE, resample
from .tts import Speaker

__all__ = ["DEMO_COMMANDS", "synthesize_command", "make_command_audio", "commands_dir", "speech_bounds"]

# file stem -> (text, intent, slots). Intents/slots follow the home domain's grammar names.
DEMO_COMMANDS: dict[str, tuple[str, str, dict]] = {
    "go_to_the_kitchen": ("Go to the kitchen.", "navigate", {"place": "kitchen"}),
    "move_forward_two_meters": ("Move forward two meters.", "move", {"direction": "forward", "distance_m": 2.0}),
    "turn_left": ("Turn left.", "turn", {"direction": "left"}),
    "pick_up_the_red_cup": ("Pick up the red cup.", "pick", {"object": "red cup"}),
    "bring_me_the_blue_book": ("Bring me the blue book.", "bring", {"object": "blue book"}),
    "stop": ("Stop!", "stop", {}),
}


def commands_dir() -> Path:
    """vta_runtime/assets/commands (bundled WAVs + labels.json)."""
    return Path(str(resources.files("vta_runtime"))) / "assets" / "commands"


def speech_bounds(x: np.ndarray, rel_db: float = -40.0, sample_rate: int = SAMPLE_RATE) -> tuple[float, float]:
    """(first, last) time in s where 10 ms energy is within rel_db of the loudest 10 ms: true speech bounds."""
    hop = sample_rate // 100
    n = x.size // hop
    if n == 0:
        return 0.0, 0.0
    e = np.sqrt(np.mean(x[: n * hop].reshape(n, hop) ** 2, axis=1)) + 1e-12
    on = np.nonzero(20 * np.log10(e / e.max()) > rel_db)[0]
    return float(on[0] * hop / sample_rate), float((on[-1] + 1) * hop / sample_rate)


def synthesize_command(text: str, speaker: Speaker | None = None, lead_s: float = 0.5,
                       tail_s: float = 0.5) -> tuple[np.ndarray, float, float]:
    """16 kHz mono float32 speech of text with lead_s/tail_s of silence; returns (pcm, speech_start_s, speech_end_s)."""
    pcm, sr = (speaker or Speaker()).synthesize(text)
    x = resample(pcm, sr, SAMPLE_RATE)
    a, b = speech_bounds(x)
    x = x[int(a * SAMPLE_RATE): int(b * SAMPLE_RATE)]  # espeak's own leading/trailing silence varies
    x = 0.5 * x / max(1e-6, float(np.abs(x).max()))
    out = np.concatenate([np.zeros(int(lead_s * SAMPLE_RATE), np.float32), x,
                          np.zeros(int(tail_s * SAMPLE_RATE), np.float32)]).astype(np.float32)
    return out, lead_s, lead_s + x.size / SAMPLE_RATE


def make_command_audio(out_dir: str | Path | None = None, voice: str = "en-us", rate: int = 160) -> Path:
    """(Re)generate the demo command WAVs (16-bit PCM, 16 kHz) and labels.json; returns the folder."""
    import soundfile as sf

    out = Path(out_dir) if out_dir else commands_dir()
    out.mkdir(parents=True, exist_ok=True)
    sp = Speaker(voice, rate)
    labels = {}
    for stem, (text, intent, slots) in DEMO_COMMANDS.items():
        pcm, start, end = synthesize_command(text, sp)
        sf.write(out / f"{stem}.wav", pcm, SAMPLE_RATE, subtype="PCM_16")
        labels[f"{stem}.wav"] = {"intent": intent, "slots": slots, "text": text,
                                 "speech_start_s": round(start, 3), "speech_end_s": round(end, 3)}
    (out / "labels.json").write_text(json.dumps(labels, indent=2) + "\n")
    return out
