"""
The paper's cartpole: the inverted pendulum of Lagoudakis & Parr (2003), vectorised.

Dynamics (Wang, Tanaka & Griffin 1996, as in L&P section 9.1): a pole of mass m = 2 kg and
length l = 0.5 m on a cart of mass M = 8 kg, a = 1 / (m + M),

    alpha'' = (g sin alpha - a m l alpha'^2 sin(2 alpha) / 2 - a cos(alpha) u)
              / (4 l / 3 - a m l cos^2 alpha)

with u = -50, 0 or +50 N (3 actions) plus noise uniform in [-10, 10] N, held for 0.1 s
(integrated by RK4 in two sub-steps); the pole has fallen when |alpha| > pi / 2. State
(alpha, alpha'); a demonstration starts at alpha, alpha' uniform in [-0.1, 0.1] and lasts
3,000 steps (5 minutes), cut at a fall.

Features (D = 9): the L&P Gaussian bumps exp(-|s - c|^2 / 2) over (alpha, alpha') at the
grid {-pi/4, 0, pi/4} x {-1, 0, 1}, summed with discount gamma = 0.95 along the demonstration
(0 after a fall), times (1 - gamma) / 3 so that y lies in the unit ball: the LSTD feature
expectations of the paper. True utility: the fraction of the 3,000 steps balanced, on the
scripted user's [0, 1] scale; the optimum (upper bound) is 1.

Policies, told apart by their length: Q-weights (30,) act greedily over the LSPI basis
(1 and the 9 bumps, per action; pf_ros.lspi), parameters (3,) in [-1, 1] are a thresholded
linear feedback (CMA-ES): push right when 10 x0 alpha + 3 x1 alpha' + x2 > 0.5, left when it
is < -0.5, else do nothing. Over the node graph (task ``cartpole``) a Candidate names them
``cartpole_q_30`` and ``cartpole_feedback_3``.
"""
from dataclasses import dataclass, field
from typing import List, Optional, Tuple

import numpy as np

from pf_ros.cmaes import CMAESConfig, CMAESOptimiser
from pf_ros.lspi import LSPIOptimiser
from pf_ros.mdp import InvalidPolicyError, PolicyShapeError
from pf_sim_bridge.policy_value import SeededValue

G, POLE_MASS, CART_MASS, POLE_LENGTH = 9.8, 2.0, 8.0, 0.5
FORCES = np.array([-50.0, 0.0, 50.0])
NOISE, DT, SUBSTEPS = 10.0, 0.1, 2
CENTRES = np.array([(a, v) for a in (-np.pi / 4, 0.0, np.pi / 4) for v in (-1.0, 0.0, 1.0)])
N_FEATURES, N_BASIS, N_ACTIONS = 9, 10, 3
N_Q, N_FEEDBACK = N_ACTIONS * N_BASIS, 3
#: a Candidate's ``parameterisation`` of each policy family, and its number of parameters
Q_WEIGHTS, FEEDBACK = 'cartpole_q_30', 'cartpole_feedback_3'
PARAMETERISATIONS = {Q_WEIGHTS: N_Q, FEEDBACK: N_FEEDBACK}


def bumps(states: np.ndarray) -> np.ndarray:
    """Return the 9 Gaussian bumps of each state (..., 2) -> (..., 9)."""
    d = states[..., None, :] - CENTRES
    return np.exp(-0.5 * np.sum(d * d, axis=-1))


def basis(states: np.ndarray) -> np.ndarray:
    """Return the LSPI state basis: 1 and the 9 bumps, (..., 10)."""
    b = bumps(states)
    return np.concatenate([np.ones(b.shape[:-1] + (1,)), b], axis=-1)


def _accel(alpha: np.ndarray, vel: np.ndarray, u: np.ndarray) -> np.ndarray:
    a = 1.0 / (POLE_MASS + CART_MASS)
    num = (G * np.sin(alpha) - a * POLE_MASS * POLE_LENGTH * vel ** 2 * np.sin(2 * alpha) / 2
           - a * np.cos(alpha) * u)
    return num / (4 * POLE_LENGTH / 3 - a * POLE_MASS * POLE_LENGTH * np.cos(alpha) ** 2)


def step(states: np.ndarray, actions: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """One 0.1 s step of every state (N, 2) under actions (N,) with the force noise."""
    u = FORCES[actions] + rng.uniform(-NOISE, NOISE, size=len(states))
    x, v = states[:, 0].copy(), states[:, 1].copy()
    h = DT / SUBSTEPS
    for _ in range(SUBSTEPS):
        k1x, k1v = v, _accel(x, v, u)
        k2x, k2v = v + h / 2 * k1v, _accel(x + h / 2 * k1x, v + h / 2 * k1v, u)
        k3x, k3v = v + h / 2 * k2v, _accel(x + h / 2 * k2x, v + h / 2 * k2v, u)
        k4x, k4v = v + h * k3v, _accel(x + h * k3x, v + h * k3v, u)
        x = x + h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x)
        v = v + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
    return np.stack([x, v], axis=1)


