"""The striker world: one episode of the MuJoCo field, stepped by one command per 0.1 s.

The physics runs the shipped model (:mod:`ebn_core.worlds.striker.model`) at its 5 ms step, 20
steps per command, inside one ``mujoco.mj_step(model, data, nstep)`` call: no Python runs between
physics steps. The robot's command becomes the velocity servos' targets in base_link (forward
speed, yaw rate; the lateral servo holds sideways speed at 0), so the robot turns and walks as one
planar body and pushes the ball by contact.

After each command the world reads its state once: the outcome from the ball's centre (goal, own
goal, out) and from MuJoCo's contact list (the robot touching an obstacle), the percepts
(:mod:`ebn_core.worlds.striker.percepts`), and whether the physics is still finite (a blow-up ends
the episode as ``invalid``, naming the step).

Deterministic: MuJoCo is deterministic on one machine and build, the noise draws come from the
world's own seeded generator, and nothing depends on wall time.
"""

from __future__ import annotations

import math
import warnings
from typing import Final

import mujoco
import numpy as np

from ebn_core.worlds.actions import Command
from ebn_core.worlds.demonstration import COLLISION, INVALID, OUT, OWN_GOAL, SUCCESS, TIMEOUT, Pose, Situation
from ebn_core.worlds.percepts import wrap_degrees
from ebn_core.worlds.striker.model import ModelLayout, borrow_data, last_mujoco_warning, load_model
from ebn_core.worlds.striker.percepts import noise_draw_count, percept_names, striker_percepts
from ebn_core.worlds.striker.protocol import (
    AVOID_DONE_BEARING_DEG,
    AVOID_DONE_GAP_M,
    BALL_RADIUS_M,
    CONTROL_PERIOD_S,
    FIELD_HALF_LENGTH_M,
    FIELD_HALF_WIDTH_M,
    GOAL_CENTRE_M,
    GOAL_LINE_X_M,
    GOAL_SCORE_HALF_WIDTH_M,
    MAX_OBSTACLES,
    NO_OBSTACLE_BEARING_DEG,
    NO_OBSTACLE_DISTANCE_MM,
    OBSTACLE_CLEARANCE_M,
    OBSTACLE_RADIUS_M,
    ROBOT_RADIUS_M,
    STRIKER_AVOID,
    STRIKER_SKILLS,
    TURN_RATE_RAD_S,
    WALK_SPEED_M_S,
)

_MM: Final = 1000.0
_GOAL_X, _GOAL_Y = GOAL_CENTRE_M
_CLEARANCE_MM: Final = OBSTACLE_CLEARANCE_M * _MM
# MuJoCo's contact list after mj_step is that of the last physics step's start, up to 5 ms before
# the state read here, when the robot was at most 1.5 mm (0.3 m/s x 5 ms) nearer or farther: an
# exact gap above 10 mm means no robot-obstacle contact, so the list is scanned only below it.
_CONTACT_SCAN_GAP_MM: Final = 10.0


def _point(distance_mm: float, bearing_rad: float) -> tuple[float, float]:
    return (distance_mm / _MM * math.cos(bearing_rad), distance_mm / _MM * math.sin(bearing_rad))


class StrikerWorldError(ValueError):
    """A situation or command the striker world cannot run (the message says which and why)."""


def _check_situation(situation: Situation) -> None:
    """Reject a situation whose bodies overlap, lie off the field or are not finite."""
    name = situation.name
    robot = (situation.robot.x / _MM, situation.robot.y / _MM)
    ball = (situation.ball[0] / _MM, situation.ball[1] / _MM)
    obstacles = [(x / _MM, y / _MM) for x, y in situation.obstacles]
    values = [*robot, situation.robot.heading, *ball, *(v for o in obstacles for v in o)]
    if not all(math.isfinite(v) for v in values):
        raise StrikerWorldError(f"situation {name}: a position or heading is not finite")
    if len(obstacles) > MAX_OBSTACLES:
        raise StrikerWorldError(
            f"situation {name}: {len(obstacles)} obstacles; the model has {MAX_OBSTACLES}"
        )
    bodies = [("robot", robot, ROBOT_RADIUS_M), ("ball", ball, BALL_RADIUS_M)]
    bodies += [(f"obstacle {k}", o, OBSTACLE_RADIUS_M) for k, o in enumerate(obstacles)]
    for label, (x, y), _ in bodies:
        if abs(x) > FIELD_HALF_LENGTH_M or abs(y) > FIELD_HALF_WIDTH_M:
            raise StrikerWorldError(f"situation {name}: the {label} at ({x:g}, {y:g}) m is off the field")
    for i, (label_a, a, radius_a) in enumerate(bodies):
        for label_b, b, radius_b in bodies[i + 1 :]:
            if math.dist(a, b) < radius_a + radius_b:
                raise StrikerWorldError(
                    f"situation {name}: the {label_a} and the {label_b} overlap "
                    f"(centres {math.dist(a, b):.3f} m apart, radii {radius_a:g} + {radius_b:g} m)"
                )


