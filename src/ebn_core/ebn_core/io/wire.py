"""The ROS 2 interface as plain values: topic names, message types, frames and conversions.

Pure Python (no rclpy): ``ebn record`` writes bags from these values with rosbags, and the ROS
nodes build their rclpy messages from the same values, so a bag recorded over ROS and one written
offline carry the same topics, types, frames and numbers.

REP 103 at the edge: metres, radians, x forward, y left. The protocol's millimetres and degrees are
converted here and nowhere else.

- ``/ball`` (PointStamped, frame ``base_link``): the perceived ball centre.
- ``/obstacles`` (PoseArray, frame ``base_link``): the perceived obstacle centres (identity
  orientation), published (possibly empty) every step.
- ``/odom`` (Odometry, frame ``odom``, child ``base_link``): the ground-truth pose.
- ``/cmd_vel`` (TwistStamped, frame ``base_link``): linear.x walk, angular.z turn; header.stamp is
  the stamp of the percepts the command answers.
- ``/sim/episode`` (DiagnosticStatus): key-values describing the situation at its start and the
  outcome at its end (:func:`episode_start_values`, :func:`episode_end_values`).
- the striker world (MuJoCo) adds ``/goal`` (PointStamped, ``base_link``: the perceived centre of
  the attacked goal, 0.25 m behind its mouth) and ``/sim/ball_truth`` (PointStamped, ``odom``: the
  ball's ground-truth centre; the ball rolls), recorded in a demonstration's bag when present.

All messages of one step carry the step's stamp (sim time, :func:`step_stamp_ns`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Final

from ebn_core.worlds.actions import Command
from ebn_core.worlds.demonstration import OUTCOMES, SKILLS, Pose, Situation
from ebn_core.worlds.protocol import STEP_PERIOD_S, TURN_STEP_DEG, WALK_STEP_MM

BALL_TOPIC: Final = "/ball"
OBSTACLES_TOPIC: Final = "/obstacles"
ODOM_TOPIC: Final = "/odom"
CMD_VEL_TOPIC: Final = "/cmd_vel"
EPISODE_TOPIC: Final = "/sim/episode"
MARKERS_TOPIC: Final = "/sim/markers"
JOY_TOPIC: Final = "/joy"
STATUS_TOPIC: Final = "/ebn/status"
CLOCK_TOPIC: Final = "/clock"
GOAL_TOPIC: Final = "/goal"  # the striker world's goal centre (base_link)
BALL_TRUTH_TOPIC: Final = "/sim/ball_truth"  # the striker world's ball ground truth (odom)

POINT_STAMPED_TYPE: Final = "geometry_msgs/msg/PointStamped"
POSE_ARRAY_TYPE: Final = "geometry_msgs/msg/PoseArray"
ODOMETRY_TYPE: Final = "nav_msgs/msg/Odometry"
TWIST_STAMPED_TYPE: Final = "geometry_msgs/msg/TwistStamped"
TWIST_TYPE: Final = "geometry_msgs/msg/Twist"
DIAGNOSTIC_STATUS_TYPE: Final = "diagnostic_msgs/msg/DiagnosticStatus"
DIAGNOSTIC_ARRAY_TYPE: Final = "diagnostic_msgs/msg/DiagnosticArray"
MARKER_ARRAY_TYPE: Final = "visualization_msgs/msg/MarkerArray"
JOY_TYPE: Final = "sensor_msgs/msg/Joy"
CLOCK_TYPE: Final = "rosgraph_msgs/msg/Clock"

BASE_FRAME: Final = "base_link"
ODOM_FRAME: Final = "odom"

# The topics of one demonstration bag, in the order a step publishes them.
RECORDED_TOPICS: Final = {
    EPISODE_TOPIC: DIAGNOSTIC_STATUS_TYPE,
    ODOM_TOPIC: ODOMETRY_TYPE,
    BALL_TOPIC: POINT_STAMPED_TYPE,
    OBSTACLES_TOPIC: POSE_ARRAY_TYPE,
    CMD_VEL_TOPIC: TWIST_STAMPED_TYPE,
}
# Recorded beside them where a world publishes them (the striker's): a bag gets their connections
# with their first message, so a paper world's bag is unchanged.
OPTIONAL_RECORDED_TOPICS: Final = {
    GOAL_TOPIC: POINT_STAMPED_TYPE,
    BALL_TRUTH_TOPIC: POINT_STAMPED_TYPE,
}

# Sim time: one step lasts STEP_PERIOD_S; an offline episode starts at 1 s (a zero stamp often
# means "unset" in ROS tools).
STEP_PERIOD_NS: Final = round(STEP_PERIOD_S * 1e9)
EPISODE_START_NS: Final = 1_000_000_000
# A ROS run lays its episodes on sim time: episode e (the e-th situation one sim process runs)
# starts at EPISODE_START_NS + e * EPISODE_SPAN_NS, longer than any episode (300 steps of 0.1 s), so
# every message's stamp names its episode and step.
EPISODE_SPAN_NS: Final = 1000 * 1_000_000_000

# Velocities that perform one action within one step period.
WALK_SPEED_M_S: Final = WALK_STEP_MM / 1000.0 / STEP_PERIOD_S
TURN_RATE_RAD_S: Final = math.radians(TURN_STEP_DEG) / STEP_PERIOD_S

EPISODE_STATUS_NAME: Final = "sim/episode"
EPISODE_HARDWARE_ID: Final = "ebn_sim"
EPISODE_START: Final = "start"
EPISODE_END: Final = "end"
FIRST_STAMP_KEY: Final = "first_stamp_ns"  # an episode start's step-0 stamp
# An episode start's tick period, written only where no simulator stamps the steps (a teaching
# session on a robot, ebn_core.teaching.robot): step k is the tick first + k * period, each
# source's latest message received by then its percepts. The simulator never writes it.
STEP_PERIOD_KEY: Final = "step_period_ns"
# An episode start's real-time rate (steps per second of the wall clock), written by the sim only
# when it steps in real time for a person: a person's reaction, which the learner estimates in
# steps, is reported in seconds at it. Steps in lockstep have no wall-clock rate: none is written.
REALTIME_RATE_KEY: Final = "rate_hz"
# Situations of a teaching session on a robot: their skill is the skill file's name, not a world's.
ROBOT_EXPERIMENT: Final = "robot"
DIAGNOSTIC_OK: Final = 0


class TopicsError(ValueError):
    """A message's values cannot be turned into the project's data (the reason names the key)."""


def _world_skills() -> tuple[str, ...]:
    """Every skill a registered world's situation sets teach (the paper's, the striker's, ...)."""
    from ebn_core.worlds.registry import WorldRegistryError, skills

    try:
        return (*SKILLS, *(skill for skill in skills() if skill not in SKILLS))
    except WorldRegistryError as error:
        raise TopicsError(f"episode key 'skill': the registered worlds cannot be loaded ({error})") from None


