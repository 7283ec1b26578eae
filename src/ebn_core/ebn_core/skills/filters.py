"""Temporal percept filters of a skill file: a point's percepts smoothed over the recent steps.

A robot whose percepts are noisy (PROTOCOL.md's noise: distance (1 + r N), bearing + r 90 deg N,
drawn afresh every step) sees an object jump about from step to step, and a policy learned on
exact percepts then crosses its cells' boundaries back and forth (docs/striker.md, experiment 7).
A real robot smooths its percepts over time. A skill file's ``filters:`` entry names a pair of
read percepts that are one object's distance and bearing in the robot's frame:

```yaml
filters:
  ball: {of: [ball.distance, ball.bearing], gain: 0.4, motion: command, period_s: 0.1}
```

Each step the filter keeps the object's point (x, y) in the robot's frame. Before it reads the
step's percepts it moves its point by the robot's own motion since the previous step
(``motion: command``: the Twist of the previous step's actions, as the skill file declares them,
acting for ``period_s``, along an arc; ``motion: none``: the robot is taken to stand still), then
moves it toward the step's measured point by ``gain`` (an exponential average: gain 1 is no
filter, gain g weights the measurement k steps ago by g (1 - g)^k). With ``velocity_gain`` h > 0
the filter also tracks the object's own velocity (an alpha-beta filter: the point first moves by
its velocity, and each step's residual corrects the velocity by h), so a ball that rolls or is
pushed along is followed without the lag of a standing point's average. The filtered point replaces
the pair's values; derived percepts are computed from the filtered values. The first step after
:meth:`PerceptFilters.reset` (an episode's or a demonstration's start) takes the measured point.

The motion is the command, not odometry: it is what the robot knows without another sensor, and
what every recorded demonstration holds. It is the command's ideal motion, not the actuators':
the velocity servos lag (90 % in 0.14 s, docs/striker.md), so after a change of command the
filter's point is off by up to a few degrees for one or two steps.

A measured pair with a NaN (the object not perceived, no absent value) gives NaN for both and
forgets the point: a policy's caller stops on NaN percepts (the executor holds a zero command),
and when the object is seen again the filter starts from that measurement.

One implementation serves the three places a filter runs: :class:`PerceptFilters` holds the state
and is fed step by step (the executor node through
:class:`~ebn_core.skills.steps.PerceptReader`, the experiments through their columns), and
:func:`filter_rows` runs the same object along a recorded demonstration's rows and commands (the
learner, through :func:`ebn_core.skills.steps.filter_demonstration`), so offline and live values
are the same floats.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING

from ebn_core.skills.model import ANGLE_UNITS, COMMAND, LENGTH_UNITS, Skill, SkillError
from ebn_core.worlds.percepts import bearing_degrees

if TYPE_CHECKING:
    from ebn_core.worlds.actions import Command


class PerceptFilters:
    """The state of a skill's filters over one episode: fed one step's read values at a time.

    ``names`` are the names of the values a row holds (the skill's percept names, or its read
    percepts first); each filter rewrites its pair in place. Per step: :meth:`apply` to the
    step's values, then :meth:`commanded` with the actions the robot was sent (none: it stood).
    """

    def __init__(self, skill: Skill, names: Sequence[str] | None = None) -> None:
        names = list(skill.percept_names if names is None else names)
        units = {p.name: p.units for p in skill.percepts}
        self.filters = skill.filters
        self._slots: list[tuple[int, int, float, float, float, bool, bool, float, float]] = []
        for item in skill.filters:
            for percept in (item.distance, item.bearing):
                if percept not in names:
                    raise SkillError(
                        f"{skill.source}: filters.{item.name}.of: no percept {percept!r} in the row"
                    )
            length = LENGTH_UNITS[units[item.distance]]
            angle = ANGLE_UNITS[units[item.bearing]]
            self._slots.append(
                (
                    names.index(item.distance),
                    names.index(item.bearing),
                    item.gain,
                    length,
                    angle,
                    angle == ANGLE_UNITS["deg"],
                    item.motion == COMMAND,
                    item.period_s,
                    item.velocity_gain,
                )
            )
        # action name -> (forward m/s, yaw rad/s) as the skill file declares its Twist
        self._twists = {
            action.name: (float(action.twist.get("linear.x", 0.0)), float(action.twist.get("angular.z", 0.0)))
            for action in skill.actions
        }
        self._points: list[tuple[float, float] | None] = [None] * len(self._slots)
        self._velocities: list[tuple[float, float]] = [(0.0, 0.0)] * len(self._slots)  # per step
        self._twist = (0.0, 0.0)

    def reset(self) -> None:
        """Forget every point and the last command: the next step starts an episode."""
        self._points = [None] * len(self._slots)
        self._velocities = [(0.0, 0.0)] * len(self._slots)
        self._twist = (0.0, 0.0)

    def commanded(self, actions: Iterable[str]) -> None:
        """The actions sent after this step (they move the robot until the next one)."""
        forward = yaw = 0.0
        twists = self._twists
        for name in actions:
            twist = twists.get(name)
            if twist is None:
                raise ValueError(f"filters: the skill has no action {name!r}")
            forward += twist[0]
            yaw += twist[1]
        self._twist = (forward, yaw)

    def command(self, command: Command) -> None:
        """:meth:`commanded` with a :class:`~ebn_core.worlds.actions.Command`'s actions."""
        self.commanded(command.actions)

    def state(self) -> bytes:
        """The filters' state as bytes (what decides the next values besides the percepts)."""
        return repr((self._points, self._velocities, self._twist)).encode()

    def apply(self, values: list[float]) -> None:
        """Filter one step's values in place (the robot's motion since the previous step first)."""
        forward, yaw = self._twist
        self._twist = (0.0, 0.0)  # a step without commanded() is a step standing still
        points = self._points
        for k, (kd, kb, gain, length, angle, degrees, moves, period, tracking) in enumerate(self._slots):
            distance, bearing = values[kd], values[kb]
            if distance != distance or bearing != bearing:
                values[kd] = values[kb] = math.nan
                points[k] = None
                self._velocities[k] = (0.0, 0.0)
                continue
            theta = bearing / angle
            mx, my = distance * math.cos(theta), distance * math.sin(theta)
            point = points[k]
            if point is None:  # the first step: its measurement, the values as they are
                points[k] = (mx, my)
                continue
            x, y = point
            turning = moves and (forward != 0.0 or yaw != 0.0)
            if tracking:  # the object's own motion over the step first (in the old frame)
                vx, vy = self._velocities[k]
                x, y = x + vx, y + vy
                if turning and yaw != 0.0:
                    cos, sin = math.cos(yaw * period), math.sin(yaw * period)
                    vx, vy = cos * vx + sin * vy, cos * vy - sin * vx
            if turning:
                x, y = _moved(x, y, forward * period * length, yaw * period)
            rx, ry = mx - x, my - y
            x += gain * rx
            y += gain * ry
            if tracking:
                self._velocities[k] = (vx + tracking * rx, vy + tracking * ry)
            points[k] = (x, y)
            values[kd] = math.hypot(x, y)
            values[kb] = bearing_degrees(x, y) if degrees else _bearing_radians(x, y)


