"""A settled striker episode ends early with exactly the record the full run writes."""

from __future__ import annotations

import numpy as np

from ebn_core.worlds.actions import IDLE, Command
from ebn_core.worlds.demonstration import TIMEOUT, Demonstration
from ebn_core.worlds.striker.episode import run_striker_episode
from ebn_core.worlds.striker.scenarios import TEST, striker_situation

LEFT, WALK = Command(turn=1), Command(walk=True)


class FewThenIdle:
    """Sends ``commands`` once each, then nothing; its state is how far it got (fixed after that)."""

    def __init__(self, *commands: Command, stateful: bool = True) -> None:
        self.script = commands
        self.calls = 0
        if not stateful:
            self.settled_state = None  # type: ignore[assignment]

    def reset(self, situation: object = None) -> None:
        self.calls = 0

    def settled_state(self) -> bytes:
        return min(self.calls, len(self.script)).to_bytes(2, "little")

    def __call__(self, percepts: np.ndarray) -> Command:
        self.calls += 1
        return self.script[self.calls - 1] if self.calls <= len(self.script) else IDLE


def _same(a: Demonstration, b: Demonstration) -> bool:
    return (
        a.outcome == b.outcome
        and a.commands == b.commands
        and np.array_equal(a.percepts, b.percepts)
        and np.array_equal(a.poses, b.poses)
        and a.balls is not None
        and b.balls is not None
        and np.array_equal(a.balls, b.balls)
        and a.metadata == b.metadata
    )


def test_a_robot_that_turns_then_idles_settles_with_the_full_runs_record() -> None:
    situation = striker_situation(TEST, 3)
    full = run_striker_episode(situation, FewThenIdle(LEFT, LEFT, WALK, LEFT))
    policy = FewThenIdle(LEFT, LEFT, WALK, LEFT)
    settled = run_striker_episode(situation, policy, stop_when_settled=True)
    assert full.outcome == TIMEOUT and full.steps == situation.step_limit
    assert _same(settled, full)
    assert policy.calls < situation.step_limit // 2  # it stopped running the world long before


def test_nothing_settles_without_a_policy_state_or_with_noise() -> None:
    situation = striker_situation(TEST, 3)
    stateless_unknown = FewThenIdle(LEFT, stateful=False)
    run_striker_episode(situation, stateless_unknown, stop_when_settled=True)
    assert stateless_unknown.calls == situation.step_limit
    noisy = FewThenIdle(LEFT)
    full = run_striker_episode(situation, FewThenIdle(LEFT), noise_ratio=0.1, seed=5)
    again = run_striker_episode(situation, noisy, noise_ratio=0.1, seed=5, stop_when_settled=True)
    assert noisy.calls == situation.step_limit and _same(again, full)
