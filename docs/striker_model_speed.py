"""MuJoCo's own cost of the striker model and of variants of it, on the teacher's episodes.

Usage: python docs/striker_model_speed.py [EPISODES] [ROUNDS] [VARIANT,...]

For the shipped model (``field.xml``) and each variant (the shipped file with one option
changed, written to a temporary file), the teacher runs on the first EPISODES test situations
(default 30) without obstacles and with 5, on that model; then each model replays its own
episodes' commands in a bare ``mujoco.mj_step(model, data, 20)`` loop (what ``ebn bench sim``
calls bare), all models interleaved episode by episode in a shuffled order, ROUNDS times
(default 3). A variant that keeps all five obstacle bodies (parked off the field when unused,
as every world did before) replays the episodes of its model without them: the same
trajectories bit for bit; one with the timers on replays with the bindings' profiling clock
in MuJoCo's ``mjcb_time``, as before the world switched it off. Printed per model:
microseconds of CPU time per 0.1 s command (per episode the best round, summed), the ratio to
the first model's, and the teacher's successes.
On a shared machine read the ratios: every model ran under the same load.
"""

from __future__ import annotations

import argparse
import ctypes
import random
import tempfile
import time
from pathlib import Path
from typing import Any

import mujoco

from ebn_core.worlds.demonstration import SUCCESS
from ebn_core.worlds.striker.model import default_model_path, load_model
from ebn_core.worlds.striker.protocol import TURN_RATE_RAD_S, WALK_SPEED_M_S
from ebn_core.worlds.striker.scenarios import TEST, striker_situations
from ebn_core.worlds.striker.teacher import StrikerTeacher
from ebn_core.worlds.striker.world import StrikerWorld
from ebn_core.worlds.teacher import teacher_seed

SHIPPED_OPTION = '<option timestep="0.005" integrator="Euler" cone="pyramidal">'
SHIPPED_FLAGS = '<flag energy="disable" midphase="disable" sleep="enable"/>'
# a variant with this change keeps all five obstacle bodies, parked, as the model did before
ALL_BODIES = "<all obstacle bodies>"
# a variant with this change replays with MuJoCo's profiling timers on (the bindings' clock)
TIMERS_ON = "<timers on>"
# name -> (text in field.xml, its replacement)
VARIANTS: dict[str, list[tuple[str, str]]] = {
    "shipped": [],
    "before (main 9a88b31)": [
        ('integrator="Euler"', 'integrator="implicitfast"'),
        (' sleep="enable"', ""),
        (ALL_BODIES, ""),
        (TIMERS_ON, ""),
    ],
    "timers on": [(TIMERS_ON, "")],
    "5 obstacle bodies": [(ALL_BODIES, "")],
    "no sleep": [(' sleep="enable"', "")],
    "implicitfast": [('integrator="Euler"', 'integrator="implicitfast"')],
    "elliptic cone": [('cone="pyramidal"', 'cone="elliptic"')],
    "CG solver": [('cone="pyramidal"', 'cone="pyramidal" solver="CG"')],
    "10 iterations": [('cone="pyramidal"', 'cone="pyramidal" iterations="10" ls_iterations="10"')],
    "no islands": [(' sleep="enable"', ' sleep="enable" island="disable"')],
}

Episode = tuple[Any, Any, list[tuple[float, float]], bool]


def variant_file(changes: list[tuple[str, str]], folder: Path, name: str) -> Path:
    """The shipped model file with ``changes`` applied, written into ``folder``."""
    text = default_model_path().read_text()
    if SHIPPED_OPTION not in text or SHIPPED_FLAGS not in text:
        raise SystemExit("field.xml's <option> changed: update this script's variants")
    for old, new in changes:
        text = text.replace(old, new) if old not in (ALL_BODIES, TIMERS_ON) else text
    path = folder / f"{abs(hash(name))}.xml"
    path.write_text(text)
    return path


