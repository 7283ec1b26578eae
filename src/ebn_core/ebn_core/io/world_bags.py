"""Any registered world's demonstration as a rosbag2 bag, laid out as the teach node records it.

The record (:class:`~ebn_core.worlds.demonstration.Demonstration`) keeps percepts, commands and
poses; a bag holds what the sim node published in each step. So the world runs the demonstration
again (its situation, its commands, its seed as the noise seed) and each step is written as the
sim publishes it (:meth:`ebn_core.worlds.registry.World.perceive`): the world's own point topics
(the striker's ``/sim/ball_truth`` and ``/goal``), ``/odom``, ``/ball``, ``/obstacles``, the step's
``/cmd_vel``, and ``/sim/episode`` at the start and the end. The replayed percepts and poses must
come out bit-identical, else the demonstration was not made by this world.
:func:`ebn_core.io.bags.write_demonstration_bag` is this writer with the demonstration's own world.
"""

from __future__ import annotations

import contextlib
import shutil
from pathlib import Path
from typing import Any

import numpy as np

from ebn_core.io.bags import (
    BagError,
    DemonstrationBagWriter,
    demonstration_bag_name,
    fresh_bag_path,
    typestore,
    write_failure,
)
from ebn_core.io.wire import (
    POINT_STAMPED_TYPE,
    episode_end_values,
    episode_start_values,
    stamp_to_sec_nanosec,
    step_stamp_ns,
)
from ebn_core.worlds.demonstration import Demonstration
from ebn_core.worlds.registry import SCRIPTED, Perceived, World


def replay_steps(
    world: World, demonstration: Demonstration
) -> list[tuple[tuple[float, float, float, float], Perceived]]:
    """Each step's odometry and percepts as the sim publishes them, from the world run again.

    Raises:
        BagError: A step's percepts or pose, or the outcome, differ from the record's.
    """
    situation = demonstration.situation
    try:
        episode = world.start(situation, noise_seed=demonstration.seed, resources=demonstration.resources)
    except ValueError as error:
        raise BagError(
            f"demonstration {situation.name}: the {world.name} world refuses it ({error})"
        ) from None
    steps = []
    for step in range(demonstration.steps + 1):
        pose = episode.pose
        if not (
            np.array_equal(np.array(episode.percept_values()), demonstration.percepts[step])
            and np.array_equal(np.array((pose.x, pose.y, pose.heading)), demonstration.poses[step])
        ):
            raise BagError(
                f"demonstration {situation.name}: step {step} does not follow from its situation and "
                f"commands in the {world.name} world (recorded with other noise, or exact percepts?)"
            )
        steps.append((episode.odometry(), world.perceive(episode)))
        if step < demonstration.steps:
            episode.step(demonstration.commands[step])
    if episode.outcome != demonstration.outcome:
        raise BagError(
            f"demonstration {situation.name}: replay ends in {episode.outcome}, not {demonstration.outcome}"
        )
    return steps


def _point_message(stamp_ns: int, point: tuple[float, float], frame: str) -> Any:
    types = typestore().types
    sec, nanosec = stamp_to_sec_nanosec(stamp_ns)
    header = types["std_msgs/msg/Header"](
        stamp=types["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec), frame_id=frame
    )
    return types["geometry_msgs/msg/PointStamped"](
        header=header, point=types["geometry_msgs/msg/Point"](x=float(point[0]), y=float(point[1]), z=0.0)
    )


def write_world_bag(
    world: World,
    demonstration: Demonstration,
    directory: str | Path,
    *,
    teacher: str = SCRIPTED,
    name: str | None = None,
    skill: str | None = None,
) -> Path:
    """Write one demonstration of ``world`` as a new bag directory under ``directory``; its path.

    The name is :func:`~ebn_core.io.bags.demonstration_bag_name` (or ``name``), with a numeric
    suffix when taken: an existing bag is never overwritten; a failed write leaves nothing.
    ``skill``: the skill the bag says it holds (default the demonstration's: its situation's), as
    the teach node started with ``skill:=FILE`` labels what it records.

    Raises:
        BagError: The world does not reproduce the demonstration, or the bag cannot be made.
    """
    steps = replay_steps(world, demonstration)
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    path = fresh_bag_path(directory, name or demonstration_bag_name(demonstration))
    situation, resources = demonstration.situation, demonstration.resources
    writer: DemonstrationBagWriter | None = None
    try:
        writer = DemonstrationBagWriter(
            path,
            skill=demonstration.skill if skill is None else skill,
            seed=demonstration.seed,
            resources=resources,
            teacher=teacher,
            metadata=demonstration.metadata,
        )
        writer.add_episode(step_stamp_ns(0), episode_start_values(situation, resources=resources))
        store = typestore()
        for step, (odometry, perceived) in enumerate(steps):
            stamp = step_stamp_ns(step)
            for topic, (point, frame) in perceived.extra.items():
                message = _point_message(stamp, point, frame)
                writer.add_raw(topic, store.serialize_cdr(message, POINT_STAMPED_TYPE), stamp)
            writer.add_step(stamp, odometry=odometry, ball=perceived.ball, obstacles=perceived.obstacles)
            if step < demonstration.steps:
                writer.add_command(stamp, demonstration.commands[step])
        writer.add_episode(
            step_stamp_ns(demonstration.steps),
            episode_end_values(situation, demonstration.outcome, demonstration.steps, resources=resources),
        )
        writer.close()
    except BaseException as error:
        # an interrupted write of a demonstration we hold in full leaves nothing behind: the bag
        # is closed (so rosbags releases the file) and removed; the caller can write it again
        if writer is not None:
            with contextlib.suppress(Exception):
                writer.close()
        shutil.rmtree(path, ignore_errors=True)
        if isinstance(error, Exception) and not isinstance(error, BagError):
            raise write_failure(path, error) from None
        raise
    return path
