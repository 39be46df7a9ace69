"""A posture lattice whose moves are drawn from its reference model instead of the physics."""
import numpy as np

from pf_ros.mdp import action_at, check_policy, discounted_features
from pf_ros.sampling import draw_rows
from pf_sim_bridge.humanoid.lattice import PostureLattice
from pf_sim_bridge.world import Demo, run_triplets


class ReplayLattice:
    """
    A lattice whose moves are drawn from its reference model instead of the physics.

    Fast (no simulation), for many seeds or any target: the same hidden utility and evaluator
    as the wrapped PostureLattice, with a Markov model in place of the robot. The physics is
    not exactly Markov in the lattice state, so results differ a little from the real world.
    """

    def __init__(self, world: PostureLattice):
        self.world = world
        self.model = world.reference_model()
        for name in ('n_states', 'n_actions', 'start', 'gamma', 'horizon', 'features',
                     'true_utility', 'policy_value', 'random_policy_value', 'optimal_value',
                     'optimal_policy', 'target_family'):
            setattr(self, name, getattr(world, name))

    def _next(self, s: np.ndarray, a: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        return draw_rows(rng, self.model[a, s])

    def random_triplets(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """Draw n (s, a, s') triplets from uniformly random states and actions."""
        s = rng.integers(self.n_states, size=n)
        a = rng.integers(self.n_actions, size=n)
        return np.stack([s, a, self._next(s, a, rng)], axis=1)

    def run(self, policy, rng: np.random.Generator) -> Demo:
        """One run of the policy from the start, moves drawn from the model."""
        table = check_policy(policy, self.n_states, self.n_actions)
        states, actions = [self.start], []
        for t in range(self.world.demo_actions):
            actions.append(action_at(table, t, states[-1]))
            states.append(int(self._next(np.array([states[-1]]), np.array([actions[-1]]),
                                         rng)[0]))
        y = discounted_features(np.array(states), self.features, self.gamma)
        return Demo(y, self.true_utility(y), run_triplets(states, actions))

    def demonstrate(self, policy, rng: np.random.Generator) -> np.ndarray:
        """Features of one run (see ``run``)."""
        return self.run(policy, rng).y

    def close(self) -> None:
        """Release the wrapped world's simulator."""
        self.world.close()
