"""twist_mux's arbitration and one gamepad among several /joy publishers."""

from __future__ import annotations

import pytest

from ebn_core.teaching.arbitration import JOYSTICK, NAVIGATION, JoySources, MuxInput, MuxLock, TwistMux
from ebn_core.worlds.actions import IDLE, Command

WALK = Command(walk=True)
LEFT = Command(turn=1)
S = 1_000_000_000


def test_the_joystick_outranks_navigation_while_its_commands_are_fresh() -> None:
    mux = TwistMux()
    assert mux.select(0) is None
    mux.offer(NAVIGATION, WALK, 0)
    assert mux.select(S // 10) == (NAVIGATION, WALK)
    mux.offer(JOYSTICK, LEFT, S // 10)
    mux.offer(NAVIGATION, WALK, S // 5)
    assert mux.select(S // 5) == (JOYSTICK, LEFT)
    # the joystick's last command holds for its timeout (0.5 s), then navigation drives again
    mux.offer(NAVIGATION, WALK, S // 2)
    assert mux.select(S // 2) == (JOYSTICK, LEFT)
    mux.offer(NAVIGATION, WALK, S * 6 // 10)
    assert mux.select(S * 6 // 10) == (NAVIGATION, WALK)
    # and a silent navigation times out as well: nothing drives
    assert mux.select(2 * S) is None


def test_an_engaged_lock_silences_inputs_below_its_priority() -> None:
    mux = TwistMux(
        (MuxInput("nav", "/nav_vel", 0.5, 10), MuxInput("joy", "/joy_vel", 0.5, 100)),
        (MuxLock("pause", "/pause", 0.0, 255),),
    )
    mux.offer("joy", LEFT, 0)
    mux.lock("pause", True, 0)
    assert mux.select(S // 10) is None
    mux.lock("pause", False, S // 10)
    assert mux.select(S // 5) == ("joy", LEFT)


def test_cleared_inputs_stop_driving_at_once() -> None:
    mux = TwistMux()
    mux.offer(JOYSTICK, IDLE, 0)
    mux.offer(NAVIGATION, WALK, 0)
    mux.clear(JOYSTICK)
    assert mux.select(1) == (NAVIGATION, WALK)


def test_bad_mux_configuration_is_refused_with_the_input_named() -> None:
    with pytest.raises(ValueError, match="joystick: timeout"):
        MuxInput("joystick", "/joy_vel", 0.0, 100)
    with pytest.raises(ValueError, match="unique names"):
        TwistMux((MuxInput("a", "/a", 0.5, 1), MuxInput("a", "/b", 0.5, 2)))
    with pytest.raises(KeyError, match="no mux input 'planner'"):
        TwistMux().offer("planner", WALK, 0)


def test_the_first_source_to_hold_the_deadman_keeps_it_until_release() -> None:
    sources = JoySources(enable_button=0, timeout_s=0.5)
    assert sources.accept("pad", [0], 0) and sources.accept("window", [0], 0)
    assert sources.accept("pad", [1], S // 10)  # the pad takes the deadman
    assert not sources.accept("window", [1], S // 10)  # the window cannot steal it
    assert not sources.accept("window", [0], S // 5)
    assert sources.accept("pad", [1], S // 5)
    assert sources.accept("pad", [0], S * 3 // 10)  # released
    assert sources.accept("window", [1], S * 4 // 10) and sources.holder == "window"
    assert sources.sources == 2


def test_a_holder_that_falls_silent_loses_the_deadman() -> None:
    sources = JoySources(enable_button=0, timeout_s=0.5)
    sources.accept("pad", [1], 0)
    assert not sources.accept("window", [1], S // 10)
    assert sources.accept("window", [1], S)  # the pad said nothing for a second: unplugged
    assert sources.holder == "window" and sources.sources == 1
