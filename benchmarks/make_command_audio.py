"""Regenerate vta_runtime/assets/commands/*.wav and labels.json with espeak-ng."""
from vta_runtime.hearing.commands import make_command_audio

if __name__ == "__main__":
    print(make_command_audio())