def twist_from_command(command: Command) -> tuple[float, float]:
    """(linear.x m/s, angular.z rad/s) that perform ``command`` within one step period."""
    return (WALK_SPEED_M_S if command.walk else 0.0, TURN_RATE_RAD_S * command.turn)


def command_from_twist(linear_x: float, angular_z: float, *, resources: int = 2) -> Command:
    """The discrete command of a velocity, decoded by sign (a gamepad's values map too).

    linear.x > 0 walks (there is no walking backwards); angular.z > 0 turns left, < 0 right. With
    one resource a velocity that asks for both keeps the larger one relative to its full speed.
    NaN components count as zero.
    """
    walk = linear_x > 0.0
    turn = 1 if angular_z > 0.0 else -1 if angular_z < 0.0 else 0
    if resources == 1 and walk and turn:
        if abs(angular_z) / TURN_RATE_RAD_S > linear_x / WALK_SPEED_M_S:
            walk = False
        else:
            turn = 0
    return Command(walk=walk, turn=turn)


def step_stamp_ns(step: int, start_ns: int = EPISODE_START_NS) -> int:
    """The sim-time stamp (ns) of a step of an episode that started at ``start_ns``."""
    return start_ns + step * STEP_PERIOD_NS


def step_from_stamp(stamp_ns: int, start_ns: int = EPISODE_START_NS) -> int:
    """Inverse of :func:`step_stamp_ns` (rounded to the nearest step)."""
    return round((stamp_ns - start_ns) / STEP_PERIOD_NS)


