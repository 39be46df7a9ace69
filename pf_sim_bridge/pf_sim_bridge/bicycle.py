"""
The paper's bicycle: Randlov & Alstrom (1998) balance task as in Lagoudakis & Parr (2003).

Dynamics (R&A's appendix; every constant checked against it): speed v = 10 km/h, g = 9.82,
d_CM = 0.3 m, c = 0.66 m, h = 0.94 m, l = 1.11 m, tyre radius r = 0.34 m, masses M_c = 15 kg
(bicycle), M_d = 1.7 kg (tyre), M_p = 60 kg (cyclist), M = M_c + M_p, sigma' = v / r,
I_bike = 13/3 M_c h^2 + M_p (h + d_CM)^2, I_dc = M_d r^2, I_dv = 3/2 M_d r^2,
I_dl = 1/2 M_d r^2; with phi = omega + arctan((d + w) / h), w uniform in [-0.02, 0.02] m,

    omega'' = (M h g sin phi - cos phi (I_dc sigma' theta'
               + sign(theta) v^2 (M_d r (1/r_f + 1/r_b) + M h / r_CM))) / I_bike
    theta'' = (T - I_dv sigma' omega') / I_dl

1/r_f = |sin theta| / l, 1/r_b = |tan theta| / l, 1/r_CM = ((l - c)^2 + r_b^2)^-1/2 (0 when
theta = 0); time step 0.01 s, semi-implicit Euler (velocities first, as R&A's C code); the
handlebar stops at +-80 degrees; the bicycle has fallen when |omega| > 12 degrees. (rlpy's
BicycleBalancing divides arctan(d + w) by h instead of arctan((d + w) / h); not copied.)

State R^4 (omega, omega', theta, theta'), from upright rest; action R^2: handlebar torque
T in [-2, 2] N m and rider displacement d in [-0.02, 0.02] m. Policy: a 4-29-2 network,
tanh hidden and output units scaled to the action ranges, inputs scaled by (12 deg, 1 rad/s,
80 deg, 5 rad/s): 205 weights (the paper's "about 210"). A demonstration lasts up to 30,000
steps (5 minutes), cut at a fall.

Features (our choice; two sets, ``FEATURE_SETS``), per step while upright, 0 after a fall,
averaged over the 30,000 steps (a fall early leaves small features):

- ``quadratic`` (the default, D = 6): with u = omega / 12 deg and v = omega' / 2 rad/s
  clipped to [-1, 1], the monomials (1, u, u^2, v, v^2, u v) of degree <= 2 of the tilt and
  its rate, the state part of Lagoudakis & Parr's (2003) polynomial basis for this bicycle.
  The first is the fraction of the demonstration ridden. |y| <= sqrt(6); about 1 for a ride.
- ``bumps`` (D = 9, the first choice): Gaussian bumps of width 0.5 over (u, omega' / 1 rad/s)
  at the grid {-0.5, 0, 0.5} x {-1, 0, 1}, times 2/3 so that y lies in the unit ball.

True utility (the scripted user's [0, 1] scale): the mean over the 30,000 steps of
1 - (omega / 12 deg)^2, counting 0 after a fall; 1 is the upper bound (upright for the whole
demonstration), a random policy scores about 0.005. Under ``quadratic`` features it is
linear in y (y_1 - y_3): a learner that infers w from answers can represent it exactly.
Under ``bumps`` it is nearly, not exactly, linear (the centre bump is close to the integrand
near upright), and a leaning ride (one off-centre bump) is hard to tell from an upright one
from noisy answers: README, "Bicycle at M = 1".
"""
from dataclasses import dataclass, field
from typing import List, Optional, Tuple

import numpy as np

from pf_ros.cmaes import CMAESConfig, CMAESOptimiser
from pf_ros.mdp import InvalidPolicyError, PolicyShapeError
from pf_sim_bridge.policy_value import SeededValue

V, G, D_CM, C, H, L, R = 10.0 / 3.6, 9.82, 0.3, 0.66, 0.94, 1.11, 0.34
M_C, M_D, M_P = 15.0, 1.7, 60.0
M = M_C + M_P
SIGMA_DOT = V / R
I_BIKE = 13.0 / 3.0 * M_C * H ** 2 + M_P * (H + D_CM) ** 2
I_DC, I_DV, I_DL = M_D * R ** 2, 1.5 * M_D * R ** 2, 0.5 * M_D * R ** 2
DT = 0.01
OMEGA_FALL = np.pi * 12.0 / 180.0
THETA_MAX = np.pi * 80.0 / 180.0
T_MAX, D_MAX, NOISE = 2.0, 0.02, 0.02
INPUT_SCALE = np.array([OMEGA_FALL, 1.0, THETA_MAX, 5.0])
_ACTION_SCALE = np.array([T_MAX, D_MAX])

