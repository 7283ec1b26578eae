"""CPU time of one network decision on the striker, and of a striker episode with early settling.

    python docs/striker_decision_cost.py [variant ebn-mdlp-1|trivial] [demonstrations, default 30]

Learns the variant from the first N demonstrations of training seed 1 (as experiment 5 does),
then times (CPU, process_time) one decision of the experiments' policy on a fixed percept vector
over a few thousand calls, split into its parts (the columns by name, from an array and from the
world's tuple as the episodes pass it, the compiled call, the engine's tick alone), and runs the
first 3 test situations with and without stop_when_settled,
checking that the records are equal.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from ebn_core.experiments import striker
from ebn_core.experiments.plan import Job, Settings
from ebn_core.experiments.trials import TimedPolicy
from ebn_core.worlds.striker.episode import run_striker_episode
from ebn_core.worlds.striker.percepts import percept_names


def per_call(function, calls: int) -> float:  # type: ignore[no-untyped-def]
    function()
    start = time.process_time()
    for _ in range(calls):
        function()
    return (time.process_time() - start) / calls * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("variant", nargs="?", default="ebn-mdlp-1", help="an exp5 variant (e.g. trivial)")
    parser.add_argument("demonstrations", nargs="?", type=int, default=30, help="training size (default 30)")
    arguments = parser.parse_args()
    name, size = arguments.variant, arguments.demonstrations
    settings = Settings(seeds=1, tests=3, quick=True)
    start = time.process_time()
    # any size, also one the plan does not run the variant at (the trivial network: 30 and 60)
    behaviour = striker.build_behaviour(Job("exp5", name, size, 1), settings, percept_names(False))
    print(f"{name} from {size} demonstrations: {behaviour.info}, {time.process_time() - start:.1f} CPU s")
    situations = striker.test_situations("exp5", size, settings, 0)
    policy = behaviour.make_policy(situations[0])
    inner = policy.policy
    x = np.array([1000.0, 30.0, 5000.0, 10.0])
    row = policy.columns.row(x)
    truth = inner.truth_function(row)
    calls = 2000 if len(inner.network.modules) < 500 else 20
    shown = tuple(x.tolist())  # what the striker's episode hands a policy that takes tuples
    print(f"decision (columns + compiled call): {per_call(lambda: policy(x), calls):.1f} us CPU")
    from_tuple = per_call(lambda: policy(shown), calls)
    columns_alone = per_call(lambda: policy.columns.row(shown), calls)
    print(f"  from the world's tuple:          {from_tuple:.1f} us CPU")
    print(f"  columns alone (tuple):           {columns_alone:.1f} us CPU")
    print(
        f"  engine tick alone:               {per_call(lambda: inner.engine.tick(truth), calls):.1f} us CPU"
        f" (spreading through the {inner.engine.spreading})"
    )
    for situation in situations:
        runs = []
        for settle in (False, True):
            timed = TimedPolicy(behaviour.make_policy(situation))
            start = time.process_time()
            record = run_striker_episode(
                situation, timed, resources=behaviour.resources, stop_when_settled=settle
            )
            runs.append((record, timed.calls, time.process_time() - start))
        (full, calls_full, cpu_full), (fast, calls_fast, cpu_fast) = runs
        same = (
            full.commands == fast.commands
            and np.array_equal(full.poses, fast.poses)
            and full.outcome == fast.outcome
        )
        print(
            f"{situation.name}: {full.outcome} after {full.steps} steps; full run {calls_full} decisions "
            f"{cpu_full:.2f} CPU s, settled {calls_fast} decisions {cpu_fast:.2f} CPU s, same record: {same}"
        )


if __name__ == "__main__":
    main()
