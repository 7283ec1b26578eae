"""Random Extended Behavior Networks of a given size, for the engine benchmark and the tests.

The shape follows issue 2: preconditions of about 3 literals over about 30 propositions, about 2
effects per module, 2 goals. At 200 modules such a network has about 8 000 links; since any
effect can match any other module's precondition, links grow with the square of the modules.
Every draw comes from one seeded generator, so a (size, seed) pair always gives the same network.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from ebn_core.ebn.network import (
    CompetenceModule,
    Effect,
    Goal,
    Literal,
    Network,
    Parameters,
    Proposition,
    Resource,
)
from ebn_core.worlds.actions import ACTIONS, TURN_LEFT, TURN_RIGHT, WALK


def _literal(rng: np.random.Generator, propositions: int) -> Literal:
    return Literal(f"p{int(rng.integers(propositions))}", bool(rng.integers(2)))


def random_network(
    modules: int,
    *,
    seed: int = 0,
    propositions: int = 30,
    precondition_literals: float = 3.0,
    effects: float = 2.0,
    goals: int = 2,
    resources: int = 1,
    global_share: float = 0.0,
    relevance_share: float = 0.0,
    parameters: Parameters | None = None,
) -> Network:
    """A random network with ``modules`` competence modules.

    Preconditions hold 1 to 2 x ``precondition_literals`` - 1 distinct propositions (mean
    ``precondition_literals``) with random signs; modules have 1 to 2 x ``effects`` - 1 effects
    with probabilities in [0.05, 1]. Each goal's condition is one random literal, its importance
    in [0.5, 1]; a share ``relevance_share`` of goals gets a one-literal relevance condition.
    ``resources``: 1 gives every module the one resource ``legs``; 2 gives walk modules
    ``translation`` and turn modules ``rotation``; more gives random needs (1-2 units) over
    resources ``r0``.. with capacities 1-3. A share ``global_share`` of modules declares no
    resource (the implicit global one).
    """
    if modules < 0 or propositions < 1 or goals < 0 or resources < 1:
        raise ValueError("random_network needs modules >= 0, propositions >= 1, goals >= 0, resources >= 1")
    rng = np.random.default_rng(seed)
    names = [Proposition(f"p{index}") for index in range(propositions)]
    goal_list = []
    for g in range(goals):
        relevance = (_literal(rng, propositions),) if rng.random() < relevance_share else ()
        goal_list.append(
            Goal(f"goal{g}", (_literal(rng, propositions),), float(rng.uniform(0.5, 1.0)), relevance)
        )
    if resources == 1:
        resource_list = [Resource("legs", 1)]
    elif resources == 2:
        resource_list = [Resource("translation", 1), Resource("rotation", 1)]
    else:
        resource_list = [Resource(f"r{r}", int(rng.integers(1, 4))) for r in range(resources)]
    module_list = []
    for k in range(modules):
        width = min(propositions, int(rng.integers(1, max(2, round(2 * precondition_literals)))))
        chosen = rng.choice(propositions, size=width, replace=False)
        precondition = tuple(Literal(f"p{int(p)}", bool(rng.integers(2))) for p in chosen)
        count = int(rng.integers(1, max(2, round(2 * effects))))
        module_effects = tuple(
            Effect(_literal(rng, propositions), float(rng.uniform(0.05, 1.0))) for _ in range(count)
        )
        action = ACTIONS[int(rng.integers(len(ACTIONS)))]
        needs: dict[str, int]
        if rng.random() < global_share:
            needs = {}
        elif resources == 1:
            needs = {"legs": 1}
        elif resources == 2:
            needs = {"translation": 1} if action == WALK else {"rotation": 1}
            assert action in (WALK, TURN_LEFT, TURN_RIGHT)
        else:
            size = int(rng.integers(1, min(3, resources) + 1))
            picked = rng.choice(resources, size=size, replace=False)
            needs = {f"r{int(r)}": int(rng.integers(1, 3)) for r in picked}
        module_list.append(CompetenceModule(f"m{k}", precondition, action, module_effects, needs))
    return Network(
        propositions=tuple(names),
        goals=tuple(goal_list),
        modules=tuple(module_list),
        resources=tuple(resource_list),
        parameters=parameters if parameters is not None else Parameters(),
        source={"synthetic": {"modules": modules, "seed": seed, "propositions": propositions}},
    )


def random_truth(
    network: Network, count: int, *, seed: int = 0, crisp_share: float = 0.3
) -> npt.NDArray[np.float64]:
    """``count`` truth vectors for ``network``, shape (count, P), uniform in [0, 1].

    A share ``crisp_share`` of the values is exactly 0 or 1 (as percepts deep inside an
    interval give).
    """
    rng = np.random.default_rng(seed)
    truth = rng.random((count, len(network.propositions)))
    crisp = rng.random(truth.shape) < crisp_share
    truth[crisp] = np.round(truth[crisp])
    return truth


def trivial_network(
    modules: int,
    *,
    seed: int = 0,
    percepts: int = 5,
    intervals: int = 6,
    states: int | None = None,
    goals: int = 4,
    parameters: Parameters | None = None,
) -> Network:
    """A random network shaped like the paper's trivial network (one module per state/action).

    ``percepts`` percepts of ``intervals`` intervals each (propositions ``x{i}:{j}``) and one goal
    proposition per goal (``g{n}``). Every module's precondition holds one interval of each
    percept (its state, drawn from a pool of ``states`` states, by default a third of the
    modules, so that states repeat with other actions); its effects are what a recorded step
    shows: for one to three percepts the next interval rises and its own falls (a conflictor
    from every module of the same interval, the module itself among them), now and then a goal
    proposition rises; probabilities are shares of a few pairs (1/2, 1/3, 1: many equal). Goals
    need their proposition, the last one also an interval, and half of them are relevant only
    in an interval. Links grow with the square of the modules: every module that holds an
    interval is linked to every module with an effect on it.
    """
    if modules < 0 or percepts < 1 or intervals < 2 or goals < 1:
        raise ValueError("trivial_network needs modules >= 0, percepts >= 1, intervals >= 2, goals >= 1")
    rng = np.random.default_rng(seed)
    interval_names = [[f"x{i}:{j}" for j in range(intervals)] for i in range(percepts)]
    goal_names = [f"g{n}" for n in range(goals)]
    propositions = tuple(Proposition(name) for row in interval_names for name in row) + tuple(
        Proposition(name) for name in goal_names
    )
    goal_list = []
    for n, name in enumerate(goal_names):
        condition: tuple[Literal, ...] = (Literal(name),)
        if n == goals - 1:
            condition += (Literal(interval_names[0][0]),)
        relevance = (Literal(interval_names[-1][int(rng.integers(intervals))]),) if n % 2 else ()
        goal_list.append(Goal(f"goal{n}", condition, float(rng.uniform(0.5, 1.0)), relevance))
    pool = rng.integers(intervals, size=(max(1, states if states is not None else modules // 3), percepts))
    module_list = []
    for k in range(modules):
        state = pool[int(rng.integers(len(pool)))]
        precondition = tuple(Literal(interval_names[i][int(state[i])]) for i in range(percepts))
        effects: list[Effect] = []
        pairs = int(rng.integers(1, 4))
        for i in rng.choice(percepts, size=min(percepts, int(rng.integers(1, 4))), replace=False):
            here = int(state[int(i)])
            there = here + 1 if here + 1 < intervals else here - 1
            share = round(int(rng.integers(1, pairs + 1)) / pairs, 4)
            effects.append(Effect(Literal(interval_names[int(i)][there]), share))
            effects.append(Effect(Literal(interval_names[int(i)][here], True), share))
        if rng.random() < 0.3:
            effects.append(Effect(Literal(goal_names[int(rng.integers(goals))]), round(1 / pairs, 4)))
        action = ACTIONS[int(rng.integers(len(ACTIONS)))]
        module_list.append(
            CompetenceModule(f"{action}_{k}", precondition, action, tuple(effects), {"legs": 1})
        )
    return Network(
        propositions=propositions,
        goals=tuple(goal_list),
        modules=tuple(module_list),
        resources=(Resource("legs", 1),),
        parameters=parameters if parameters is not None else Parameters(),
        source={
            "synthetic": {"trivial": modules, "seed": seed, "percepts": percepts, "intervals": intervals}
        },
    )
