"""The striker world's speed (``ebn bench sim --world striker``): PROTOCOL_STRIKER.md's targets.

- whole teacher episodes on the first N test situations without obstacles and with 5: simulated
  seconds per wall second (targets >= 800x and >= 400x), each episode followed by a bare
  ``mujoco.mj_step(model, data, 20)`` loop replaying its commands from its start (the ratio says
  what the world, the teacher and the record add to MuJoCo, whatever the machine's load);
- one control step (0.1 s: 20 physics steps, the outcome and the percepts) of :class:`StrikerWorld`
  beside a bare ``mujoco.mj_step(model, data, 20)`` loop of the same model, measured in the same
  run on the same states (the ratio is the world's own cost over MuJoCo's).

Both sides run in one process with MuJoCo's profiling timers off (the model loader switches them
off: :func:`ebn_core.worlds.striker.model.switch_off_profiling_timers`), so the bare loop is
MuJoCo as the world runs it; a bare loop in a process that never loads the world pays the
bindings' timer clock too (~18 % more on this model here).
"""

from __future__ import annotations

import time
from typing import Final

X_REAL_TIME_TARGETS: Final = {0: 800.0, 5: 400.0}


def _teacher_episodes(count: int, obstacles: int) -> tuple[float, float, int, float, float, float]:
    """Whole teacher episodes, each followed by a bare ``mj_step`` loop replaying its commands.

    Returns the episodes' wall time, their simulated seconds, their steps, the bare loops' wall
    time (the same model from the same states with the same controls, alternating with the
    episodes so that a busy machine slows both alike), and the CPU time of both (a shared
    machine's waits for a core do not count in it).
    """
    import mujoco

    from ebn_core.worlds.striker.episode import run_striker_episode
    from ebn_core.worlds.striker.model import load_model
    from ebn_core.worlds.striker.protocol import TURN_RATE_RAD_S, WALK_SPEED_M_S
    from ebn_core.worlds.striker.scenarios import TEST, striker_situations
    from ebn_core.worlds.striker.teacher import StrikerTeacher
    from ebn_core.worlds.striker.world import StrikerWorld
    from ebn_core.worlds.teacher import teacher_seed

    situations = striker_situations(TEST, count=count, obstacles=obstacles)
    model, layout = load_model(obstacles=obstacles)  # the model the episodes' worlds run
    bare = mujoco.MjData(model)
    steps = 0
    wall = bare_wall = cpu = bare_cpu = 0.0
    for situation in situations:
        teacher = StrikerTeacher(seed=teacher_seed(1, situation.index), skill=situation.skill)
        start, start_cpu = time.perf_counter(), time.process_time()
        episode = run_striker_episode(situation, teacher)
        wall += time.perf_counter() - start
        cpu += time.process_time() - start_cpu
        steps += episode.steps
        placed = StrikerWorld(situation).data  # the episode's start state
        mujoco.mj_resetData(model, bare)
        bare.qpos[:] = placed.qpos
        bare.mocap_pos[:] = placed.mocap_pos
        mujoco.mj_forward(model, bare)
        controls = [(WALK_SPEED_M_S if c.walk else 0.0, TURN_RATE_RAD_S * c.turn) for c in episode.commands]
        ctrl, forward, yaw = bare.ctrl, layout.forward, layout.yaw
        start, start_cpu = time.perf_counter(), time.process_time()
        for speed, rate in controls:
            ctrl[forward] = speed
            ctrl[yaw] = rate
            mujoco.mj_step(model, bare, 20)
        bare_wall += time.perf_counter() - start
        bare_cpu += time.process_time() - start_cpu
    return wall, steps * 0.1, steps, bare_wall, cpu, bare_cpu


