"""The QoS profiles of the project's topics, in one place.

Every topic of the loop is reliable with a bounded history: a lockstep sim waits for exactly one
answer per step, so no message may be dropped. /sim/episode is latched (transient local), so a node
that starts late still learns the running situation.
"""

from __future__ import annotations

from typing import Final

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

STEP_DEPTH: Final = 10  # one step's messages per topic, with room for resent steps
TEACH_DEPTH: Final = 50  # the teaching nodes keep more: a person's /joy comes at its own rate
# A controller's percept subscriptions: a second at 50 Hz, so a stall of its process (seen here up
# to 280 ms on a loaded machine) delays percept sets rather than losing them.
PERCEPT_DEPTH: Final = 50
PROBE_DEPTH: Final = 100  # processes that only listen (play, the latency probe) never block a writer


def reliable(depth: int = STEP_DEPTH, *, latched: bool = False) -> QoSProfile:
    """Reliable, keep-last ``depth``; ``latched``: transient local (late joiners get the last ones)."""
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=depth,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
    )


def episode_qos(depth: int = STEP_DEPTH) -> QoSProfile:
    """/sim/episode: reliable and latched."""
    return reliable(depth, latched=True)
