import collections
import dataclasses
import sys

from ebn_core.ebn.policy import NetworkPolicy
from ebn_core.experiments import striker as S
from ebn_core.learning.learner import Learner
from ebn_core.worlds.striker.episode import run_striker_episode
from ebn_core.worlds.striker.percepts import percept_names
from ebn_core.worlds.striker.scenarios import striker_situations

n = int(sys.argv[1]); tests = int(sys.argv[2])
sk = S.skill("striker"); cols = S.Columns(percept_names(False), sk)
training = [cols.demonstration(d) for d in S.demonstrations("striker", n, 1, 1)]
for mep in (0.0, 0.2):
    res = Learner(goals=sk.goals, discretization="mdlp", method="tree", seed=1, skill=sk, min_effect_probability=mep).fit(training)
    for delta in (0.8, 0.0):
        net = dataclasses.replace(res.network, parameters=dataclasses.replace(res.network.parameters, delta=delta))
        pol = NetworkPolicy(net); out = collections.Counter(); lab = collections.Counter()
        for s in striker_situations("test", count=tests):
            pol.reset(s); d = run_striker_episode(s, S.ByName(pol, cols)); out[d.outcome] += 1; lab.update(c.label for c in d.commands)
        print("min_effect_probability", mep, "delta", delta, dict(out), lab.most_common(3), flush=True)
