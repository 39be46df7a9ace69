"""
The posterior over the user's utility weights w on the unit sphere, from their answers.

Represented by weighted samples (importance sampling with resample-move MCMC rejuvenation):
each answer reweights the samples by its likelihood under the noise model; when the effective
sample size falls, samples are resampled and moved by random-walk Metropolis steps that target
the posterior of the whole archive. A sample is a latent vector v drawn from the prior, and
w = B v / |B v| (pf_ros.prior); the steps move v. Memory is N samples plus the archive.

The user's competence M_A is either fixed or learned jointly with w: each sample then carries
an index into a grid of competences, refreshed by an exact Gibbs step, so the posterior over
M_A is the weighted histogram of those indices. The smoothness B is learned the same way, over
a grid of bases (identity first) when the learner has a graph between features.

Where the features are shares of time (they sum to one), no answer can tell w from w plus a
constant, so a centred posterior keeps w = P B v / |P B v|, P removing the mean over features:
its whole unit length goes into what the answers can see. (Uncentred, a sample whose length
is mostly that constant makes every answer look like a coin flip, which explains a user's
coin flips between equally bad demonstrations, and the belief stops learning.)

A prior may also put a share of its mass on atoms, a finite set of utilities (the places a
person may want the robot to be: pf_ros.prior.goal_utilities), each paired with every
competence: those samples never move, only their weights, so the answers weigh the atoms
exactly against the sampled law (Bayesian model averaging). Posterior.over(hypotheses) is the
exact posterior over atoms alone; the benchmarks use it for a bound, a learner told the family
its hidden utility was drawn from.
"""
from typing import Optional, Sequence, Tuple

import numpy as np
from scipy.special import logsumexp, softmax

from pf_ros.noise import answer_likelihood, answer_log_likelihood
from pf_ros.prior import direction, prior_components, PRIORS
from pf_ros.sampling import draw_log, systematic_resample

#: Competences the learner considers when it learns M_A (uniform prior over them), up to the
#: paper's noisiest user (M = 1). With 2.0 in the grid as well, the coin-flip answers between
#: equally good demonstrations early in a session made the learner doubt every answer for
#: long (gridworld corner, M_E = .25: median 25.5 queries against 16 without it; M_E = 1: 48
#: against 35); a user noisier than M = 1 tells almost nothing apart, and the lapse rate
#: still covers a stray answer.
DEFAULT_COMPETENCE_GRID = (0.05, 0.1, 0.25, 0.5, 1.0)


