"""exp5 at 240 demonstrations, teacher seed 1, the first 100 test situations: tree, EBN, kNN, MLP."""
import collections
import json
import sys
import time

from ebn_core.analysis.statistics import wilson_interval
from ebn_core.experiments.plan import Job, Settings
from ebn_core.experiments.runner import run_job

settings = Settings(seeds=1, tests=100, quick=True)  # quick: 100 tests at any size (the job's size is 240)
for name in sys.argv[1].split(","):
    t = time.perf_counter()
    result = run_job(Job("exp5", name, 240, 1), settings)
    ok = sum(r.success for r in result.rows)
    lo, hi = wilson_interval(ok, len(result.rows))
    print(json.dumps({"variant": name, "success": ok, "tests": len(result.rows), "wilson": [round(float(lo), 3), round(float(hi), 3)],
                      "failures": dict(collections.Counter(r.failure for r in result.rows if r.failure)),
                      "modules": result.info.get("modules"), "learn_s": round(result.info.get("learn_time_s", 0), 1),
                      "wall_s": round(time.perf_counter() - t, 1)}), flush=True)
