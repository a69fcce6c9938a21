"""The event a skill reports: accepted / feedback / result."""
from __future__ import annotations

import msgspec


class SimEvent(msgspec.Struct, kw_only=True):
    """What happened to a goal during a control tick.

    kind: 'accepted' | 'feedback' | 'result'. status (results and refusals): 'succeeded' | 'failed' |
    'cancelled' | 'rejected' ('' for accepted/feedback). reason: human readable, for the user.
    """

    kind: str
    goal_id: str
    action: str
    status: str = ""
    reason: str = ""
    progress: float = 0.0
    text: str = ""