def fallen(states: np.ndarray) -> np.ndarray:
    """Return True where the pole is past horizontal."""
    return np.abs(states[:, 0]) > np.pi / 2


def check_policies(policies) -> np.ndarray:
    """Policies as a float array (N, 30) or (N, 3) of one kind, or InvalidPolicyError."""
    try:
        arr = np.atleast_2d(np.asarray(policies, dtype=float))
    except (TypeError, ValueError) as exc:
        raise InvalidPolicyError(f'a cartpole policy must be numbers: {exc}') from None
    if arr.ndim != 2 or arr.shape[1] not in (N_Q, N_FEEDBACK):
        raise PolicyShapeError(f'a cartpole policy is {N_Q} Q-weights or {N_FEEDBACK} '
                               f'feedback parameters, got shape {np.shape(policies)}')
    if not np.all(np.isfinite(arr)):
        raise InvalidPolicyError('a cartpole policy holds NaN or infinite values')
    if arr.shape[1] == N_FEEDBACK and np.any(np.abs(arr) > 1.0):
        raise InvalidPolicyError('feedback parameters must lie in [-1, 1]')
    return arr


def act(policies: np.ndarray, states: np.ndarray) -> np.ndarray:
    """Return the action of policy i (checked, (N, k)) in state i (N, 2) -> (N,)."""
    if policies.shape[1] == N_Q:
        q = policies.reshape(len(policies), N_ACTIONS, N_BASIS)
        return np.argmax(np.einsum('nab,nb->na', q, basis(states)), axis=1)
    u = 10 * policies[:, 0] * states[:, 0] + 3 * policies[:, 1] * states[:, 1] + policies[:, 2]
    return np.where(u > 0.5, 2, np.where(u < -0.5, 0, 1))


@dataclass
class CartPoleRun:
    """One demonstration: its features, true utility and length."""

    y: np.ndarray
    utility: float
    steps_balanced: int
    error: Optional[str] = None
    states: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))  # (angle, rate)

    @property
    def length(self) -> int:
        """Return the control steps of the demonstration (it ends at a fall)."""
        return self.steps_balanced