def _control_steps(steps: int) -> tuple[float, float]:
    """Seconds per control step: the world's, and a bare mj_step loop's on the same model."""
    import mujoco

    from ebn_core.worlds.actions import Command
    from ebn_core.worlds.striker.scenarios import TEST, striker_situations
    from ebn_core.worlds.striker.world import StrikerWorld

    situations = striker_situations(TEST, count=20, obstacles=5)
    pattern = [Command(walk=True)] * 5 + [Command(turn=1)] * 2 + [Command(walk=True)] * 5 + [Command(turn=-1)]
    world_time = bare_time = 0.0
    done = 0
    k = 0
    while done < steps:
        world = StrikerWorld(situations[k % len(situations)])
        k += 1
        # the bare loop runs the same model from the same start, the same commands as ctrl
        model, data = world.model, mujoco.MjData(world.model)
        data.qpos[:] = world.data.qpos
        data.mocap_pos[:] = world.data.mocap_pos
        mujoco.mj_forward(model, data)
        substeps = round(0.1 / model.opt.timestep)
        chunk: list[Command] = []
        start = time.perf_counter()
        while not world.done and done + len(chunk) < steps and len(chunk) < 300:
            command = pattern[len(chunk) % len(pattern)]
            world.step(command)
            chunk.append(command)
        world_time += time.perf_counter() - start
        controls = [(0.3 if c.walk else 0.0, 1.0471975511965976 * c.turn) for c in chunk]
        start = time.perf_counter()
        for forward, yaw in controls:
            data.ctrl[0] = forward
            data.ctrl[2] = yaw
            mujoco.mj_step(model, data, substeps)
        bare_time += time.perf_counter() - start
        done += len(chunk)
    return world_time / done, bare_time / done


def measure(episodes: int = 30, control_steps: int = 3000, repeat: int = 1) -> dict[str, float]:
    """The striker world's speeds (the best of ``repeat`` runs of each)."""
    results: dict[str, float] = {}
    for obstacles in (0, 5):
        best = None
        for _ in range(max(1, repeat)):
            run = _teacher_episodes(episodes, obstacles)
            if best is None or run[0] < best[0]:
                best = run
        assert best is not None
        wall, simulated, steps, bare_wall, cpu, bare_cpu = best
        key = f"striker_{obstacles}_obstacles"
        results[f"{key}_x_real_time"] = simulated / wall
        results[f"{key}_episode_step_us"] = wall / steps * 1e6
        results[f"{key}_episodes"] = float(episodes)
        results[f"{key}_bare_x_real_time"] = simulated / bare_wall
        results[f"{key}_bare_step_us"] = bare_wall / steps * 1e6
        results[f"{key}_episode_over_bare_ratio"] = wall / bare_wall
        results[f"{key}_cpu_x_real_time"] = simulated / cpu
        results[f"{key}_episode_over_bare_cpu_ratio"] = cpu / bare_cpu
    pairs = [_control_steps(control_steps) for _ in range(max(1, repeat))]
    world_step, bare_step = min(pairs)
    results["striker_world_control_step_us"] = world_step * 1e6
    results["striker_bare_mj_step_control_step_us"] = bare_step * 1e6
    results["striker_world_over_bare_ratio"] = world_step / bare_step
    return results


def report(results: dict[str, float]) -> list[str]:
    """The lines ``ebn bench sim`` prints for the striker world."""
    lines = []
    for obstacles, target in X_REAL_TIME_TARGETS.items():
        speed = results[f"striker_{obstacles}_obstacles_x_real_time"]
        verdict = "ok" if speed >= target else "MISSED"
        episodes = int(results[f"striker_{obstacles}_obstacles_episodes"])
        label = f"striker teacher, {obstacles} obstacles ({episodes} episodes)"
        key = f"striker_{obstacles}_obstacles"
        step = results[f"{key}_episode_step_us"]
        lines.append(
            f"{label:<46} {speed:>10.0f} x real time  >= {target:g}x  {verdict}  ({step:.0f} us per step)"
        )
        lines.append(
            f"{'  bare mj_step x20, same episodes and run':<46} {results[f'{key}_bare_x_real_time']:>10.0f} "
            f"x real time  ({results[f'{key}_bare_step_us']:.0f} us per step; "
            f"episode / bare {results[f'{key}_episode_over_bare_ratio']:.2f})"
        )
        lines.append(
            f"{'  the same in CPU time':<46} {results[f'{key}_cpu_x_real_time']:>10.0f} "
            f"x real time  (episode / bare {results[f'{key}_episode_over_bare_cpu_ratio']:.2f})"
        )
    world, bare = (
        results["striker_world_control_step_us"],
        results["striker_bare_mj_step_control_step_us"],
    )
    lines.append(
        f"{'striker control step (0.1 s), 5 obstacles':<46} {world:>11.1f} us   bare mj_step x20: "
        f"{bare:.1f} us  (ratio {results['striker_world_over_bare_ratio']:.2f})"
    )
    return lines
