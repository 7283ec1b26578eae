"""The striker world's MuJoCo model: the shipped MJCF file, loaded and checked once per process.

The model file (``ebn_core/data/striker/field.xml``) is package data, readable and commented. The
world needs some of its elements by name (the ball, the robot, its joints and actuators, the
obstacle geoms, the goals' geoms); :func:`load_model` checks they exist and that the physics
step respects the protocol, so a broken or foreign file fails with one line naming the file and
the element, not somewhere inside an episode.

A world with k obstacles runs the file compiled without the obstacle bodies it does not use
(``load_model(obstacles=k)``): a parked obstacle never touches anything, but MuJoCo still carries
each body through kinematics and the broad phase (the five cost ~9 % of a step without
obstacles). The trajectories are the same bit for bit as with the parked bodies
(tests/core/worlds/test_striker_world.py checks).
"""

from __future__ import annotations

import ctypes
import functools
import weakref
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Final

import mujoco

from ebn_core.worlds.striker.protocol import MAX_OBSTACLES, PHYSICS_TIMESTEP_S

MODEL_FILE: Final = "field.xml"
BODIES: Final = ("ball", "robot", *(f"obstacle{k}" for k in range(MAX_OBSTACLES)))
JOINTS: Final = ("ball", "robot_x", "robot_y", "robot_yaw")
ACTUATORS: Final = ("forward", "lateral", "yaw")
GEOMS: Final = ("floor", "ball", "robot", *(f"obstacle{k}" for k in range(MAX_OBSTACLES)))


class StrikerModelError(ValueError):
    """A model file that does not load or lacks what the striker world needs."""


@dataclass(frozen=True)
class ModelLayout:
    """Where the world finds its state in ``qpos`` / ``qvel`` / ``ctrl`` and its geoms by id."""

    ball_qpos: int  # x, y, z, qw, qx, qy, qz of the ball's free joint
    ball_qvel: int
    robot_qpos: int  # x, y, yaw (the three joints are consecutive)
    robot_qvel: int
    forward: int
    lateral: int
    yaw: int
    robot_geom: int
    ball_geom: int
    obstacle_geoms: tuple[int, ...]
    obstacle_mocaps: tuple[int, ...]  # rows of data.mocap_pos


_last_warning: list[str] = []


def _on_mujoco_warning(message: str) -> None:
    # MuJoCo's default prints the warning and appends it to MUJOCO_LOG.TXT in the working folder;
    # the world reports a diverged episode itself (outcome ``invalid``), so keep the text only.
    _last_warning[:] = [" ".join(str(message).split())]


def last_mujoco_warning(*, clear: bool = False) -> str | None:
    """The text of MuJoCo's last warning in this process (None before any); ``clear`` forgets it."""
    text = _last_warning[0] if _last_warning else None
    if clear:
        _last_warning.clear()
    return text


@functools.cache
def switch_off_profiling_timers() -> bool:
    """Switch MuJoCo's profiling timers off in this process; True if they are off now.

    MuJoCo times every stage of a step into ``MjData.timer`` while its global ``mjcb_time`` is
    set, reading a clock twice per stage. The Python bindings set it to a clock of their own
    when they load (``mujoco.get_mjcb_time()`` still says None, and ``set_mjcb_time(None)`` leaves
    that clock in place): on the striker model those reads were ~18 % of MuJoCo's time on the
    teacher's episodes here. Nothing in this project reads ``MjData.timer``, so the C global is set
    to NULL, MuJoCo's own "no timer" (each stage then skips its reads; the physics is the same).
    Where the library cannot be found this does nothing (speed only).
    """
    folder = Path(mujoco.__file__).parent
    names = [*folder.glob("libmujoco.so*"), *folder.glob("libmujoco*.dylib"), *folder.glob("mujoco.dll")]
    for name in names:
        try:
            slot = ctypes.c_void_p.in_dll(ctypes.CDLL(str(name)), "mjcb_time")
        except (OSError, ValueError):
            continue
        slot.value = None
        return True
    return False


@functools.cache
def default_model_path() -> Path:
    """The path of the shipped model file."""
    return Path(str(resources.files("ebn_core") / "data" / "striker" / MODEL_FILE))


def _id(model: mujoco.MjModel, kind: mujoco.mjtObj, name: str, source: str) -> int:
    index = int(mujoco.mj_name2id(model, kind, name))
    if index < 0:
        label = str(kind).split(".")[-1].removeprefix("mjOBJ_").lower()
        raise StrikerModelError(f"{source}: the model has no {label} named {name!r}")
    return index


