"""
The expected true utility of a policy, estimated on fixed seeds and memoised.

A simulated world scores a recommendation after every query; the same policy is often
recommended again, and a fixed evaluation seed (common random numbers) makes the estimate a
function of the policy alone, so it is computed once per policy.
"""
from typing import Callable, Dict

import numpy as np


class SeededValue:
    """
    policy_value(policy) = mean of `utilities` over n_eval rides from eval_seed, memoised.

    A world using it defines check_policies(policy) -> (1, k) and utilities(policies (N, k),
    rng) -> (N,) true utilities on the scripted user's [0, 1] scale.
    """

    n_eval: int
    eval_seed: int
    check_policies: Callable[..., np.ndarray]
    utilities: Callable[[np.ndarray, np.random.Generator], np.ndarray]

    def policy_value(self, policy) -> float:
        """Return the expected true utility of a policy over n_eval demonstrations (fixed seed)."""
        pol = self.check_policies(policy)
        cache: Dict[bytes, float] = self.__dict__.setdefault('_values', {})
        key = pol.tobytes()
        if key not in cache:
            rides = np.repeat(pol, self.n_eval, axis=0)
            cache[key] = float(np.mean(self.utilities(rides, np.random.default_rng(
                self.eval_seed))))
        return cache[key]
