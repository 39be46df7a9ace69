"""
The learner's nominal model of the humanoid for continuous tasks (a CMA-ES RolloutModel).

The executor's robot is "the real one" (SimConfig defaults, 200 Hz physics). The learner
rolls candidate motions out on its own, cheaper copy: 100 Hz physics with 10 solver
iterations and the same 50 Hz control ticks (NOMINAL). Rollouts of a batch are spread over
`processes` worker processes (one robot each, both cores by default); a rollout that blows
up comes back as a row of NaN, which the optimiser drops and counts.
"""
import multiprocessing as mp
from typing import Optional

import numpy as np

from pf_ros.cmaes import CMAESConfig, CMAESOptimiser
from pf_sim_bridge.humanoid.continuous import ContinuousTask, example_params, N_FEATURES
from pf_sim_bridge.humanoid.continuous import N_PARAMS, PARAMETERISATION
from pf_sim_bridge.humanoid.robot import SimConfig

#: The nominal physics of the learner's model.
NOMINAL = SimConfig(time_step=1.0 / 100.0, solver_iterations=10, control_every=2)

_WORKER_TASK: Optional[ContinuousTask] = None


def _features(task: ContinuousTask, params: np.ndarray, seeds: np.ndarray) -> np.ndarray:
    out = np.full((len(params), N_FEATURES), np.nan)
    for i, (x, seed) in enumerate(zip(params, seeds)):
        run = task.run(np.clip(x, -1.0, 1.0), np.random.default_rng(int(seed)))
        if run.ok:
            out[i] = run.y
    return out


def _worker_init(task: str, duration: float, sim: SimConfig) -> None:
    global _WORKER_TASK
    _WORKER_TASK = ContinuousTask(task, duration=duration, sim=sim)


def _worker_rollout(job: tuple) -> np.ndarray:
    params, seeds = job
    return _features(_WORKER_TASK, params, seeds)


class HumanoidModel:
    """Rollouts of oscillator parameters (N, 22) -> features (N, 23) on the nominal robot."""

    n_params = N_PARAMS
    dim = N_FEATURES
    parameterisation = PARAMETERISATION
    bounds = (-np.ones(N_PARAMS), np.ones(N_PARAMS))
    sigma0 = 0.3

    def __init__(self, task: str = 'reach', duration: float = 4.0, sim: SimConfig = NOMINAL,
                 processes: int = 2):
        self.task_name, self.duration, self.sim = task, float(duration), sim
        self.processes = max(1, int(processes))
        self.x0 = example_params('rest')
        self._task: Optional[ContinuousTask] = None
        self._pool = None

    def rollout(self, params: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Features of one rollout per row (NaN rows where the simulation blew up)."""
        params = np.atleast_2d(np.asarray(params, dtype=float))
        if params.shape[1] != N_PARAMS:
            raise ValueError(f'parameters must have shape (N, {N_PARAMS}), got {params.shape}')
        seeds = rng.integers(2 ** 31, size=len(params))
        if self.processes == 1 or len(params) == 1:
            if self._task is None:
                self._task = ContinuousTask(self.task_name, self.duration, sim=self.sim)
            return _features(self._task, params, seeds)
        if self._pool is None:
            self._pool = mp.get_context('fork').Pool(
                self.processes, _worker_init, (self.task_name, self.duration, self.sim))
        chunks = np.array_split(np.arange(len(params)), self.processes)
        parts = self._pool.map(_worker_rollout, [(params[c], seeds[c]) for c in chunks])
        return np.vstack(parts)

    def close(self) -> None:
        """Stop the worker processes and release the simulators."""
        if self._pool is not None:
            self._pool.terminate()
            self._pool = None
        if self._task is not None:
            self._task.close()
            self._task = None


def learner_cmaes(rng: np.random.Generator, task: str = 'reach', duration: float = 4.0,
                  processes: int = 2, budget: int = 24, popsize: int = 12,
                  reuse_cosine: float = 0.999, initial_random: int = 48) -> CMAESOptimiser:
    """
    Return CMA-ES on the learner's nominal robot.

    Plugins `nao_reach_cmaes`, `nao_wave_cmaes`, `nao_balance_cmaes`; ybar is one rollout
    (the only noise is the start phase). A query's latency is its rollouts (about 0.1 s each
    on one core, unloaded), so each optimise call spends at most `budget` (24: one generation
    of 8 around the archive's best for each of 3 restarts; 16 cut the median latency from 6.7
    to 4.9 s but reach at M = 1 then succeeded in 2 of 5 runs, not 4: README), a search stops
    at its first generation without gain, and a utility within `reuse_cosine` of one already
    searched is answered by the archive (the PF sequence's later steps move w little).
    Searches start from the archive's best for their w, so the archive, not one search,
    carries the optimisation from query to query; it is seeded once with `initial_random`
    motions uniform in the parameter box (a raised hand is far from the resting x0: random
    motions raise it often).
    """
    model = HumanoidModel(task, duration, processes=processes)
    return CMAESOptimiser(model, rng, CMAESConfig(budget=int(budget), popsize=int(popsize),
                                                  patience=1, min_gain=1e-3,
                                                  reuse_cosine=float(reuse_cosine),
                                                  initial_random=int(initial_random)))


def reach(rng: np.random.Generator, **options) -> CMAESOptimiser:
    """Plugin `nao_reach_cmaes`."""
    return learner_cmaes(rng, 'reach', **options)


def wave(rng: np.random.Generator, **options) -> CMAESOptimiser:
    """Plugin `nao_wave_cmaes`."""
    return learner_cmaes(rng, 'wave', **options)


def balance(rng: np.random.Generator, **options) -> CMAESOptimiser:
    """Plugin `nao_balance_cmaes`."""
    return learner_cmaes(rng, 'balance', **options)
