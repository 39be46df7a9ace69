"""
Query selection: the expected utility of selection and PF's sequence of linear problems.

Every query pits one new demonstration against the best so far y*. The next one maximises the
noise-aware expected utility of selection EUS_NL(ybar(x), y*), approached by the paper's
sequence: x_1 optimal for a w_0 drawn from the posterior, x_{i+1} optimal for the posterior mean
updated with the hypothetical answer "ybar(x_i) beats y*"; several restarts, the best kept.
All restarts advance in lockstep so the optimiser sees one batch of utilities per step.
Among the same points, `ids` selection (information-directed sampling, Russo and Van Roy 2014)
takes the one with the least shortfall of EUS_NL per unit of what its answer would tell; `kg`
the one whose answers would most raise the value of the recommendation (the knowledge gradient,
KG*); `auto` (the learner's default) takes `ids` where the optimiser is exact and `eus_nl`
elsewhere. Once the best so far has stood for a while, the loop may add the goals of the places
no demonstration has held (unheld_goals), which the sequences, climbing from the posterior,
never propose.
"""
from dataclasses import dataclass, field
from typing import Any, List, Optional, Sequence, Tuple

import numpy as np
from scipy.special import comb, entr

from pf_ros.noise import answer_likelihood
from pf_ros.optimiser import LinearOptimiser, optimise
from pf_ros.posterior import Posterior
from pf_ros.prior import REACH_FULL


#: How select_query ranks the candidates: PF's highest EUS_NL, information-directed, or `auto`:
#: `ids` where the optimiser is exact (a tabular model, where the features are the states'
#: shares of time and the points are true optima), `eus_nl` where it is approximate (CMA-ES,
#: LSPI: there the features summarise a run loosely, many feature vectors are worth the same
#: to the user, and a question chosen for its information is often one only the user's noise
#: decides).
AUTO_SELECTION = 'auto'
SELECTIONS = (AUTO_SELECTION, 'eus_nl', 'ids', 'kg')
#: The exponent on the shortfall in the information ratio (Russo and Van Roy's is 2; larger
#: is greedier, nearer the highest EUS_NL).
IDS_POWER = 4.0
#: select_query's `draws`: a drawn utility's optimal policy joins the candidates only if it beats
#: the best so far under at least this share of the posterior. The rest are sure losers, whose
#: answers a learner that assumes a noisier user than it has still takes for informative (on
#: the 20-posture lattice they crowd out the questions that matter).
DRAW_MIN_WIN = 0.2
#: KG*'s numbers of answers to one pair: a candidate's knowledge gradient is its best gain per
#: answer over asking about it this many times (one answer of a noisy user rarely moves the
#: recommendation; a few may).
KG_REPEATS = (1, 2, 4, 8)
#: Gains at or below this count as none (a recommendation no answer changes), so that the
#: information ratio orders those candidates rather than rounding error.
KG_TOLERANCE = 1e-9


def check_selection(selection: str) -> str:
    """Return selection if it is one of SELECTIONS, else raise ValueError naming them."""
    if selection not in SELECTIONS:
        raise ValueError(f'selection must be one of {", ".join(SELECTIONS)}, got {selection!r}')
    return selection


def resolve_selection(selection: str, optimiser: Any) -> str:
    """Return the rule a selection name means for an optimiser (`auto` by its `exact` flag)."""
    if check_selection(selection) == AUTO_SELECTION:
        return 'ids' if getattr(optimiser, 'exact', False) else 'eus_nl'
    return selection


def _utilities(posterior: Posterior, y: np.ndarray, y_best: np.ndarray):
    y = np.atleast_2d(np.asarray(y, dtype=float))
    u_new = posterior.samples @ y.T
    u_best = posterior.samples @ np.asarray(y_best, dtype=float)
    return u_new, u_best[:, None]


def eus(posterior: Posterior, y: np.ndarray, y_best: np.ndarray,
        weights: Optional[np.ndarray] = None) -> np.ndarray:
    """EUS(y, y*) = E[max(<w, y>, <w, y*>)] for each row of y (K, D) -> (K,)."""
    u_new, u_best = _utilities(posterior, y, y_best)
    w = posterior.weights if weights is None else weights
    return w @ np.maximum(u_new, u_best)


