"""Measure the striker teacher on the protocol's 300 test situations (the calibration table's rows)."""
import collections
import json
import time

from ebn_core.analysis.statistics import wilson_interval
from ebn_core.worlds.striker.episode import run_striker_episode
from ebn_core.worlds.striker.scenarios import striker_situations
from ebn_core.worlds.striker.teacher import StrikerTeacher
from ebn_core.worlds.teacher import teacher_seed

rows = []
for res, obst, noise in [(1,0,0.0),(2,0,0.0),(1,0,0.10),(1,0,0.15),(1,3,0.0),(1,5,0.0),(2,3,0.0),(2,5,0.0)]:
    t = time.perf_counter(); out = collections.Counter(); steps = []; sim = 0
    for s in striker_situations("test", obstacles=obst):
        d = run_striker_episode(s, StrikerTeacher(seed=teacher_seed(1, s.index), skill=s.skill, resources=res),
                                resources=res, noise_ratio=noise, seed=100000 + s.index, teacher_sees_noise=True)
        out[d.outcome] += 1; sim += d.steps
        if d.succeeded: steps.append(d.steps)
    wall = time.perf_counter() - t
    lo, hi = wilson_interval(out["success"], 300)
    row = dict(resources=res, obstacles=obst, noise=noise, success=out["success"] / 300, wilson=[round(float(lo),3), round(float(hi),3)],
               mean_steps=round(sum(steps)/max(1,len(steps)),1), outcomes=dict(out), wall_s=round(wall,1), x_real_time=round(sim*0.1/wall))
    print(json.dumps(row), flush=True)