def layout_of(model: mujoco.MjModel, source: str = "model", obstacles: int = MAX_OBSTACLES) -> ModelLayout:
    """Check the named elements the world needs and return where they are.

    ``obstacles``: how many obstacle bodies (``obstacle0`` on) the model must have and the layout
    lists.

    Raises:
        StrikerModelError: An element is missing, or the physics step exceeds the protocol's 5 ms.
    """
    kept = [f"obstacle{k}" for k in range(obstacles)]
    bodies = {name: _id(model, mujoco.mjtObj.mjOBJ_BODY, name, source) for name in (*BODIES[:2], *kept)}
    mocaps = tuple(int(model.body_mocapid[bodies[name]]) for name in kept)
    if mocaps and min(mocaps) < 0:
        raise StrikerModelError(f"{source}: the obstacle bodies must be mocap bodies")
    joints = {name: _id(model, mujoco.mjtObj.mjOBJ_JOINT, name, source) for name in JOINTS}
    actuators = {name: _id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, name, source) for name in ACTUATORS}
    geoms = {name: _id(model, mujoco.mjtObj.mjOBJ_GEOM, name, source) for name in (*GEOMS[:3], *kept)}
    if model.jnt_type[joints["ball"]] != mujoco.mjtJoint.mjJNT_FREE:
        raise StrikerModelError(f"{source}: joint 'ball' must be a free joint")
    robot = [int(model.jnt_qposadr[joints[name]]) for name in ("robot_x", "robot_y", "robot_yaw")]
    if robot != [robot[0], robot[0] + 1, robot[0] + 2]:
        raise StrikerModelError(f"{source}: joints robot_x, robot_y, robot_yaw must be consecutive")
    if not 0.0 < float(model.opt.timestep) <= PHYSICS_TIMESTEP_S:
        raise StrikerModelError(
            f"{source}: option timestep {model.opt.timestep:g} s; "
            f"the protocol allows at most {PHYSICS_TIMESTEP_S} s"
        )
    return ModelLayout(
        ball_qpos=int(model.jnt_qposadr[joints["ball"]]),
        ball_qvel=int(model.jnt_dofadr[joints["ball"]]),
        robot_qpos=robot[0],
        robot_qvel=int(model.jnt_dofadr[joints["robot_x"]]),
        forward=actuators["forward"],
        lateral=actuators["lateral"],
        yaw=actuators["yaw"],
        robot_geom=geoms["robot"],
        ball_geom=geoms["ball"],
        obstacle_geoms=tuple(geoms[name] for name in kept),
        obstacle_mocaps=mocaps,
    )


def load_model(
    path: Path | str | None = None, *, obstacles: int = MAX_OBSTACLES
) -> tuple[mujoco.MjModel, ModelLayout]:
    """Load (and check) a striker model file; the shipped one by default.

    The model is compiled once per file, obstacle count and process and shared: worlds never
    change it (the obstacles are mocap bodies, placed in each world's own ``MjData``).

    Args:
        path: The model file.
        obstacles: Keep only the first this many obstacle bodies (0 .. 5); the file must have
            all five whatever this says.

    Raises:
        StrikerModelError: The file does not exist, does not parse, or lacks a named element.
    """
    if not 0 <= obstacles <= MAX_OBSTACLES:
        raise StrikerModelError(f"obstacles must be 0 .. {MAX_OBSTACLES}, not {obstacles!r}")
    source = Path(path) if path is not None else default_model_path()
    return _compiled(str(source), obstacles)


_free_data: dict[int, list[mujoco.MjData]] = {}


def borrow_data(model: mujoco.MjModel, owner: object) -> mujoco.MjData:
    """An ``MjData`` of ``model`` in its reset state, lent to ``owner`` until it is collected.

    Allocating an ``MjData`` costs milliseconds (its arena and the bindings' views), as much as
    a few dozen control steps; a world borrows one kept from an earlier world of this process
    instead and resets it (``mj_resetData``: every field as a fresh ``MjData``'s, so trajectories
    are the same as with a new one; tests/core/worlds/test_striker_world.py checks).
    """
    free = _free_data.setdefault(id(model), [])
    try:
        data = free.pop()
        mujoco.mj_resetData(model, data)
    except IndexError:
        data = mujoco.MjData(model)
    weakref.finalize(owner, free.append, data)
    return data


@functools.lru_cache(maxsize=48)
def _compiled(path: str, obstacles: int) -> tuple[mujoco.MjModel, ModelLayout]:
    # Compiling the XML takes a few milliseconds; copying a compiled model a few microseconds.
    if obstacles < MAX_OBSTACLES:
        _compiled(path, MAX_OBSTACLES)  # the whole file loads and has every named element
        spec = mujoco.MjSpec.from_file(path)
        for k in range(obstacles, MAX_OBSTACLES):
            spec.delete(spec.body(f"obstacle{k}"))
        model = spec.compile()
        return model, layout_of(model, path, obstacles)
    mujoco.set_mju_user_warning(_on_mujoco_warning)
    switch_off_profiling_timers()
    if not Path(path).is_file():
        raise StrikerModelError(f"{path}: no such model file")
    try:
        model = mujoco.MjModel.from_xml_path(path)
    except ValueError as error:  # mujoco reports XML and compile errors as ValueError
        message = " ".join(str(error).split())
        raise StrikerModelError(f"{path}: does not load: {message}") from None
    return model, layout_of(model, path)
