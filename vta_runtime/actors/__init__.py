"""One actor per module (mic, vad, asr, intent, recovery, controller, humanoid, recorder, gateway, ros2), each
importing the actor base, the messages and keys, and its own library, never another actor. The registry that
builds them by name is `vta_runtime.actor.ACTORS` / `actor_class`."""
