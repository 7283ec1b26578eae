"""The striker's EBN beside its tree on paired test situations (docs/striker.md, "The EBN").

Usage: python docs/striker_ebn_try.py DEMONSTRATIONS TESTS VARIANT [VARIANT ...]

A variant is ``goals[:name=value,...]``: a goals file (a path, or a shipped name such as
``striker``) and overrides of Pi (``delta=0.1,theta=0.2``) or of the learner (``overlap=0.5``,
``effect_threshold=0.5``, ``min_effect_probability=0.1``, ``leaf_action_share=0.1``). ``tree``
runs the decision tree of the network variant before it. Every variant runs on the same first TESTS test situations
(training seed 1, noise seeds 100000 + index, as ``ebn experiment exp5``); each line gives the
success with its Wilson interval and the paired McNemar test against the first variant.
"""

import collections
import dataclasses
import sys

from ebn_core.analysis.statistics import mcnemar_exact, paired_discordance, wilson_interval
from ebn_core.ebn.goals import load_goals
from ebn_core.ebn.policy import NetworkPolicy
from ebn_core.experiments import striker as exp
from ebn_core.learning.learner import Learner
from ebn_core.learning.tree import TreePolicy
from ebn_core.worlds.striker.episode import run_striker_episode
from ebn_core.worlds.striker.percepts import percept_names
from ebn_core.worlds.striker.scenarios import striker_situations

LEARNER_OPTIONS = ("overlap", "effect_threshold", "min_effect_probability", "leaf_action_share")
count, tests = int(sys.argv[1]), int(sys.argv[2])
striker = exp.skill("striker")
columns = exp.Columns(percept_names(False), striker)
training = [columns.demonstration(d) for d in exp.demonstrations("striker", count, 1, 1)]
situations = striker_situations("test", count=tests)
first: list[bool] | None = None
learned = None
for text in sys.argv[3:]:
    name, _, rest = text.partition(":")
    overrides = {k: float(v) for k, v in (part.split("=") for part in rest.split(",") if part)}
    if name == "tree":
        assert learned is not None, "tree needs a network variant before it"
        policy = TreePolicy(learned.tree)
    else:
        goals = load_goals(name, percept_names=striker.percept_names)
        options = {k: v for k, v in overrides.items() if k in LEARNER_OPTIONS}
        learned = Learner(goals=goals, discretization="mdlp", seed=1, skill=striker, **options).fit(training)
        pi = {k: v for k, v in overrides.items() if k not in LEARNER_OPTIONS}
        network = learned.network
        network = dataclasses.replace(network, parameters=dataclasses.replace(network.parameters, **pi))
        policy = NetworkPolicy(network)
    outcomes, successes, idle, steps = collections.Counter(), [], 0, 0
    for situation in situations:
        episode = run_striker_episode(
            situation, exp.ByName(policy, columns), seed=100_000 + situation.index
        )
        outcomes[episode.outcome] += 1
        successes.append(episode.succeeded)
        idle += sum(command.is_idle for command in episode.commands)
        steps += len(episode.commands)
    ok = sum(successes)
    low, high = wilson_interval(ok, tests)
    line = (
        f"{text}: {ok}/{tests} = {100 * ok / tests:.1f} % [{100 * low:.1f}-{100 * high:.1f}] "
        f"{dict(outcomes)}, idle {100 * idle / steps:.0f} % of steps"
    )
    if first is None:
        first = successes
    else:
        only_this, only_first = paired_discordance(successes, first)
        p = mcnemar_exact(only_this, only_first)
        line += f"; vs first: +{only_this} -{only_first}, McNemar p = {p:.3g}"
    print(line, flush=True)