def _bearing_radians(x: float, y: float) -> float:
    angle = math.atan2(y, x)
    return math.pi if angle == -math.pi else angle


def _moved(x: float, y: float, travel: float, turn: float) -> tuple[float, float]:
    """A point fixed in the world, in the robot's frame after it drove ``travel`` (length units)
    along an arc turning by ``turn`` (rad): constant forward speed and yaw rate over the step."""
    if turn == 0.0:
        return x - travel, y
    # the robot's displacement in its old frame along the arc
    dx = travel * math.sin(turn) / turn
    dy = travel * (1.0 - math.cos(turn)) / turn
    cos, sin = math.cos(turn), math.sin(turn)
    px, py = x - dx, y - dy
    return cos * px + sin * py, cos * py - sin * px


def filter_rows(
    skill: Skill, rows: Sequence[Sequence[float]], commands: Sequence[Command], names: Sequence[str]
) -> list[list[float]]:
    """The filtered rows of one recorded episode: row t after commands 0 .. t - 1 (a new state).

    ``rows`` hold the values named ``names`` (the filters' pairs among them); the result holds the
    same values, each filter's pair smoothed, derived percepts untouched (recompute them).
    """
    state = PerceptFilters(skill, names)
    out = []
    for t, row in enumerate(rows):
        if t > 0:
            state.command(commands[t - 1])
        values = [float(v) for v in row]
        state.apply(values)
        out.append(values)
    return out