def stamp_to_sec_nanosec(stamp_ns: int) -> tuple[int, int]:
    """A stamp in ns as builtin_interfaces/Time (sec, nanosec)."""
    sec, nanosec = divmod(stamp_ns, 1_000_000_000)
    return int(sec), int(nanosec)


def stamp_from_sec_nanosec(sec: int, nanosec: int) -> int:
    """A builtin_interfaces/Time as ns."""
    return int(sec) * 1_000_000_000 + int(nanosec)


def _situation_values(situation: Situation, resources: int) -> list[tuple[str, str]]:
    obstacles = ";".join(f"{x!r},{y!r}" for x, y in situation.obstacles)
    return [
        ("experiment", situation.experiment),
        ("split", situation.split),
        ("seed", str(situation.seed)),
        ("index", str(situation.index)),
        ("robot_x_mm", repr(float(situation.robot.x))),
        ("robot_y_mm", repr(float(situation.robot.y))),
        ("robot_heading_deg", repr(float(situation.robot.heading))),
        ("ball_x_mm", repr(float(situation.ball[0]))),
        ("ball_y_mm", repr(float(situation.ball[1]))),
        ("obstacles_mm", obstacles),
        ("skill", situation.skill),
        ("step_limit", str(situation.step_limit)),
        ("noise_ratio", repr(float(situation.noise_ratio))),
        ("resources", str(resources)),
    ]


def episode_start_values(
    situation: Situation,
    *,
    resources: int = 1,
    first_stamp: int | None = None,
    rate_hz: float | None = None,
) -> list[tuple[str, str]]:
    """The /sim/episode key-values at a situation's start (floats exact through ``repr``).

    ``first_stamp``: the stamp (ns) of the episode's step 0, so a listener (the executor) knows from
    which percepts on the new episode runs without knowing how the source lays out its time.
    ``rate_hz``: the real-time rate the episode is stepped at (:data:`REALTIME_RATE_KEY`), if any.
    """
    values = [("event", EPISODE_START), *_situation_values(situation, resources)]
    if first_stamp is not None:
        values.append((FIRST_STAMP_KEY, str(first_stamp)))
    if rate_hz is not None:
        values.append((REALTIME_RATE_KEY, repr(float(rate_hz))))
    return values


def episode_rate(values: Mapping[str, str] | Iterable[tuple[str, str]]) -> float | None:
    """The steps per second of wall-clock time an episode start names: the sim's real-time rate
    (:data:`REALTIME_RATE_KEY`), else a robot's tick period (:data:`STEP_PERIOD_KEY`); None in
    lockstep or where the value is not a positive number."""
    mapping = _as_mapping(values)
    try:
        rate = float(mapping.get(REALTIME_RATE_KEY, "nan"))
    except ValueError:
        rate = math.nan
    if math.isfinite(rate) and rate > 0:
        return rate
    period = episode_step_period(mapping)
    return None if period is None else 1e9 / period


def episode_first_stamp(values: Mapping[str, str] | Iterable[tuple[str, str]]) -> int | None:
    """The first stamp an episode start names (see :func:`episode_start_values`), None if none."""
    text = _as_mapping(values).get(FIRST_STAMP_KEY, "")
    return int(text) if text.isdigit() else None


def episode_step_period(values: Mapping[str, str] | Iterable[tuple[str, str]]) -> int | None:
    """The tick period an episode start names (a robot's, :data:`STEP_PERIOD_KEY`), None if none."""
    text = _as_mapping(values).get(STEP_PERIOD_KEY, "")
    return int(text) if text.isdigit() and int(text) > 0 else None


def episode_end_values(
    situation: Situation, outcome: str, steps: int, *, resources: int = 1
) -> list[tuple[str, str]]:
    """The /sim/episode key-values at a situation's end: the situation again, outcome and steps."""
    return [
        ("event", EPISODE_END),
        *_situation_values(situation, resources),
        ("outcome", outcome),
        ("steps", str(steps)),
    ]


def _as_mapping(values: Mapping[str, str] | Iterable[tuple[str, str]]) -> dict[str, str]:
    return dict(values.items()) if isinstance(values, Mapping) else dict(values)


