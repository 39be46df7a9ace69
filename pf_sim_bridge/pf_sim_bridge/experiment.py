"""
A scripted PF session in one process: a world, the learner and an emulated user.

The user answers from the world's hidden utility with competence M_E; after every answer the
learner's recommendation is scored by its true utility, normalised between a uniformly random
policy (0) and the optimal one (1). Queries to success is defined once here for every world.
"""
from dataclasses import dataclass, field
import time
from typing import Any, Callable, Dict, List, Optional, Tuple

import numpy as np

from pf_ros.loop import PFConfig, PFLoop
from pf_ros.mdp import TabularOptimiser
from pf_ros.noise import ScriptedUser
from pf_ros.posterior import Posterior

#: A recommendation within this fraction of the optimum (normalised scale) counts as success.
SUCCESS_TOLERANCE = 0.05

SUCCESS_DEFINITION = (
    "queries to success = the first query after which the recommended policy's true utility "
    f'stays within {SUCCESS_TOLERANCE:.0%} of the optimum for the rest of the run, on the scale '
    'where a uniformly random policy is 0 and the optimal policy is 1')


def queries_to_success(normalised: List[float],
                       tolerance: float = SUCCESS_TOLERANCE) -> Optional[int]:
    """First query count q (1-based) after which every score is >= 1 - tolerance, else None."""
    ok = np.asarray(normalised) >= 1.0 - tolerance
    if len(ok) == 0 or not ok[-1]:
        return None
    failures = np.nonzero(~ok)[0]
    return int(failures[-1]) + 2 if len(failures) else 1


def normalised_scale(world: Any) -> Callable[[Any], float]:
    """Return policy -> its true utility on the normalised scale (random policy 0, optimum 1)."""
    low, high = world.random_policy_value(), world.optimal_value()
    return lambda policy: (world.policy_value(policy) - low) / (high - low)


def tabular_optimiser(world: Any, rng: np.random.Generator,
                      n_triplets: int = 1000) -> TabularOptimiser:
    """
    Build the learner's optimiser for a discrete world.

    A model estimated from random triplets.
    """
    return TabularOptimiser.from_triplets(world.random_triplets(n_triplets, rng),
                                          world.n_states, world.n_actions, world.features,
                                          world.start, world.gamma, world.horizon)


@dataclass
class SessionResult:
    """What one scripted session measured, query by query."""

    normalised: List[float] = field(default_factory=list)
    latencies: List[float] = field(default_factory=list)
    user_errors: List[bool] = field(default_factory=list)
    competence_estimates: List[float] = field(default_factory=list)
    queries_to_success: Optional[int] = None
    error_rate: float = 0.0
    counters: Dict[str, int] = field(default_factory=dict)  # the optimiser's, if it counts
    loop: Optional[PFLoop] = None  # the learner at the end, when asked for (keep_loop)


def run_scripted_session(world: Any, user_competence: float, config: PFConfig, budget: int,
                         seed: int,
                         make_optimiser: Callable[[Any, np.random.Generator], Any] = (
                             tabular_optimiser),
                         on_query: Optional[Callable[[int, float, float, bool], None]] = None,
                         learn_moves: bool = True, keep_loop: bool = False,
                         support: Optional[Tuple[np.ndarray, np.ndarray, float]] = None,
                         user_ties: bool = False) -> SessionResult:
    """
    Run `budget` queries of PF against `world` with a scripted user of competence M_E.

    The world's ``run(policy, rng)`` gives each demonstration (features, true utility, moves);
    with learn_moves the moves refine the learner's model. on_query(query number, normalised
    utility, latency, answered new) is called after each query. keep_loop keeps the learner in
    the result (for probes that go on from its final belief). support (hypotheses, log prior,
    sphere share): the learner's belief is the exact posterior over them, with that share of the
    prior uniform on the sphere (Posterior.over), not config's prior.
    user_ties: the user answers 'tie' between runs of equal utility (ScriptedUser.says_ties).
    """
    rng = np.random.default_rng(seed)
    world_rng, learner_rng, user_rng = (np.random.default_rng(s)
                                        for s in rng.bit_generator.seed_seq.spawn(3))
    posterior = None if support is None else Posterior.over(
        support[0], learner_rng, support[1], config.competence, config.competence_grid,
        config.lapse, sphere_share=support[2], n_samples=config.n_samples)
    loop = PFLoop(make_optimiser(world, world_rng), config, learner_rng, posterior=posterior)
    user = ScriptedUser(user_competence, user_rng, says_ties=user_ties)
    normalised = normalised_scale(world)
    result = SessionResult()

    def demonstrate(candidate):
        demo = world.run(candidate.policy, world_rng)
        moves = getattr(demo, 'triplets', None) if learn_moves else None
        return demo, loop.on_demonstration(candidate.policy_id, demo.y, moves)

    best, _ = demonstrate(loop.propose())
    candidate = loop.propose()
    for q in range(1, budget + 1):
        demo, query = demonstrate(candidate)
        errors_before = user.errors
        answer = user.answer(demo.utility, best.utility)
        new = answer == 'new'
        if new:
            best = demo
        start = time.perf_counter()
        candidate = loop.on_answer(query.query_id, answer)
        result.latencies.append(time.perf_counter() - start)
        result.user_errors.append(user.errors > errors_before)
        score = normalised(loop.recommend())
        result.normalised.append(float(score))
        result.competence_estimates.append(loop.posterior.competence_mean())
        if on_query is not None:
            on_query(q, float(score), result.latencies[-1], new)
    result.queries_to_success = queries_to_success(result.normalised)
    result.error_rate = user.error_rate
    counters = getattr(loop.optimiser, 'counters', None)
    result.counters = dict(counters()) if callable(counters) else {}
    result.loop = loop if keep_loop else None
    return result