N_IN, N_HIDDEN, N_OUT = 4, 29, 2
N_PARAMS = N_HIDDEN * N_IN + N_HIDDEN + N_OUT * N_HIDDEN + N_OUT
#: a Candidate's ``parameterisation`` of the networks' weights (task ``bicycle``)
PARAMETERISATION = f'bicycle_net_{N_IN}_{N_HIDDEN}_{N_OUT}'
_TILT_CENTRES, _RATE_CENTRES = np.array([-0.5, 0.0, 0.5]), np.array([-1.0, 0.0, 1.0])
CENTRES = np.array([(a, b) for a in _TILT_CENTRES for b in _RATE_CENTRES])
BUMP_WIDTH, FEATURE_SCALE = 0.5, 2.0 / 3.0
RATE_SCALE = 2.0  # rad/s: the tilt rate's unit in the quadratic features
#: the feature sets and their dimensions; the default first
FEATURE_SETS = {'quadratic': 6, 'bumps': len(CENTRES)}
N_FEATURES = FEATURE_SETS['quadratic']


def unpack(params: np.ndarray) -> Tuple[np.ndarray, ...]:
    """Network weights (W1 (N, 29, 4), b1 (N, 29), W2 (N, 2, 29), b2 (N, 2)) of params (N, 205)."""
    n = len(params)
    i = 0
    out = []
    for shape in ((N_HIDDEN, N_IN), (N_HIDDEN,), (N_OUT, N_HIDDEN), (N_OUT,)):
        size = int(np.prod(shape))
        out.append(params[:, i:i + size].reshape((n,) + shape))
        i += size
    return tuple(out)


def check_policies(params) -> np.ndarray:
    """Network weights as floats (N, 205), or InvalidPolicyError naming the problem."""
    try:
        arr = np.atleast_2d(np.asarray(params, dtype=float))
    except (TypeError, ValueError) as exc:
        raise InvalidPolicyError(f'a bicycle policy must be numbers: {exc}') from None
    if arr.ndim != 2 or arr.shape[1] != N_PARAMS:
        raise PolicyShapeError(f'a bicycle policy is {N_PARAMS} network weights, '
                               f'got shape {np.shape(params)}')
    if not np.all(np.isfinite(arr)):
        raise InvalidPolicyError('a bicycle policy holds NaN or infinite weights')
    return arr


def actions(net: Tuple[np.ndarray, ...], states: np.ndarray) -> np.ndarray:
    """(T, d) of each network on its state (N, 4) -> (N, 2)."""
    w1, b1, w2, b2 = net
    hidden = np.tanh((w1 @ (states / INPUT_SCALE)[:, :, None])[:, :, 0] + b1)
    out = np.tanh((w2 @ hidden[:, :, None])[:, :, 0] + b2)
    return out * _ACTION_SCALE


def step(states: np.ndarray, torque: np.ndarray, displacement: np.ndarray,
         rng: np.random.Generator) -> np.ndarray:
    """One 0.01 s step of every state (N, 4)."""
    omega, domega, theta, dtheta = states.T
    phi = omega + np.arctan((displacement + rng.uniform(-NOISE, NOISE, len(states))) / H)
    sin_t = np.abs(np.sin(theta))
    cos_t = np.abs(np.cos(theta))
    # 1/r_f + 1/r_b = (|sin| + |tan|) / l; 1/r_CM = |sin| / sqrt((l - c)^2 sin^2 + l^2 cos^2)
    curv = M_D * R * (sin_t + sin_t / cos_t) / L + M * H * sin_t / np.sqrt(
        ((L - C) * sin_t) ** 2 + (L * cos_t) ** 2)
    ddomega = (M * H * G * np.sin(phi) - np.cos(phi) * (
        I_DC * SIGMA_DOT * dtheta + np.sign(theta) * V ** 2 * curv)) / I_BIKE
    ddtheta = (torque - I_DV * SIGMA_DOT * domega) / I_DL
    out = np.empty_like(states)
    out[:, 1] = domega + DT * ddomega
    out[:, 0] = omega + DT * out[:, 1]
    out[:, 3] = dtheta + DT * ddtheta
    out[:, 2] = theta + DT * out[:, 3]
    stop = np.abs(out[:, 2]) > THETA_MAX
    if stop.any():
        out[stop, 2] = np.sign(out[stop, 2]) * THETA_MAX
        out[stop, 3] = 0.0
    return out


