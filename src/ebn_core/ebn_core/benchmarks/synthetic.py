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
