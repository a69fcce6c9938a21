"""The TOML settings file of `vta run --config`, `vta actor --config` and `vta up FILE`, checked strictly.

A misspelled key is an error that names it and the nearest valid one (``modle`` -> "did you mean
'model'?"), never a silent default: every table is a msgspec Struct with ``forbid_unknown_fields``,
and every ``[actors.NAME]`` table is checked against that actor's own settings record.

The file, table by table (every key optional)::

    robot = "robot1"                  # the robot id: keys vta/<robot>/...
    connect = "tcp/HOST:PORT"         # vta actor/send/record: the router (or a list of endpoints)
    zenoh_config = "FILE.json5"       # a zenoh client config (TLS, credentials)
    [auth]      user, password        # zenoh user/password authentication
    [router]    endpoint, config, start
    [up]        actors, restart_backoff_s, restart_limit_burst, restart_limit_interval_s
    [security]  dir                   # the secure profile's credentials (`vta deploy init DIR`)
    [actors.NAME]                     # one actor's settings (its settings record documents each)

A new table is added here, with its fields documented, before any code reads it.
"""
from __future__ import annotations

from typing import Annotated, Any

import msgspec

from vta_runtime.actor import check_fields
from vta_runtime.errors import SettingsError, did_you_mean

Seconds = Annotated[float, msgspec.Meta(gt=0, le=86400)]


class Table(msgspec.Struct, kw_only=True, forbid_unknown_fields=True):
    """A settings table: unknown keys are errors."""


class AuthTable(Table):
    """user/password: zenoh user-password authentication of this process (default: none)."""

    user: str | None = None
    password: str | None = None


class RouterTable(Table):
    """The router `vta up` starts.

    endpoint: where it listens and the actors connect (default tcp/127.0.0.1:7447).
    config: its zenoh JSON5 file (default: the packaged vta_runtime/deploy/zenoh-router.json5).
    start: start a router at all (default true; false: the actors join a router that runs elsewhere).
    """

    endpoint: str = "tcp/127.0.0.1:7447"
    config: str | None = None
    start: bool = True


class UpTable(Table):
    """What `vta up` runs and how it restarts.

    actors: the actors to run, one process each, in start order (default: none).
    restart_backoff_s: seconds before the 1st, 2nd, ... restart of a crashed actor; the last repeats
        (default [0.5, 1, 2, 5]; a process that ran 30 s starts afresh).
    restart_limit_burst / restart_limit_interval_s: an actor that needs more than `burst` restarts within
        `interval` seconds is given up, and `vta up` stops with exit code 1 (default 5 in 60 s, like
        systemd's StartLimitBurst / StartLimitIntervalSec).
    An actor that exits with code 2 (bad settings, a missing model) is never restarted: `vta up` says why
    and stops with exit code 2.
    """

    actors: list[str] = msgspec.field(default_factory=list)
    restart_backoff_s: Annotated[list[Seconds], msgspec.Meta(min_length=1)] = \
        msgspec.field(default_factory=lambda: [0.5, 1.0, 2.0, 5.0])
    restart_limit_burst: Annotated[int, msgspec.Meta(ge=1, le=1000)] = 5
    restart_limit_interval_s: Seconds = 60.0


class SecurityTable(Table):
    """dir: the folder `vta deploy init DIR` wrote (default out/secure)."""

    dir: str = "out/secure"


class SettingsFile(Table):
    """The whole file; see the module docstring."""

    robot: str = "robot1"
    connect: str | list[str] | None = None
    zenoh_config: str | None = None
    auth: AuthTable | None = None
    router: RouterTable | None = None
    up: UpTable | None = None
    security: SecurityTable | None = None
    actors: dict[str, dict[str, Any]] = msgspec.field(default_factory=dict)


def _file_message(exc: msgspec.ValidationError, origin: str) -> str:
    """"... - at `$.up.restart_backoff_s[1]`" as "FILE: [up] restart_backoff_s[1]: ..."."""
    text, sep, at = str(exc).rpartition(" - at `$.")
    if not sep:
        return f"{origin}: {exc}"
    table, dot, key = at.rstrip("`").partition(".")
    return f"{origin}: [{table}] {key}: {text}" if dot else f"{origin}: {table}: {text}"


def _check_keys(table: dict[str, Any], typ: type, where: str) -> None:
    """Unknown keys, recursively through the sub-tables, each with the nearest valid name."""
    check_fields(typ, table, where)
    for f in msgspec.structs.fields(typ):
        sub = table.get(f.name)
        sub_type = next((t for t in getattr(f.type, "__args__", (f.type,)) if isinstance(t, type)
                         and issubclass(t, msgspec.Struct)), None)
        if sub_type is not None and isinstance(sub, dict):
            _check_keys(sub, sub_type, f"{where}: [{f.name}]")


def check_settings(config: dict[str, Any], origin: str = "settings") -> SettingsFile:
    """The file as a typed record; a SettingsError naming the file, the table and the key otherwise.

    Every [actors.NAME] table is checked against that actor's settings record (importing an actor's
    class is cheap: its models and libraries load in its setup), and every actor name must exist.
    """
    from vta_runtime.actor import ACTORS, actor_class
    from vta_runtime.actor import load_settings

    _check_keys(config, SettingsFile, origin)
    for name, table in (config.get("actors") or {}).items():
        if not isinstance(table, dict):
            raise SettingsError(f"{origin}: actors.{name} must be a table: [actors.{name}] with its settings")
    try:
        parsed = msgspec.convert(config, SettingsFile, strict=True)
    except msgspec.ValidationError as exc:
        raise SettingsError(_file_message(exc, origin)) from None
    for name, table in parsed.actors.items():
        if name not in ACTORS:
            raise SettingsError(f"{origin}: [actors.{name}]: unknown actor {name!r}{did_you_mean(name, ACTORS)}; "
                                f"actors: {', '.join(ACTORS)}")
        load_settings(actor_class(name).settings_type, table, origin=f"{origin}: [actors.{name}]")
    for name in (parsed.up.actors if parsed.up else []):
        if name not in ACTORS:
            raise SettingsError(f"{origin}: [up] actors: unknown actor {name!r}{did_you_mean(name, ACTORS)}; "
                                f"actors: {', '.join(ACTORS)}")
    return parsed