def bumps(states: np.ndarray) -> np.ndarray:
    """Return the 9 per-step bump features of each state (N, 4) -> (N, 9), before averaging."""
    k = -0.5 / BUMP_WIDTH ** 2
    tilt = np.exp(k * (states[:, :1] / OMEGA_FALL - _TILT_CENTRES) ** 2)    # (N, 3)
    rate = np.exp(k * (states[:, 1:2] - _RATE_CENTRES) ** 2)                # (N, 3)
    return FEATURE_SCALE * (tilt[:, :, None] * rate[:, None, :]).reshape(len(states), -1)


def quadratic(states: np.ndarray) -> np.ndarray:
    """Return the 6 per-step monomials (1, u, u^2, v, v^2, u v) of each state (N, 4) -> (N, 6)."""
    u = states[:, 0] / OMEGA_FALL
    v = np.clip(states[:, 1] / RATE_SCALE, -1.0, 1.0)
    return np.stack([np.ones_like(u), u, u * u, v, v * v, u * v], axis=1)


_PER_STEP = {'quadratic': quadratic, 'bumps': bumps}


@dataclass
class BicycleRun:
    """One demonstration: features, true utility, steps ridden before a fall."""

    y: np.ndarray
    utility: float
    steps: int
    error: Optional[str] = None
    #: the ride's states (tilt, tilt rate, handlebar angle, its rate) after each step
    states: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))

    @property
    def length(self) -> int:
        """Return the control steps of the demonstration (it ends at a fall)."""
        return self.steps