def _get(values: Mapping[str, str], key: str) -> str:
    try:
        return values[key]
    except KeyError:
        raise TopicsError(f"episode key-values have no {key!r}") from None


def _number(values: Mapping[str, str], key: str, kind: type[float] | type[int]) -> float:
    text = _get(values, key)
    try:
        return kind(text)
    except ValueError:
        raise TopicsError(f"episode key {key!r} is not a number: {text!r}") from None


def situation_from_values(values: Mapping[str, str] | Iterable[tuple[str, str]]) -> Situation:
    """The situation described by /sim/episode key-values (start or end).

    Raises:
        TopicsError: A key is missing or malformed (the message names it).
    """
    kv = _as_mapping(values)
    obstacles: list[tuple[float, float]] = []
    text = _get(kv, "obstacles_mm").strip()
    if text:
        for item in text.split(";"):
            try:
                x_text, y_text = item.split(",")
                obstacles.append((float(x_text), float(y_text)))
            except ValueError:
                raise TopicsError(f"episode key 'obstacles_mm' has a malformed entry {item!r}") from None
    skill = _get(kv, "skill")
    if skill not in SKILLS and kv.get("experiment") != ROBOT_EXPERIMENT:
        known = _world_skills()
        if skill not in known:
            raise TopicsError(f"episode key 'skill' is {skill!r}, expected one of {', '.join(known)}")
    return Situation(
        experiment=_get(kv, "experiment"),
        split=_get(kv, "split"),
        index=int(_number(kv, "index", int)),
        seed=int(_number(kv, "seed", int)),
        robot=Pose(
            _number(kv, "robot_x_mm", float),
            _number(kv, "robot_y_mm", float),
            _number(kv, "robot_heading_deg", float),
        ),
        ball=(_number(kv, "ball_x_mm", float), _number(kv, "ball_y_mm", float)),
        obstacles=tuple(obstacles),
        skill=skill,
        step_limit=int(_number(kv, "step_limit", int)),
        noise_ratio=_number(kv, "noise_ratio", float),
    )


def outcome_from_values(values: Mapping[str, str] | Iterable[tuple[str, str]]) -> str | None:
    """The outcome of /sim/episode end key-values, or None for start values.

    Raises:
        TopicsError: The outcome is not one of the protocol's.
    """
    kv = _as_mapping(values)
    outcome = kv.get("outcome")
    if outcome is not None and outcome not in OUTCOMES:
        raise TopicsError(f"episode key 'outcome' is {outcome!r}, expected one of {', '.join(OUTCOMES)}")
    return outcome


def resources_from_values(values: Mapping[str, str] | Iterable[tuple[str, str]], default: int = 1) -> int:
    """The resources of /sim/episode key-values (``default`` when absent)."""
    kv = _as_mapping(values)
    return int(_number(kv, "resources", int)) if "resources" in kv else default


def obstacle_values(obstacles: Sequence[tuple[float, float]]) -> list[tuple[float, float, float]]:
    """PoseArray positions (x, y, z) of base_link obstacle centres (metres)."""
    return [(x, y, 0.0) for x, y in obstacles]


def episode_start_ns(episode: int) -> int:
    """The sim-time stamp (ns) of step 0 of the ``episode``-th situation of a ROS run."""
    return EPISODE_START_NS + episode * EPISODE_SPAN_NS


def episode_of_stamp(stamp: int) -> int:
    """Which episode of a ROS run a stamp belongs to."""
    return max(0, (stamp - EPISODE_START_NS) // EPISODE_SPAN_NS)


def cdr_header_stamp(raw: bytes) -> int:
    """``header.stamp`` (ns) of a CDR-serialized stamped message (the first field after the
    4-byte encapsulation header, little or big endian), without decoding the rest."""
    if len(raw) < 12:
        raise ValueError(f"a CDR message of {len(raw)} bytes has no header")
    little = raw[1] in (0x01, 0x03)
    sec = int.from_bytes(raw[4:8], "little" if little else "big", signed=True)
    nanosec = int.from_bytes(raw[8:12], "little" if little else "big")
    return stamp_from_sec_nanosec(sec, nanosec)