class Posterior:
    """
    Weighted samples of (w, M_A) given the archive of answers "winner beats loser".

    The default prior here is the paper's (uniform on the sphere); PFConfig picks the suite's.
    """

    def __init__(self, dim: int, rng: np.random.Generator, n_samples: int = 2000,
                 competence: Optional[float] = 0.25,
                 competence_grid: Sequence[float] = DEFAULT_COMPETENCE_GRID,
                 lapse: float = 0.01, mcmc_steps: int = 20, mcmc_budget: float = 1.5e7,
                 ess_fraction: float = 0.5,
                 prior: str = 'sphere', bases: Optional[np.ndarray] = None,
                 centred: bool = False,
                 atoms: Optional[Tuple[np.ndarray, np.ndarray]] = None, atom_share: float = 0.2):
        if dim < 1 or n_samples < 2:
            raise ValueError('need dim >= 1 and n_samples >= 2')
        if not 0.0 < lapse < 1.0:
            raise ValueError(f'lapse must lie in (0, 1), got {lapse!r}')
        self.dim = dim
        self.rng = rng
        self.lapse = float(lapse)
        self.mcmc_steps = int(mcmc_steps)
        if not mcmc_budget > 0:
            raise ValueError(f'mcmc_budget must be positive, got {mcmc_budget!r}')
        self.mcmc_budget = float(mcmc_budget)
        self.ess_fraction = float(ess_fraction)
        self.learn_competence = competence is None
        grid = np.asarray(competence_grid if competence is None else [competence], dtype=float)
        if np.any(grid <= 0):
            raise ValueError('competences must be positive')
        self.competence_grid = grid
        self.prior = prior
        self.components = prior_components(prior)
        #: Each sample's prior component (fixed): equal shares of the samples per component.
        self.component = np.arange(n_samples) % len(self.components)
        if bases is not None:
            bases = np.asarray(bases, dtype=float)
            if bases.ndim != 3 or bases.shape[1:] != (dim, dim) or len(bases) < 1:
                raise ValueError(f'bases must have shape (K, {dim}, {dim})')
        self.bases = bases
        self.centred = bool(centred)
        self._latent = np.zeros((n_samples, dim))
        for k, name in enumerate(self.components):
            mine = self.component == k
            self._latent[mine] = PRIORS[name][0](rng, (int(mine.sum()), dim))
        #: Samples whose utility may be smooth over the feature graph: all of them, except in
        #: a mixture, where the sphere component stays dense (no structure at all) and the
        #: heavy-tailed one carries the bumps of utility.
        self.smoothed = np.ones(n_samples, dtype=bool)
        if len(self.components) > 1 and 'sphere' in self.components:
            self.smoothed = self.component != self.components.index('sphere')
        self.b_index = (np.zeros(n_samples, dtype=int) if bases is None
                        else rng.integers(len(bases), size=n_samples) * self.smoothed)
        self.samples = self._directions(self._latent, self.b_index)
        self.m_index = rng.integers(len(grid), size=n_samples)
        self.log_weights = np.zeros(n_samples)
        self.diffs = np.zeros((0, dim))
        self.step_size = np.full(len(self.components), 0.3)  # per prior component
        #: Samples that never move (atoms), and each sample's log prior weight.
        self.fixed = np.zeros(n_samples, dtype=bool)
        self.prior_log_weights = np.zeros(n_samples)
        if atoms is not None:
            self._add_atoms(*atoms, share=atom_share)

    def _add_atoms(self, hypotheses: np.ndarray, log_prior: Optional[np.ndarray],
                   share: float) -> None:
        """Give `share` of the prior to fixed samples: each hypothesis with each competence."""
        w = np.asarray(hypotheses, dtype=float)
        if w.ndim != 2 or w.shape[1] != self.dim or len(w) < 1 or not np.all(np.isfinite(w)):
            raise ValueError(f'atoms must be a finite (K, {self.dim}) array with K >= 1')
        if np.any(np.linalg.norm(w, axis=1) == 0):
            raise ValueError('an atom of all zeros has no direction')
        lp = np.zeros(len(w)) if log_prior is None else np.asarray(log_prior, dtype=float)
        if lp.shape != (len(w),) or np.any(np.isnan(lp)) or not np.isfinite(lp.max()):
            raise ValueError(f"the atoms' log prior must be {len(w)} log weights")
        moving = int(np.sum(~self.fixed))
        if not (0.0 < share < 1.0 or (share == 1.0 and moving == 0)):
            raise ValueError(f'atom_share must lie in (0, 1), got {share!r}')
        n_m = len(self.competence_grid)
        rows, m_index = np.repeat(np.arange(len(w)), n_m), np.tile(np.arange(n_m), len(w))
        self._latent = np.vstack([self._latent, w[rows]])
        self.samples = np.vstack([self.samples, self._unit(w[rows])])
        self.b_index = np.r_[self.b_index, np.zeros(len(rows), dtype=int)]
        self.m_index = np.r_[self.m_index, m_index]
        self.component = np.r_[self.component, np.full(len(rows), len(self.components))]
        self.smoothed = np.r_[self.smoothed, np.zeros(len(rows), dtype=bool)]
        self.fixed = np.r_[self.fixed, np.ones(len(rows), dtype=bool)]
        sampled = (np.full(moving, np.log1p(-share) - np.log(moving)) if moving
                   else np.zeros(0))
        self.prior_log_weights = np.r_[sampled, np.log(share) + lp[rows] - logsumexp(lp[rows])]
        self.log_weights = self.prior_log_weights - self.prior_log_weights.max()

    @classmethod
    def over(cls, hypotheses: np.ndarray, rng: np.random.Generator,
             log_prior: Optional[np.ndarray] = None, competence: Optional[float] = 0.25,
             competence_grid: Sequence[float] = DEFAULT_COMPETENCE_GRID,
             lapse: float = 0.01, sphere_share: float = 0.0,
             n_samples: int = 2000) -> 'Posterior':
        """
        Return the exact posterior over a finite set of utility weights (K, D), normalised here.

        log_prior (K,) weighs them (default uniform). With competence None, each hypothesis is
        paired with every competence of the grid (uniform), so M_A is learned exactly too.
        sphere_share in [0, 1): that share of the prior is the uniform law on the sphere
        (`n_samples` moving samples, neither smoothed nor centred), for a family with a
        continuous kind as well (the gridworld's dense targets); the rest is the hypotheses'.
        """
        if not 0.0 <= sphere_share < 1.0:
            raise ValueError(f'sphere_share must lie in [0, 1), got {sphere_share!r}')
        if sphere_share > 0.0:
            return cls(np.shape(hypotheses)[-1], rng, n_samples=n_samples,
                       competence=competence, competence_grid=competence_grid, lapse=lapse,
                       atoms=(hypotheses, log_prior), atom_share=1.0 - sphere_share)
        w = np.atleast_2d(np.asarray(hypotheses, dtype=float))
        if len(w) == 1 and competence is not None:  # a belief needs two samples: two copies
            w = np.r_[w, w]
            log_prior = None if log_prior is None else np.r_[log_prior, log_prior]
        n_m = 1 if competence is not None else len(competence_grid)
        # as many prior draws as atoms, then none kept: the random state moves as it always has
        post = cls(max(w.shape[1], 1), rng, n_samples=max(len(w) * n_m, 2),
                   competence=competence, competence_grid=competence_grid, lapse=lapse)
        post._select(np.zeros(post.n_samples, dtype=bool))  # no sampled part: atoms only
        post._add_atoms(w, log_prior, share=1.0)
        return post

    # -- the belief ------------------------------------------------------------------------
    @property
    def n_samples(self) -> int:
        """Return the number of weighted samples."""
        return len(self.samples)

    @property
    def competences(self) -> np.ndarray:
        """Each sample's user competence M_A."""
        return self.competence_grid[self.m_index]

    @property
    def weights(self) -> np.ndarray:
        """Normalised sample weights."""
        return softmax(self.log_weights)

    def _select(self, keep: np.ndarray) -> None:
        """Keep only the samples where `keep` is True (before any answer)."""
        for name in ('_latent', 'samples', 'b_index', 'm_index', 'component', 'smoothed',
                     'fixed', 'prior_log_weights', 'log_weights'):
            setattr(self, name, getattr(self, name)[keep])

    @property
    def _moving(self) -> np.ndarray:
        """Return the indices of the samples MCMC moves (all but the atoms)."""
        return np.flatnonzero(~self.fixed)

    @property
    def component_names(self) -> Tuple[str, ...]:
        """Return the prior's components: its latent laws, then 'atoms' when it has any."""
        return self.components + (('atoms',) if self.fixed.any() else ())

    def ess(self) -> float:
        """
        Effective sample size of the weights, relative to n_samples' share per component.

        (With one component, the usual ESS; with several, n_samples times the smallest
        fraction any sampled component keeps of its own samples, so each stays a good sample;
        atoms never need resampling.)
        """
        fractions = [1.0]
        for k in range(len(self.components)):
            lw = self.log_weights[self.component == k]
            if len(lw):
                w = softmax(lw)
                fractions.append(1.0 / np.sum(w * w) / len(w))
        return float(self.n_samples * min(fractions))

    def component_posterior(self) -> np.ndarray:
        """Posterior probability of each prior component (self.component_names)."""
        return np.bincount(self.component, weights=self.weights,
                           minlength=len(self.component_names))

    def mean(self, weights: Optional[np.ndarray] = None) -> np.ndarray:
        """Posterior mean of w (not renormalised: its length shrinks as the belief spreads)."""
        return (self.weights if weights is None else weights) @ self.samples

    def spread(self) -> float:
        """1 - |E[w]|: 0 when the belief is a point, near 1 when it is uniform on the sphere."""
        return float(1.0 - np.linalg.norm(self.mean()))

    def competence_posterior(self) -> Tuple[np.ndarray, np.ndarray]:
        """Return the grid of competences and their posterior probabilities."""
        probs = np.bincount(self.m_index, weights=self.weights,
                            minlength=len(self.competence_grid))
        return self.competence_grid.copy(), probs

    def smoothness_posterior(self) -> np.ndarray:
        """Posterior probability of each smoothness basis (empty without bases)."""
        if self.bases is None:
            return np.zeros(0)
        return np.bincount(self.b_index, weights=self.weights, minlength=len(self.bases))

    def competence_given_w(self) -> np.ndarray:
        """
        P(M_A = grid[k] | w_i, the answers) for each sample (N, K), exactly over the grid.

        One column of ones when M_A is fixed. (Each sample carries one competence drawn from
        this conditional; the whole row lets a caller average the competence out.)
        """
        grid = self.competence_grid
        if len(grid) == 1:
            return np.ones((self.n_samples, 1))
        if len(self.diffs) == 0:
            return np.full((self.n_samples, len(grid)), 1.0 / len(grid))
        return softmax(self._competence_log_likelihood(self.samples), axis=1)

    def competence_mean(self) -> float:
        """Posterior mean of the user's competence M_A."""
        return float(self.weights @ self.competences)

    def draw(self, k: int) -> np.ndarray:
        """Draw k samples of w from the posterior."""
        return self.samples[self.rng.choice(self.n_samples, size=k, p=self.weights)]

    # -- likelihoods ---------------------------------------------------------------------
    def likelihood(self, diff: np.ndarray, samples: Optional[np.ndarray] = None,
                   competences: Optional[np.ndarray] = None) -> np.ndarray:
        """
        Per-sample likelihood of answers "a beats b" for gaps diff = y_a - y_b, (N,) or (N, K).

        diff may be one vector (D,) or a batch (K, D).
        """
        s = self.samples if samples is None else samples
        m = self.competences if competences is None else competences
        z = s @ np.asarray(diff, dtype=float).T
        return answer_likelihood(z, m if z.ndim == 1 else m[:, None], self.lapse)

    def log_likelihood(self, samples: np.ndarray, competences: np.ndarray) -> np.ndarray:
        """Log-likelihood of the whole archive for each sample (N,)."""
        if len(self.diffs) == 0:
            return np.zeros(len(samples))
        z = samples @ self.diffs.T
        return answer_log_likelihood(z, np.asarray(competences, dtype=float)[:, None], self.lapse)

    def hypothetical_weights(self, diff: np.ndarray) -> np.ndarray:
        """
        Weights of the belief updated with one more, hypothetical answer (nothing stored).

        diff may be one vector (D,) -> (N,), or a batch (K, D) -> (K, N).
        """
        like = self.likelihood(diff)
        w = self.weights[:, None] * like if like.ndim == 2 else self.weights * like
        w = w / w.sum(axis=0)
        return w.T if w.ndim == 2 else w

    # -- snapshots -----------------------------------------------------------------------
    _STATE = ('_latent', 'samples', 'b_index', 'm_index', 'log_weights', 'step_size')

    def state(self) -> dict:
        """
        Return a copy of everything the belief is but its archive of answer gaps.

        (To go back to it exactly: an undo, a restarted learner.) `n_gaps`: how many answer
        gaps it had seen, so that it is never restored beside another archive.
        """
        state = {k: np.copy(getattr(self, k)) for k in self._STATE}
        state['n_gaps'] = np.array(len(self.diffs))
        return state

    def set_state(self, state: dict, diffs: np.ndarray) -> None:
        """
        Return to a state taken by state(), given the answer gaps it had seen.

        ValueError (nothing changes) when the state does not fit this posterior or was taken
        after another number of gaps; KeyError when it lacks a part (a state of an older
        version).
        """
        n_gaps = int(np.asarray(state['n_gaps']))
        shapes = {'_latent': self._latent.shape, 'samples': self.samples.shape,
                  'b_index': self.b_index.shape, 'm_index': self.m_index.shape,
                  'log_weights': self.log_weights.shape, 'step_size': self.step_size.shape}
        values = {k: np.array(state[k]) for k in self._STATE}
        bad = [k for k in self._STATE if values[k].shape != shapes[k]]
        diffs = np.asarray(diffs, dtype=float).reshape(-1, self.dim)
        if bad or not all(np.all(np.isfinite(v)) for v in values.values()):
            raise ValueError(f'belief state does not fit this posterior ({bad or "not finite"})')
        if n_gaps != len(diffs):
            raise ValueError(f'belief state was taken after {n_gaps} answer gaps, not '
                             f'{len(diffs)}')
        for k, value in values.items():
            setattr(self, k, value.astype(float) if k == 'step_size' else value)
        self.diffs = diffs

    # -- learning ------------------------------------------------------------------------
    def observe(self, diff: np.ndarray) -> None:
        """Condition on one answer: the winner's features minus the loser's."""
        diff = np.asarray(diff, dtype=float)
        if diff.shape != (self.dim,) or not np.all(np.isfinite(diff)):
            raise ValueError(f'answer gap must be a finite vector of length {self.dim}')
        self.diffs = np.vstack([self.diffs, diff])
        self.log_weights = self.log_weights + np.log(self.likelihood(diff))
        self.log_weights -= self.log_weights.max()
        if self.ess() < self.ess_fraction * self.n_samples:
            self.rejuvenate()

    def rebuild(self, diffs: np.ndarray) -> None:
        """Replace the archive of answers (e.g. a restored session) and refit from the prior."""
        diffs = np.asarray(diffs, dtype=float).reshape(-1, self.dim)
        self.diffs = np.zeros((0, self.dim))
        self.log_weights = self.prior_log_weights - self.prior_log_weights.max()
        for diff in diffs:
            self.observe(diff)

    def rejuvenate(self, steps: Optional[int] = None) -> None:
        """
        Resample to equal weights, then move every sample by MCMC on the full posterior.

        Atoms are exact: they keep their weights and never move.
        """
        if self.fixed.all():
            return
        idx = np.arange(self.n_samples)
        log_weights = self.log_weights.copy()
        for k in range(len(self.components)):  # within each component, keeping its mass
            mine = np.flatnonzero(self.component == k)
            lw = self.log_weights[mine]
            idx[mine] = mine[systematic_resample(self.rng, softmax(lw))]
            log_weights[mine] = logsumexp(lw) - np.log(len(mine))
        self._latent = self._latent[idx]
        self.samples = self.samples[idx]
        self.m_index = self.m_index[idx]
        self.b_index = self.b_index[idx]
        self.log_weights = log_weights - log_weights.max()
        mv = self._moving
        planned, movers = self.rejuvenation_plan()
        if movers < len(mv):
            mv = np.sort(self.rng.choice(mv, size=movers, replace=False))
        loglik = self.log_likelihood(self.samples[mv], self.competences[mv])
        for _ in range(planned if steps is None else steps):
            loglik = self._move_w(mv, loglik)
            if self.learn_competence:
                loglik = self._gibbs_competence(mv)
            if self.bases is not None and len(self.bases) > 1:
                loglik = self._gibbs_basis(mv)

    def rejuvenation_steps(self) -> int:
        """Return the MCMC steps of one rejuvenation (see rejuvenation_plan)."""
        return self.rejuvenation_plan()[0]

    def rejuvenation_plan(self) -> Tuple[int, int]:
        """
        Return (MCMC steps, samples moved) of one rejuvenation, within mcmc_budget.

        Every moving sample makes mcmc_steps moves while their answer likelihoods fit in
        mcmc_budget; past it (a long session: its posterior is narrow and moves little per
        answer, and an answer must never wait long) fewer moves, down to one, and past one
        move's cost a random subset of the samples moves (the others keep their resampled
        values), so that no rejuvenation costs more than the budget at any archive length.
        """
        calls = 1 + self.learn_competence + (0 if self.bases is None else len(self.bases))
        moving = len(self._moving)
        per_sample = max(len(self.diffs), 1) * calls
        steps = int(np.clip(self.mcmc_budget // (moving * per_sample), 1, self.mcmc_steps))
        movers = min(moving, max(1, int(self.mcmc_budget // per_sample)))
        return steps, movers

    def _directions(self, latent: np.ndarray, b_index: np.ndarray) -> np.ndarray:
        """Return w = P B v / |P B v| for each sample's latent v and basis."""
        if self.bases is None:
            return self._unit(latent)
        return self._unit(np.einsum('nij,nj->ni', self.bases[b_index], latent))

    def _unit(self, x: np.ndarray) -> np.ndarray:
        """Rows of x made unit length, centred first when the posterior is."""
        return direction(x - x.mean(axis=-1, keepdims=True) if self.centred else x)

    def _move_w(self, mv: np.ndarray, loglik: np.ndarray) -> np.ndarray:
        """One random-walk Metropolis step on the latent v of the samples mv (symmetric)."""
        component = self.component[mv]
        latent = self._latent[mv]
        step = self.step_size[component][:, None]
        prop_v = latent + step * self.rng.standard_normal((len(mv), self.dim))
        prop = self._directions(prop_v, self.b_index[mv])
        prop_loglik = self.log_likelihood(prop, self.competences[mv])
        log_ratio = (prop_loglik - loglik + self._log_prior(prop_v, component)
                     - self._log_prior(latent, component))
        accept = np.log(self.rng.random(len(mv))) < log_ratio
        self._latent[mv[accept]] = prop_v[accept]
        self.samples[mv[accept]] = prop[accept]
        k = len(self.components)
        rate = (np.bincount(component, weights=accept, minlength=k)
                / np.maximum(np.bincount(component, minlength=k), 1))
        self.step_size = np.clip(self.step_size * np.exp(rate - 0.3), 1e-3, 1.0)
        return np.where(accept, prop_loglik, loglik)

    def _log_prior(self, latent: np.ndarray, component: np.ndarray) -> np.ndarray:
        """Log prior density of latent vectors v (N, D), each under its component (N,)."""
        out = np.zeros(len(latent))
        for k, name in enumerate(self.components):
            mine = component == k
            out[mine] = PRIORS[name][1](latent[mine])
        return out

    def _gibbs_competence(self, mv: np.ndarray) -> np.ndarray:
        """Draw the competence of each sample in mv exactly from its conditional given w."""
        grid = self.competence_grid
        if len(self.diffs) == 0:
            self.m_index[mv] = self.rng.integers(len(grid), size=len(mv))
            return np.zeros(len(mv))
        ll = self._competence_log_likelihood(self.samples[mv])
        self.m_index[mv] = draw_log(self.rng, ll)
        return ll[np.arange(len(mv)), self.m_index[mv]]

    def _competence_log_likelihood(self, samples: np.ndarray) -> np.ndarray:
        """Log-likelihood of the archive for each sample (N, D) under each competence: (N, K)."""
        z = samples @ self.diffs.T
        return np.stack([answer_log_likelihood(z, m, self.lapse) for m in self.competence_grid],
                        axis=1)

    def _gibbs_basis(self, mv: np.ndarray) -> np.ndarray:
        """Draw the smoothness basis of each sample in mv exactly from its conditional."""
        cand = self._unit(np.einsum('kij,nj->nki', self.bases, self._latent[mv]))  # (N, K, D)
        ll = np.stack([self.log_likelihood(cand[:, k], self.competences[mv])
                       for k in range(len(self.bases))], axis=1)
        self.b_index[mv] = draw_log(self.rng, ll) * self.smoothed[mv]  # others: first scale
        self.samples[mv] = cand[np.arange(len(mv)), self.b_index[mv]]
        return ll[np.arange(len(mv)), self.b_index[mv]]