def _answers(posterior: Posterior, y: np.ndarray, y_best: np.ndarray):
    """Utilities and each sample's probability of the answer "new": (u_new, u_best, p)."""
    u_new, u_best = _utilities(posterior, y, y_best)
    p = answer_likelihood(u_new - u_best, posterior.competences[:, None], posterior.lapse)
    return u_new, u_best, p


def eus_nl(posterior: Posterior, y: np.ndarray, y_best: np.ndarray,
           weights: Optional[np.ndarray] = None) -> np.ndarray:
    """EUS_NL(y, y*) = E[P(y > y*) <w, y> + (1 - P(y > y*)) <w, y*>] under the noise model."""
    u_new, u_best, p = _answers(posterior, y, y_best)
    return _selected(u_new, u_best, p, posterior.weights if weights is None else weights)


def _selected(u_new: np.ndarray, u_best: np.ndarray, p: np.ndarray,
              weights: np.ndarray) -> np.ndarray:
    """EUS_NL from the utilities and the answer probabilities: the winner's expected utility."""
    return weights @ (u_best + p * (u_new - u_best))


def information_ratio(posterior: Posterior, y: np.ndarray, y_best: np.ndarray,
                      power: float = IDS_POWER) -> np.ndarray:
    """
    Information-directed score of each candidate row of y (K, D) -> (K,); lower is better.

    shortfall ** power / information. The shortfall is E[max(max_k <w, y_k>, <w, y*>)] less
    EUS_NL(y_k, y*): what showing y_k gives up against the best of these candidates under each
    w. The information is the mutual information between the answer and w (BALD), so a pair
    whose outcome only the user's noise decides costs more. Where M_A is learned it is a
    nuisance, averaged out of each w's answer (Posterior.competence_given_w): an answer that
    would only tell the learner how noisy its user is does not count as information about what
    they want.
    """
    u_new, u_best, p = _answers(posterior, y, y_best)
    w = posterior.weights
    best = np.maximum(u_new.max(axis=1), u_best[:, 0])
    shortfall = w @ best - _selected(u_new, u_best, p, w)
    p_w = _answer_given_w(posterior, u_new - u_best, p)
    information = _binary_entropy(w @ p_w) - w @ _binary_entropy(p_w)
    return np.maximum(shortfall, 1e-12) ** power / np.maximum(information, 1e-12)


