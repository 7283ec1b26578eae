"""A skill's actions as Twists and back: what the executor publishes, what a teacher's Twist meant.

:func:`twist_of` sums the Twists of the actions one step runs. :func:`actions_of_twist` decodes a
commanded Twist (a teacher's /cmd_vel, a gamepad's stick) into actions by sign: an action runs when
every Twist field it sets is commanded with the same sign. Actions that together need more of a
resource than its capacity keep the ones commanded furthest relative to their own speed (the first
declared on a tie), as the paper's robot keeps the larger of walk and turn with one resource.
:func:`twist_of_joy` is teleop_twist_joy's mapping (enable button, axes, scales, threshold).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence

from ebn_core.skills.model import TWIST_FIELDS, Gamepad, Skill


def twist_of(skill: Skill, actions: Iterable[str]) -> dict[str, float]:
    """The Twist fields (linear.x, linear.y, angular.z) that run ``actions`` together."""
    twist = dict.fromkeys(TWIST_FIELDS, 0.0)
    for name in actions:
        for twist_field, value in skill.action(name).twist.items():
            twist[twist_field] += value
    return twist


def actions_of_twist(
    skill: Skill,
    twist: Mapping[str, float],
    capacities: Mapping[str, int] | None = None,
    *,
    one_action: bool = False,
) -> tuple[str, ...]:
    """The actions a commanded Twist runs, within the resources' capacities (declared order).

    ``one_action``: the robot runs one action at a time (the paper's robot with one resource, which
    every action needs): the one commanded furthest relative to its own speed. NaN fields count as
    zero (a NaN compares false).
    """
    capacities = skill.resources if capacities is None else capacities
    candidates = []
    for order, action in enumerate(skill.actions):
        ratios = []
        for twist_field, value in action.twist.items():
            if value == 0.0:
                continue
            commanded = float(twist.get(twist_field, 0.0))
            if not commanded * value > 0.0:
                break
            ratios.append(commanded / value)
        else:
            if ratios:
                candidates.append((-min(ratios), order, action))
    used: dict[str, int] = {}
    chosen = []
    for _, order, action in sorted(candidates, key=lambda c: (c[0], c[1])):
        if all(used.get(r, 0) + units <= capacities.get(r, 0) for r, units in action.resources.items()):
            for resource, units in action.resources.items():
                used[resource] = used.get(resource, 0) + units
            chosen.append((order, action.name))
            if one_action:
                break
    return tuple(name for _, name in sorted(chosen))


def twist_of_joy(gamepad: Gamepad, axes: Sequence[float], buttons: Sequence[int]) -> dict[str, float] | None:
    """The Twist a Joy message commands under teleop_twist_joy's mapping; None while not enabled.

    An axis within ``axis_threshold`` of the centre commands zero (a person's thumb never rests
    exactly on it).
    """
    if gamepad.require_enable_button and not (
        gamepad.enable_button < len(buttons) and buttons[gamepad.enable_button]
    ):
        return None
    twist = dict.fromkeys(TWIST_FIELDS, 0.0)
    for twist_field, axis in gamepad.axes.items():
        value = float(axes[axis]) if axis < len(axes) else 0.0
        if abs(value) >= gamepad.axis_threshold:
            twist[twist_field] = value * gamepad.scales.get(twist_field, 1.0)
    return twist


def joy_shortfall(gamepad: Gamepad, axes: int, buttons: int) -> str | None:
    """Why a Joy with ``axes`` axes and ``buttons`` buttons cannot drive the mapping, or None."""
    for twist_field, axis in gamepad.axes.items():
        if axis >= axes:
            return f"the mapping of {twist_field} uses axis {axis}, the Joy has {axes} axes"
    if gamepad.require_enable_button and gamepad.enable_button >= buttons:
        return f"enable_button is {gamepad.enable_button}, the Joy has {buttons} buttons"
    return None