class CartPole(SeededValue):
    """The world: demonstrations, true utilities, and the learners' two optimisers."""

    check_policies = staticmethod(check_policies)
    parameterisations = PARAMETERISATIONS

    n_actions = N_ACTIONS

    def __init__(self, n_steps: int = 3000, gamma: float = 0.95, start_range: float = 0.1,
                 n_eval: int = 8, eval_seed: int = 20140621):
        self.n_steps, self.gamma, self.start_range = int(n_steps), float(gamma), start_range
        self.n_eval, self.eval_seed = int(n_eval), int(eval_seed)
        self.dim = N_FEATURES
        self._random_value: Optional[float] = None

    def starts(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """Return n start states near the upright equilibrium."""
        return rng.uniform(-self.start_range, self.start_range, size=(n, 2))

    def simulate(self, policies, rng: np.random.Generator, n_steps: Optional[int] = None,
                 trace: Optional[List[np.ndarray]] = None):
        """
        Roll out policies (N, k) in parallel: features (N, 9) and steps balanced (N,).

        trace, when given, receives the first policy's state (2,) before each of its steps.
        """
        pol = check_policies(policies)
        n_steps = self.n_steps if n_steps is None else int(n_steps)
        s = self.starts(len(pol), rng)
        y = np.zeros((len(pol), N_FEATURES))
        alive = np.ones(len(pol), dtype=bool)
        balanced = np.zeros(len(pol), dtype=int)
        disc = 1.0
        for _ in range(n_steps):
            idx = np.nonzero(alive)[0]
            if len(idx) == 0:
                break
            if disc > 1e-12:
                y[idx] += disc * bumps(s[idx])
            if trace is not None and alive[0]:
                trace.append(s[0].copy())
            s[idx] = step(s[idx], act(pol[idx], s[idx]), rng)
            down = fallen(s[idx])
            alive[idx[down]] = False
            balanced[idx[~down]] += 1
            disc *= self.gamma
        return y * (1.0 - self.gamma) / 3.0, balanced

    def run(self, policy, rng: np.random.Generator) -> CartPoleRun:
        """One demonstration of a policy; its true utility is the fraction balanced."""
        trace: List[np.ndarray] = []
        y, balanced = self.simulate(np.asarray(policy)[None], rng, trace=trace)
        return CartPoleRun(y[0], float(balanced[0]) / self.n_steps, int(balanced[0]),
                           states=np.array(trace).reshape(-1, 2))

    def render(self, run: CartPoleRun) -> Tuple[List[np.ndarray], str]:
        """Return a person's view of a run: its animation's frames and a summary (views)."""
        from pf_sim_bridge import views
        return views.cartpole(run.states, self.n_steps, DT)

    def demonstrate(self, policy, rng: np.random.Generator) -> np.ndarray:
        """Features of one demonstration."""
        return self.run(policy, rng).y

    def utilities(self, policies: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Fraction balanced in one demonstration per policy (N, k) -> (N,)."""
        return self.simulate(policies, rng)[1] / self.n_steps

    def random_policy_value(self) -> float:
        """
        Return the expected fraction balanced by uniformly random actions.

        Uniformly random actions score 0 on the normalised scale.
        """
        if self._random_value is None:
            rng = np.random.default_rng(self.eval_seed)
            s = self.starts(200, rng)
            alive = np.ones(200, dtype=bool)
            balanced = np.zeros(200)
            for _ in range(self.n_steps):
                idx = np.nonzero(alive)[0]
                if len(idx) == 0:
                    break
                s[idx] = step(s[idx], rng.integers(N_ACTIONS, size=len(idx)), rng)
                down = fallen(s[idx])
                alive[idx[down]] = False
                balanced[idx[~down]] += 1
            self._random_value = float(balanced.mean()) / self.n_steps
        return self._random_value

    def optimal_value(self) -> float:
        """Return the upper bound: balanced for the whole demonstration."""
        return 1.0

    def random_triplets(self, n: int, rng: np.random.Generator):
        """
        Return n samples (s, a, s', fallen) from episodes of random actions started near upright.

        L&P's protocol: each episode starts near the equilibrium and runs until the pole
        falls; 1,000 episodes run in parallel and a fallen one restarts.
        """
        batch = min(n, 1000)
        s = self.starts(batch, rng)
        out_s, out_a, out_s2, out_t = [], [], [], []
        total = 0
        while total < n:
            a = rng.integers(N_ACTIONS, size=batch)
            s2 = step(s, a, rng)
            down = fallen(s2)
            out_s.append(s)
            out_a.append(a)
            out_s2.append(s2)
            out_t.append(down)
            total += batch
            s = np.where(down[:, None], self.starts(batch, rng), s2)
        cat = [np.concatenate(v)[:n] for v in (out_s, out_a, out_s2, out_t)]
        return tuple(cat)


class CartPoleModel:
    """
    The learner's generative model for CMA-ES: the simulator over feedback parameters.

    Rollouts are cut at `horizon` steps: with gamma = 0.95 the features ignore what comes
    after (0.95^200 < 4e-5).
    """

    n_params = N_FEEDBACK
    parameterisation = FEEDBACK
    bounds = (-np.ones(N_FEEDBACK), np.ones(N_FEEDBACK))
    x0 = np.zeros(N_FEEDBACK)
    sigma0 = 0.5

    def __init__(self, world: CartPole, horizon: int = 200):
        self.world, self.horizon, self.dim = world, int(horizon), world.dim

    def rollout(self, params: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Features of one rollout per row of params."""
        return self.world.simulate(params, rng, n_steps=self.horizon)[0]


def lspi_optimiser(world: CartPole, rng: np.random.Generator,
                   n_triplets: int = 33000) -> LSPIOptimiser:
    """Return the paper's LSPI over 33,000 random triplets, with LSTD feature expectations."""
    s, a, s2, down = world.random_triplets(n_triplets, rng)
    return LSPIOptimiser(basis(s), a, basis(s2), down, bumps(s) / 3.0,
                         basis(world.starts(64, rng)), N_ACTIONS, world.gamma,
                         parameterisation=Q_WEIGHTS)


def cmaes_optimiser(world: CartPole, rng: np.random.Generator,
                    config: Optional[CMAESConfig] = None) -> CMAESOptimiser:
    """
    CMA-ES over the feedback policy, with the simulator as generative model.

    ybar(x) is the mean of 4 rollouts (the force noise makes a demonstration stochastic).
    """
    config = config or CMAESConfig(budget=160, repeats=4, popsize=8)
    return CMAESOptimiser(CartPoleModel(world), rng, config)


def learner_lspi(rng: np.random.Generator, n_triplets: int = 33000) -> LSPIOptimiser:
    """Plugin `cartpole_lspi` (pf_ros.plugins): LSPI on the learner's own copy of the world."""
    return lspi_optimiser(CartPole(), rng, int(n_triplets))


def learner_cmaes(rng: np.random.Generator) -> CMAESOptimiser:
    """Plugin `cartpole_cmaes`: CMA-ES with the learner's own copy of the simulator."""
    return cmaes_optimiser(CartPole(), rng)