def _answer_given_w(posterior: Posterior, gap: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Each sample's probability of the answer "new" given its w alone (N, K), M_A averaged."""
    grid = posterior.competence_grid
    if len(grid) == 1:  # M_A fixed: each sample's answer is already w's alone
        return p
    p_all = answer_likelihood(gap[:, :, None], grid, posterior.lapse)
    return np.einsum('nkm,nm->nk', p_all, posterior.competence_given_w())


def knowledge_gradient(posterior: Posterior, y: np.ndarray, y_best: np.ndarray,
                       optimiser: LinearOptimiser,
                       repeats: Sequence[int] = KG_REPEATS) -> np.ndarray:
    """
    KG* of each candidate row of y (K, D) -> (K,): the value the recommendation gains per answer.

    The recommendation is the optimum of the posterior-mean utility, valued under the posterior
    (the paper's output). For m answers to "y or y*?", each count j of answers "y" updates the
    belief; the gain is E_j[max_x <mean_j, ybar(x)>] less max_x <mean, ybar(x)>, and KG* takes
    the best gain per answer over m in `repeats` (Frazier and Powell's KG(*), for a question
    whose one answer cannot change the recommendation but a few could).
    """
    y = np.atleast_2d(np.asarray(y, dtype=float))
    uniq, inverse = np.unique(y, axis=0, return_inverse=True)
    _, _, p = _answers(posterior, uniq, y_best)
    w = posterior.weights[:, None]
    blocks = [(m, w * comb(m, j) * p ** j * (1.0 - p) ** (m - j))
              for m in repeats for j in range(m + 1)]  # (N, K): P(w, j answers "y")
    joint = np.stack([a.T @ posterior.samples for _, a in blocks])  # (J, K, D): E[w; j]
    mass = np.stack([a.sum(axis=0) for _, a in blocks])  # (J, K): P(j)
    mean = posterior.mean()
    means = joint / np.maximum(mass, np.finfo(float).tiny)[:, :, None]
    _, ybar = optimise(optimiser, np.vstack([mean[None, :], means.reshape(-1, y.shape[1])]))
    ybar = np.asarray(ybar, dtype=float)
    now = float(mean @ ybar[0])
    after = np.einsum('jkd,jkd->jk', joint, ybar[1:].reshape(joint.shape))
    m_of = np.array([m for m, _ in blocks])
    gain = np.stack([(after[m_of == m].sum(axis=0) - now) / m for m in repeats])
    return gain.max(axis=0)[np.ravel(inverse)]


def _binary_entropy(p: np.ndarray) -> np.ndarray:
    return entr(p) + entr(1.0 - p)


@dataclass
class QueryChoice:
    """The selected demonstration to show next and how it was found."""

    policy: Any
    ybar: np.ndarray
    value: float
    traces: List[List[float]] = field(default_factory=list)


def query_sequences(posterior: Posterior, y_best: np.ndarray, optimiser: LinearOptimiser,
                    w0: np.ndarray, max_steps: int = 10,
                    stop_without_gain: bool = True) -> Tuple[list, np.ndarray, np.ndarray, list]:
    """
    Run the PF sequence from each start w0 (R, D) in lockstep.

    Returns every point visited, as (policies, ybar (P, D), EUS_NL (P,), traces), where
    traces[r] lists EUS_NL along restart r's sequence. With stop_without_gain a restart stops
    at its first step without gain (a local optimum), as in the paper.
    """
    policies, ybar = optimise(optimiser, np.atleast_2d(w0))
    ybar = np.asarray(ybar, dtype=float)
    value = eus_nl(posterior, ybar, y_best)
    points_pol, points_y, points_v = list(policies), [ybar], [value]
    traces = [[float(v)] for v in value]
    active = np.arange(len(value))
    current_y, current_v = ybar, value
    for _ in range(max_steps):
        hw = posterior.hypothetical_weights(current_y - y_best)
        new_pol, new_y = optimise(optimiser, hw @ posterior.samples)
        new_y = np.asarray(new_y, dtype=float)
        new_v = eus_nl(posterior, new_y, y_best)
        for j, r in enumerate(active):
            traces[r].append(float(new_v[j]))
        points_pol.extend(new_pol)
        points_y.append(new_y)
        points_v.append(new_v)
        keep = np.ones(len(active), dtype=bool)
        if stop_without_gain:
            moved = ~np.all(np.isclose(new_y, current_y, rtol=0.0, atol=1e-9), axis=1)
            keep = (new_v > current_v + 1e-12) & moved
        active, current_y, current_v = active[keep], new_y[keep], new_v[keep]
        if len(active) == 0:
            break
    return points_pol, np.vstack(points_y), np.concatenate(points_v), traces


def select_query(posterior: Posterior, y_best: np.ndarray, optimiser: LinearOptimiser,
                 restarts: int = 10, max_steps: int = 10,
                 exclude: Sequence[np.ndarray] = (), pool: int = 0,
                 selection: str = 'eus_nl', draws: int = 0,
                 extra: Optional[Tuple[list, np.ndarray]] = None) -> QueryChoice:
    """
    Select the demonstration maximising EUS_NL vs the best so far, over `restarts` sequences.

    selection 'ids' takes instead, among the sequences' points, the least information ratio
    (information_ratio; QueryChoice.value stays its EUS_NL); 'kg' the highest knowledge
    gradient (knowledge_gradient), ties (no answer would change the recommendation) broken by
    the information ratio; 'auto' resolves by the optimiser (resolve_selection).

    With pool > restarts, `pool` utilities are drawn from the posterior and their optimal policies
    scored by EUS_NL in one batch; the sequences start from the `restarts` best of them
    (a wider, cheap search for their starting points). With draws > 0 and a selection other
    than 'eus_nl', the optimal policies of `draws` more posterior draws join the sequences'
    points, those that beat y* under at least DRAW_MIN_WIN of the posterior (questions the
    sequences, which climb EUS_NL, pass by). Points whose expected features equal
    one in `exclude` (e.g. the best so far's policy: comparing a policy with itself wastes the
    person's answer) are passed over unless nothing else was found. `extra` (policies, ybar):
    more candidates from the caller (PFLoop's unheld goals), ranked with the others, except by
    'eus_nl'.
    """
    selection = resolve_selection(selection, optimiser)
    if pool > restarts:
        w_pool = posterior.draw(pool)
        _, y_pool = optimise(optimiser, w_pool)
        v_pool = eus_nl(posterior, np.asarray(y_pool, dtype=float), y_best)
        far = ~_excluded(y_pool, exclude)
        order = np.argsort(-np.where(far, v_pool, -np.inf), kind='stable')
        w0 = w_pool[order[:restarts]]
    else:
        w0 = posterior.draw(restarts)
    policies, ybar, value, traces = query_sequences(posterior, y_best, optimiser, w0, max_steps)
    more: List[Tuple[list, np.ndarray]] = []
    if draws > 0 and selection != 'eus_nl':
        more.append(drawn_candidates(posterior, y_best, optimiser, draws))
    if extra is not None and len(extra[0]) and selection != 'eus_nl':
        more.append((list(extra[0]), np.asarray(extra[1], dtype=float)))
    for added, y_more in more:
        policies = list(policies) + list(added)
        ybar = np.vstack([ybar, y_more])
        value = np.concatenate([value, eus_nl(posterior, y_more, y_best)])
    excluded = _excluded(ybar, exclude)
    if selection == 'eus_nl':
        order = np.argsort(-value, kind='stable')
    else:
        ratio = information_ratio(posterior, ybar, y_best)
        gain = np.zeros(len(ybar))
        if selection == 'kg':
            gain = knowledge_gradient(posterior, ybar, y_best, optimiser)
            gain = np.where(gain > KG_TOLERANCE, gain, 0.0)
        order = np.lexsort((ratio, -gain))
    allowed = order[~excluded[order]]
    best = int(allowed[0]) if len(allowed) else int(order[0])
    return QueryChoice(policies[best], ybar[best], float(value[best]), traces)


def drawn_candidates(posterior: Posterior, y_best: np.ndarray, optimiser: LinearOptimiser,
                     k: int, min_win: float = DRAW_MIN_WIN) -> Tuple[list, np.ndarray]:
    """
    Return the optimal policies of k posterior draws that may beat y*, with their ybar.

    Kept: those whose utility exceeds y*'s under at least `min_win` of the posterior weight.
    """
    policies, ybar = optimise(optimiser, posterior.draw(k))
    ybar = np.asarray(ybar, dtype=float)
    u_new, u_best = _utilities(posterior, ybar, y_best)
    keep = posterior.weights @ (u_new > u_best) >= min_win
    return [p for p, kept in zip(policies, keep) if kept], ybar[keep]


#: unheld_goals: a place counts as shown once a demonstration has spent this share of its
#: (discounted) time there.
HELD_SHARE = 0.2


def unheld_goals(optimiser: LinearOptimiser, held: np.ndarray,
                 reach: Optional[np.ndarray] = None) -> Tuple[list, np.ndarray]:
    """
    Return the goals ("go to feature k and stay") no demonstration has held, with their ybar.

    held (D,): the largest share of time any demonstration spent on each feature (time-share
    features). The goals are the optimal policies of the unit utilities of the features held
    less than HELD_SHARE: the places the person has not yet seen the robot go to. reach (D,),
    the largest share of a run the robot can spend on each (TabularOptimiser.horizon_shares):
    a place it can hold for less than REACH_FULL of a run counts as shown at a share smaller
    in proportion (a posture at the end of a branch, in a short run, is shown once reached).
    """
    held = np.asarray(held, dtype=float)
    threshold = np.full(len(held), HELD_SHARE)
    if reach is not None:
        threshold *= np.clip(np.asarray(reach, dtype=float) / REACH_FULL, 1e-6, 1.0)
    unheld = np.flatnonzero(held < threshold)
    if not len(unheld):
        return [], np.zeros((0, len(held)))
    policies, ybar = optimise(optimiser, np.eye(len(held))[unheld])
    return list(policies), np.asarray(ybar, dtype=float)


def _excluded(ybar: np.ndarray, exclude: Sequence[np.ndarray]) -> np.ndarray:
    """Mask of the rows of ybar (K, D) equal to one of `exclude`."""
    ybar = np.atleast_2d(np.asarray(ybar, dtype=float))
    mask = np.zeros(len(ybar), dtype=bool)
    for e in exclude:
        mask |= np.all(np.isclose(ybar, e, rtol=0.0, atol=1e-9), axis=1)
    return mask