def teacher_episodes(path: Path, count: int, obstacles: int) -> list[Episode]:
    """The teacher's episodes on the model at ``path``: start state, controls, success."""
    recorded = []
    for situation in striker_situations(TEST, count=count, obstacles=obstacles):
        teacher = StrikerTeacher(seed=teacher_seed(1, situation.index), skill=situation.skill)
        teacher.reset(situation)
        world = StrikerWorld(situation, model_path=str(path))
        start = (world.data.qpos.copy(), world.data.mocap_pos.copy())
        controls = []
        while not world.done:
            command = teacher(world.exact_percept_values(), pose=world.pose_values)
            controls.append((WALK_SPEED_M_S if command.walk else 0.0, TURN_RATE_RAD_S * command.turn))
            world.step(command)
        recorded.append((*start, controls, world.outcome == SUCCESS))
    return recorded


def timer_slot() -> tuple[ctypes.c_void_p, int | None]:
    """MuJoCo's global ``mjcb_time`` and the bindings' clock in it (read before any model loads)."""
    library = next(Path(mujoco.__file__).parent.glob("libmujoco.so*"), None)
    if library is None:
        raise SystemExit("libmujoco.so not found: the timer variants need it (Linux)")
    slot = ctypes.c_void_p.in_dll(ctypes.CDLL(str(library)), "mjcb_time")
    if slot.value is None:
        raise SystemExit("MuJoCo's mjcb_time is already NULL: read it before any striker model loads")
    return slot, slot.value


SLOT, BINDINGS_CLOCK = timer_slot()


def replay(
    model: mujoco.MjModel, data: mujoco.MjData, episode: Episode, forward: int, yaw: int, clock: int | None
) -> int:
    """Nanoseconds of CPU time of a bare mj_step loop over one episode's commands.

    ``clock``: the profiling timer for the loop (None: off, as in the world).
    """
    SLOT.value = clock
    qpos, mocap, controls, _ = episode
    mujoco.mj_resetData(model, data)
    data.qpos[:] = qpos
    data.mocap_pos[: len(mocap)] = mocap  # any further (parked) bodies stay where reset put them
    mujoco.mj_forward(model, data)
    ctrl = data.ctrl
    start = time.process_time_ns()
    for speed, rate in controls:
        ctrl[forward] = speed
        ctrl[yaw] = rate
        mujoco.mj_step(model, data, 20)
    spent = time.process_time_ns() - start
    SLOT.value = None
    return spent


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("episodes", nargs="?", type=int, default=30, help="teacher episodes (default 30)")
    parser.add_argument("rounds", nargs="?", type=int, default=3, help="replays per episode (default 3)")
    parser.add_argument(
        "variants", nargs="?", default=",".join(VARIANTS), help="comma-separated, of: " + ", ".join(VARIANTS)
    )
    arguments = parser.parse_args()
    count, rounds = arguments.episodes, arguments.rounds
    names = arguments.variants.split(",")
    order = random.Random(0)
    with tempfile.TemporaryDirectory() as folder:
        paths = {name: variant_file(VARIANTS[name], Path(folder), name) for name in names}
        for obstacles in (0, 5):
            # the model the worlds run: without the obstacle bodies they do not use
            models = {
                name: load_model(path, obstacles=5 if (ALL_BODIES, "") in VARIANTS[name] else obstacles)
                for name, path in paths.items()
            }
            datas = {name: mujoco.MjData(model) for name, (model, _) in models.items()}
            recorded = {name: teacher_episodes(paths[name], count, obstacles) for name in names}
            best = {name: [float("inf")] * count for name in names}
            for _ in range(rounds):
                for k in range(count):
                    shuffled = names[:]
                    order.shuffle(shuffled)
                    for name in shuffled:
                        model, layout = models[name]
                        clock = BINDINGS_CLOCK if (TIMERS_ON, "") in VARIANTS[name] else None
                        episode = recorded[name][k]
                        spent = replay(model, datas[name], episode, layout.forward, layout.yaw, clock)
                        best[name][k] = min(best[name][k], spent)
            reference = sum(best[names[0]]) / sum(len(e[2]) for e in recorded[names[0]])
            print(f"{obstacles} obstacles, {count} teacher episodes on each model, best of {rounds} rounds")
            for name in names:
                steps = sum(len(e[2]) for e in recorded[name])
                per_step = sum(best[name]) / steps
                successes = sum(e[3] for e in recorded[name])
                print(
                    f"  {name:<32} {per_step / 1000:7.1f} us CPU per 0.1 s  x {per_step / reference:.3f}"
                    f"  ({steps} commands, teacher {successes}/{count})",
                    flush=True,
                )


if __name__ == "__main__":
    main()