class Bicycle(SeededValue):
    """The world: batched simulation, demonstrations, true utilities and the optimum."""

    check_policies = staticmethod(check_policies)
    parameterisations = {PARAMETERISATION: N_PARAMS}

    def __init__(self, n_steps: int = 30000, n_eval: int = 4, eval_seed: int = 19980724,
                 features: str = 'quadratic'):
        if features not in FEATURE_SETS:
            raise ValueError(f'features must be one of {sorted(FEATURE_SETS)}, got {features!r}')
        self.n_steps, self.n_eval, self.eval_seed = int(n_steps), int(n_eval), int(eval_seed)
        self.features = features
        self.dim = FEATURE_SETS[features]
        self._per_step = _PER_STEP[features]
        self.n_params = N_PARAMS
        self._random_value: Optional[float] = None

    def simulate(self, params, rng: np.random.Generator, n_steps: Optional[int] = None,
                 controller=None, trace: Optional[List[np.ndarray]] = None):
        """
        Ride every policy (N, 205) in parallel from upright rest, cut at its fall.

        Returns the per-step sums of the features (N, dim) and of 1 - (omega / 12 deg)^2 (N,)
        and the steps ridden (N,). `controller(idx, states) -> (T, d)` replaces the networks;
        trace, when given, receives the first policy's state (4,) after each step it rides.
        """
        n_steps = self.n_steps if n_steps is None else int(n_steps)
        net = None
        if controller is None:
            pol = check_policies(params)
            n = len(pol)
            net = unpack(pol)
        else:
            n = int(params)
        s = np.zeros((n, 4))
        feat = np.zeros((n, self.dim))
        upright = np.zeros(n)
        steps = np.zeros(n, dtype=int)
        idx = np.arange(n)
        sub = net
        with np.errstate(over='ignore', invalid='ignore'):
            for _ in range(n_steps):
                if controller is None:
                    a = actions(sub, s)
                else:
                    a = controller(idx, s)
                s = step(s, a[:, 0], a[:, 1], rng)
                ok = np.abs(s[:, 0]) <= OMEGA_FALL   # NaN states count as fallen
                if not ok.all():
                    idx, s = idx[ok], s[ok]
                    if net is not None:
                        sub = tuple(p[ok] for p in sub)
                    if len(idx) == 0:
                        break
                feat[idx] += self._per_step(s)
                upright[idx] += 1.0 - (s[:, 0] / OMEGA_FALL) ** 2
                steps[idx] += 1
                if trace is not None and idx[0] == 0:
                    trace.append(s[0].copy())
        return feat, upright, steps

    def run(self, policy, rng: np.random.Generator) -> BicycleRun:
        """One demonstration of 30,000 steps (cut at a fall)."""
        trace: List[np.ndarray] = []
        feat, upright, steps = self.simulate(np.asarray(policy, dtype=float)[None], rng,
                                             trace=trace)
        return BicycleRun(feat[0] / self.n_steps, float(upright[0]) / self.n_steps,
                          int(steps[0]), states=np.array(trace).reshape(-1, 4))

    def render(self, run: BicycleRun) -> Tuple[List[np.ndarray], str]:
        """Return a person's view of a ride: its animation's frames and a summary (views)."""
        from pf_sim_bridge import views
        return views.bicycle(run.states, self.n_steps, DT, OMEGA_FALL)

    def demonstrate(self, policy, rng: np.random.Generator) -> np.ndarray:
        """Features of one demonstration."""
        return self.run(policy, rng).y

    def utilities(self, policies: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Return the true utility of one demonstration per policy (N, 205) -> (N,)."""
        _, upright, _ = self.simulate(policies, rng)
        return upright / self.n_steps

    def random_policy_value(self) -> float:
        """Return the true utility of uniformly random actions (0 on the normalised scale)."""
        if self._random_value is None:
            rng = np.random.default_rng(self.eval_seed)

            def controller(idx, s):
                return rng.uniform(-1, 1, size=(len(idx), 2)) * np.array([T_MAX, D_MAX])
            _, upright, _ = self.simulate(200, rng, controller=controller)
            self._random_value = float(np.mean(upright)) / self.n_steps
        return self._random_value

    def optimal_value(self) -> float:
        """Return the upper bound: upright for the whole demonstration."""
        return 1.0


class BicycleModel:
    """
    The learner's generative model for CMA-ES: the simulator, over shorter horizons.

    A search rollout rides `horizon` steps (500 = 5 s); what optimise() returns is confirmed
    by `validate`, a ride of `validate_horizon` steps (3,000 = 30 s). Features estimate the
    demonstration's: a fall at step k gives the sums over the k steps divided by 30,000
    (exactly the demonstration's, had it fallen there); a ride that lasts the horizon is taken
    to go on as it did, so its features are the sums divided by the horizon.
    """

    n_params = N_PARAMS
    parameterisation = PARAMETERISATION
    x0 = np.zeros(N_PARAMS)
    sigma0 = 0.5

    def __init__(self, world: Bicycle, horizon: int = 500, validate_horizon: int = 3000):
        self.world, self.dim = world, world.dim
        self.horizon, self.validate_horizon = int(horizon), int(validate_horizon)

    def _features(self, params: np.ndarray, rng: np.random.Generator,
                  horizon: int) -> np.ndarray:
        feat, _, steps = self.world.simulate(params, rng, n_steps=horizon)
        denom = np.where(steps >= horizon, horizon, self.world.n_steps)
        return feat / denom[:, None]

    def rollout(self, params: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Estimated features of one demonstration per row of params (short ride)."""
        return self._features(params, rng, self.horizon)

    def validate(self, params: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Return the same estimate from a longer ride."""
        return self._features(params, rng, self.validate_horizon)


def cmaes_optimiser(world: Bicycle, rng: np.random.Generator,
                    config: Optional[CMAESConfig] = None) -> CMAESOptimiser:
    """
    CMA-ES on the network weights with the simulator as generative model.

    ybar(x) is one rollout (the displacement noise barely changes a ride).
    """
    return CMAESOptimiser(BicycleModel(world), rng, config or default_config())


def default_config() -> CMAESConfig:
    """
    Return the bicycle's CMA-ES configuration.

    Budget 600 rollouts per call, populations of 30, a search stops at its first
    generation that raises the archive's best by less than 0.1%.
    """
    return CMAESConfig(budget=600, repeats=1, popsize=30, patience=1, min_gain=1e-3)


def learner_cmaes(rng: np.random.Generator, horizon: int = 500,
                  validate_horizon: int = 3000, features: str = 'quadratic') -> CMAESOptimiser:
    """Plugin `bicycle_cmaes` (pf_ros.plugins): CMA-ES on the learner's copy of the simulator."""
    model = BicycleModel(Bicycle(features=str(features)), int(horizon), int(validate_horizon))
    return CMAESOptimiser(model, rng, default_config())