class StrikerWorld:
    """One striker episode from a situation to its outcome.

    Args:
        situation: Robot, ball and obstacles at the start (mm, degrees), skill and step limit.
        noise_ratio: The perception noise ratio r; None takes the situation's.
        noise_seed: Seed of the perception noise (used only when r > 0).
        resources: 1 (walk or one turn per step) or 2 (walk and a turn together).
        with_obstacle_percepts: Whether the percepts include the obstacle's (default: when the
            situation has obstacles or is the avoidance skill's).
        model_path: Another model file (default: the shipped one).
    """

    def __init__(
        self,
        situation: Situation,
        *,
        noise_ratio: float | None = None,
        noise_seed: int = 0,
        resources: int = 1,
        with_obstacle_percepts: bool | None = None,
        model_path: str | None = None,
    ) -> None:
        if resources not in (1, 2):
            raise StrikerWorldError(f"resources must be 1 or 2, not {resources!r}")
        if situation.skill not in STRIKER_SKILLS:
            raise StrikerWorldError(
                f"situation {situation.name}: skill {situation.skill!r} is not a striker skill "
                f"({', '.join(STRIKER_SKILLS)})"
            )
        if situation.step_limit < 1:
            raise StrikerWorldError(f"situation {situation.name}: step_limit must be >= 1")
        ratio = situation.noise_ratio if noise_ratio is None else float(noise_ratio)
        if not (ratio >= 0.0 and math.isfinite(ratio)):
            raise StrikerWorldError(f"noise_ratio must be a finite number >= 0, not {ratio!r}")
        _check_situation(situation)
        self.situation: Final = situation
        self.resources: Final = resources
        self.noise_ratio: Final = ratio
        self.with_obstacles: Final = (
            bool(situation.obstacles) or situation.skill != STRIKER_SKILLS[0]
            if with_obstacle_percepts is None
            else with_obstacle_percepts
        )
        self.percept_names: Final = percept_names(self.with_obstacles)
        self._rng = np.random.default_rng(noise_seed) if ratio > 0.0 else None
        # the model without the obstacle bodies this situation does not use (same physics, cheaper)
        self.model, self._layout = load_model(model_path, obstacles=len(situation.obstacles))
        self.data = borrow_data(self.model, self)
        self._timestep = float(self.model.opt.timestep)
        self._substeps = max(1, round(CONTROL_PERIOD_S / self._timestep))
        # The hot path reads and writes these arrays; MjData keeps their buffers for its lifetime.
        self._qpos = self.data.qpos
        self._ctrl = self.data.ctrl
        self._ball_index, self._robot_index = self._layout.ball_qpos, self._layout.robot_qpos
        self._avoid_skill = situation.skill == STRIKER_AVOID
        self._place(situation)
        self._steps = 0
        self._outcome: str | None = None
        self.invalid_reason: str | None = None
        self.clamped_commands = 0
        self._update()

    def _place(self, situation: Situation) -> None:
        layout: ModelLayout = self._layout
        for mocap, (x, y) in zip(layout.obstacle_mocaps, situation.obstacles, strict=True):
            self.data.mocap_pos[mocap, :2] = (x / _MM, y / _MM)
        self._obstacles = tuple((x / _MM, y / _MM) for x, y in situation.obstacles)
        self._obstacle_geoms = frozenset(layout.obstacle_geoms)
        qpos = self.data.qpos
        b = layout.ball_qpos
        qpos[b : b + 7] = (
            situation.ball[0] / _MM,
            situation.ball[1] / _MM,
            BALL_RADIUS_M,
            1.0,
            0.0,
            0.0,
            0.0,
        )
        r = layout.robot_qpos
        qpos[r : r + 3] = (
            situation.robot.x / _MM,
            situation.robot.y / _MM,
            math.radians(situation.robot.heading),
        )
        mujoco.mj_forward(self.model, self.data)
        self._time = float(self.data.time)
        last_mujoco_warning(clear=True)  # a warning of an earlier episode is not this one's

    # ----- state
    @property
    def steps(self) -> int:
        """Commands applied so far."""
        return self._steps

    @property
    def outcome(self) -> str | None:
        """None while running, else success, out, own_goal, timeout, collision or invalid."""
        return self._outcome

    @property
    def done(self) -> bool:
        """True once the episode has ended."""
        return self._outcome is not None

    @property
    def pose(self) -> Pose:
        """The robot's ground-truth pose (mm, degrees in (-180, 180])."""
        return Pose(*self._pose)

    @property
    def pose_values(self) -> tuple[float, float, float]:
        """:attr:`pose` as a plain (x mm, y mm, heading deg) tuple (cheaper: no Pose built)."""
        return self._pose

    @property
    def ball(self) -> tuple[float, float]:
        """The ball's ground-truth centre (mm, odom frame)."""
        return self._ball_mm

    @property
    def ball_velocity(self) -> tuple[float, float]:
        """The ball's ground-truth velocity (m/s, odom frame)."""
        v = self._layout.ball_qvel
        return (float(self.data.qvel[v]), float(self.data.qvel[v + 1]))

    @property
    def obstacles(self) -> tuple[tuple[float, float], ...]:
        """The obstacles' centres (metres, odom frame)."""
        return self._obstacles

    def percept_values(self) -> tuple[float, ...]:
        """What the robot perceives this step (noisy when r > 0), :attr:`percept_names` order."""
        return self._perceived

    def exact_percept_values(self) -> tuple[float, ...]:
        """The exact percepts this step, :attr:`percept_names` order."""
        return self._exact

    # ----- stepping
    def step(self, command: Command) -> str | None:
        """Apply one step's command (0.1 s of physics) and return the outcome (None while running).

        Raises:
            StrikerWorldError: The episode has ended, or one resource got walk and a turn at once.
        """
        if command.walk and command.turn and self.resources == 1:
            raise StrikerWorldError(
                f"command {command.label} combines two actions, but the world has one resource"
            )
        return self.step_velocity(WALK_SPEED_M_S if command.walk else 0.0, TURN_RATE_RAD_S * command.turn)

    def step_velocity(self, forward: float, yaw_rate: float) -> str | None:
        """Apply a velocity command (m/s along the heading, rad/s) for one control period.

        A command outside the actions' limits (0 .. 0.3 m/s forward: the robot has no backward
        action; +-60 deg/s) is clamped to them, a NaN one read as 0; the first such command of
        an episode is warned about (``RuntimeWarning``), the rest are counted in
        :attr:`clamped_commands`.
        """
        if self._outcome is not None:
            raise StrikerWorldError(
                f"situation {self.situation.name}: the episode has ended ({self._outcome})"
            )
        if not (0.0 <= forward <= WALK_SPEED_M_S and -TURN_RATE_RAD_S <= yaw_rate <= TURN_RATE_RAD_S):
            forward, yaw_rate = self._clamped(forward, yaw_rate)  # NaN fails every comparison
        ctrl = self._ctrl
        layout = self._layout
        ctrl[layout.forward] = forward
        ctrl[layout.lateral] = 0.0
        ctrl[layout.yaw] = yaw_rate
        mujoco.mj_step(self.model, self.data, self._substeps)
        self._steps += 1
        self._update()
        return self._outcome

    def at_rest(self) -> tuple[float, ...] | None:
        """The robot's and the ball's planar positions (raw, metres and radians) while nothing can
        move them any more without a command; None otherwise.

        "Nothing can": the percepts are noise-free, the last command was zero, the ball's
        horizontal and angular velocities are exactly 0 and it touches nothing but the floor, and
        the robot touches nothing. Then no force moves the ball sideways, and the robot's
        remaining velocity only decays (its servos, commanded 0, are pure damping): a position
        that did not change over one step cannot change later. The episode runner uses it to end
        a settled episode early with the record it would have had (``stop_when_settled``).
        """
        if self._rng is not None or self._outcome is not None or self._ctrl.any():
            return None
        v = self._layout.ball_qvel
        qvel = self.data.qvel
        if qvel[v] != 0.0 or qvel[v + 1] != 0.0 or qvel[v + 3 : v + 6].any():
            return None
        ncon = self.data.ncon
        if ncon > 1:
            return None
        if ncon == 1:
            a, b = self.data.contact.geom[0].tolist()
            ball = self._layout.ball_geom
            other = b if a == ball else a if b == ball else -1
            if other < 0 or self.model.geom_type[other] != mujoco.mjtGeom.mjGEOM_PLANE:
                return None
        return (*self._robot, *self._ball)

    def end_as_timeout(self) -> None:
        """End an episode that :meth:`at_rest` showed can only time out, as the step limit would."""
        self._outcome = TIMEOUT

    def _clamped(self, forward: float, yaw_rate: float) -> tuple[float, float]:
        clamped_forward = 0.0 if math.isnan(forward) else min(max(forward, 0.0), WALK_SPEED_M_S)
        clamped_yaw = 0.0 if math.isnan(yaw_rate) else min(max(yaw_rate, -TURN_RATE_RAD_S), TURN_RATE_RAD_S)
        if self.clamped_commands == 0:
            warnings.warn(
                f"situation {self.situation.name} step {self._steps}: command ({forward}, {yaw_rate}) "
                f"outside the actions' limits, clamped to ({clamped_forward}, {clamped_yaw})",
                RuntimeWarning,
                stacklevel=3,
            )
        self.clamped_commands += 1
        return clamped_forward, clamped_yaw

    def _touching_obstacle(self) -> bool:
        # Only called when an obstacle is within _CONTACT_SCAN_GAP_MM of the robot (exact gap).
        ncon = self.data.ncon
        if ncon == 0:
            return False
        robot, obstacles = self._layout.robot_geom, self._obstacle_geoms
        for a, b in self.data.contact.geom[:ncon].tolist():
            if (a == robot and b in obstacles) or (b == robot and a in obstacles):
                return True
        return False

    def _update(self) -> None:
        # Once per command; everything here is plain float arithmetic on one read of the state.
        # The operations (and their order) are exactly those of striker_percepts, so the noise-free
        # percepts are bit-identical to it (tests/core/worlds/test_striker_world.py checks).
        q = self._qpos.tolist()  # a dozen floats: one list is cheaper than two slices
        b, r = self._ball_index, self._robot_index
        bx, by = q[b], q[b + 1]
        x, y, yaw = q[r], q[r + 1], q[r + 2]
        time = self.data.time
        expected = self._time + self._substeps * self._timestep if self._steps else self._time
        if not math.isfinite(bx + by + x + y + yaw) or abs(time - expected) > 1e-6:
            # MuJoCo resets a diverged state (bad qpos, qvel or qacc) to the model's rest pose,
            # time 0, and warns; either way the trajectory is gone. Keep the last good state.
            warning = last_mujoco_warning()
            self.invalid_reason = f"step {self._steps}: the physics state became non-finite (diverged)" + (
                f"; MuJoCo: {warning}" if warning else ""
            )
            self._outcome = INVALID
            return
        self._time = time
        self._ball, self._robot = (bx, by), (x, y, yaw)
        self._ball_mm = (bx * _MM, by * _MM)
        self._pose = (x * _MM, y * _MM, wrap_degrees(math.degrees(yaw)))
        cos, sin = math.cos(yaw), math.sin(yaw)
        self._rotation = (cos, sin)
        dx, dy = bx - x, by - y
        lbx, lby = cos * dx + sin * dy, cos * dy - sin * dx
        dx, dy = _GOAL_X - x, _GOAL_Y - y
        lgx, lgy = cos * dx + sin * dy, cos * dy - sin * dx
        ball_bearing = math.degrees(math.atan2(lby, lbx))
        goal_bearing = math.degrees(math.atan2(lgy, lgx))
        exact: tuple[float, ...] = (
            math.hypot(lbx, lby) * _MM,
            180.0 if ball_bearing == -180.0 else ball_bearing,
            math.hypot(lgx, lgy) * _MM,
            180.0 if goal_bearing == -180.0 else goal_bearing,
        )
        nearest = math.inf
        if self._obstacles:
            near_x = near_y = 0.0
            for ox, oy in self._obstacles:
                dx, dy = ox - x, oy - y
                lox, loy = cos * dx + sin * dy, cos * dy - sin * dx
                distance = math.hypot(lox, loy) * _MM - _CLEARANCE_MM
                if distance < nearest:  # strict: ties go to the first obstacle, as striker_percepts
                    nearest, near_x, near_y = distance, lox, loy
            if self.with_obstacles:
                bearing = math.degrees(math.atan2(near_y, near_x))
                exact += (nearest, 180.0 if bearing == -180.0 else bearing)
        elif self.with_obstacles:
            exact += (NO_OBSTACLE_DISTANCE_MM, NO_OBSTACLE_BEARING_DEG)
        self._exact = exact
        if self._rng is None:
            self._perceived = exact
        else:
            obstacles = [
                (cos * (ox - x) + sin * (oy - y), cos * (oy - y) - sin * (ox - x))
                for ox, oy in self._obstacles
            ]
            normals = self._rng.standard_normal(noise_draw_count(len(obstacles))).tolist()
            self._normals = normals
            self._perceived = striker_percepts(
                (lbx, lby),
                (lgx, lgy),
                obstacles,
                with_obstacles=self.with_obstacles,
                ratio=self.noise_ratio,
                normals=normals,
            )
        # Outcomes (from the ball's centre; a robot-obstacle contact only where one is possible)
        if nearest < _CONTACT_SCAN_GAP_MM and self._touching_obstacle():
            self._outcome = COLLISION
        elif self._avoid_skill and self._avoided():
            self._outcome = SUCCESS
        elif bx > GOAL_LINE_X_M:
            self._outcome = SUCCESS if abs(by) < GOAL_SCORE_HALF_WIDTH_M else OUT
        elif bx < -GOAL_LINE_X_M:
            self._outcome = OWN_GOAL if abs(by) < GOAL_SCORE_HALF_WIDTH_M else OUT
        elif abs(by) > FIELD_HALF_WIDTH_M:
            self._outcome = OUT
        elif self._steps >= self.situation.step_limit:
            self._outcome = TIMEOUT

    def _avoided(self) -> bool:
        # The avoidance skill's demonstration ends once the nearest obstacle is more than 60 deg
        # off the heading or its gap exceeds 1.0 m (exact percepts).
        gap, bearing = self._exact[4], self._exact[5]
        return abs(bearing) > AVOID_DONE_BEARING_DEG or gap > AVOID_DONE_GAP_M * _MM

    # ----- what the simulator node publishes (metres; base_link unless said otherwise)
    def _local(self, px: float, py: float) -> tuple[float, float]:
        x, y, _ = self._robot
        cos, sin = self._rotation
        dx, dy = px - x, py - y
        return (cos * dx + sin * dy, cos * dy - sin * dx)

    def perceived_points(
        self,
    ) -> tuple[tuple[float, float], tuple[float, float], tuple[tuple[float, float], ...]]:
        """What the robot perceives as points in base_link: (ball, goal centre, obstacles).

        Without noise these are the exact positions the percepts come from (so a reader that takes
        distance and bearing of them gets the percepts bit for bit); with noise each is the point
        at its perceived distance and bearing (an obstacle's distance is its gap plus 0.30 m).
        """
        ball, goal = self._local(*self._ball), self._local(*GOAL_CENTRE_M)
        obstacles = tuple(self._local(ox, oy) for ox, oy in self._obstacles)
        if self._rng is None:
            return ball, goal, obstacles
        values = self._perceived
        normals = self._normals
        noisy = []
        for k, (ox, oy) in enumerate(obstacles):
            gap = max(
                0.0,
                (math.hypot(ox, oy) * _MM - _CLEARANCE_MM) * (1.0 + self.noise_ratio * normals[4 + 2 * k]),
            )
            bearing = math.radians(
                math.degrees(math.atan2(oy, ox)) + self.noise_ratio * 90.0 * normals[5 + 2 * k]
            )
            noisy.append(_point(gap + _CLEARANCE_MM, bearing))
        return (
            _point(values[0], math.radians(values[1])),
            _point(values[2], math.radians(values[3])),
            tuple(noisy),
        )

    def odometry(self) -> tuple[float, float, float, float]:
        """The ground-truth pose in /odom's terms: (x m, y m, yaw quaternion z, w with w >= 0)."""
        x, y, yaw = self._robot
        z, w = math.sin(yaw / 2.0), math.cos(yaw / 2.0)
        return (x, y, -z, -w) if w < 0.0 else (x, y, z, w)

    def world_positions(self) -> tuple[tuple[float, float], tuple[tuple[float, float], ...]]:
        """The ball's and the obstacles' centres in the odom frame (metres; ground truth)."""
        return self._ball, self._obstacles

    def obstacle_gaps(self) -> list[float]:
        """Each obstacle's exact gap to the robot (metres; for tests and the avoidance skill)."""
        x, y, _ = self._robot
        return [math.dist((x, y), o) - OBSTACLE_CLEARANCE_M for o in self._obstacles]
