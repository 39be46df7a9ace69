"""
The suite's message schemas as plain dataclasses (no middleware import).

Every message travels as JSON inside ``std_msgs/msg/String``; ``codec.py`` adds the ``schema``
name and ``version`` fields and validates on decode. Each schema has its own version
(:data:`VERSIONS`); a change bumps it and adds an upgrade from the previous version
(:data:`UPGRADES`), so every earlier version still decodes (recorded bags stay readable).

Field types are restricted to what the validator understands: ``int``, ``float`` (finite),
``str``, ``bool``, ``List[...]`` of those, ``List[List[int]]``, ``Dict[str, int]`` and
``Optional[...]`` of those.
"""
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, List, Optional, Tuple

WINNERS = ('new', 'best', 'tie', 'skip')
#: A Preference with this winner retracts the answer to its query (the last one given).
UNDO = 'undo'
SOURCES = ('human', 'scripted')
COMMANDS = ('reset', 'save', 'replay_best', 'stop')
POLICY_KINDS = ('tabular', 'vector')
SCORE_SUBJECTS = ('demonstration', 'recommendation')


@dataclass
class Candidate:
    """Learner -> executor: a policy to demonstrate."""

    policy_id: int
    task: str
    kind: str = 'tabular'
    actions: List[int] = field(default_factory=list)
    params: List[float] = field(default_factory=list)
    parameterisation: str = ''
    iteration: int = 0
    session: str = ''
    #: version 2: decision steps of a time-dependent tabular policy; ``actions`` then holds
    #: ``steps`` rows of ``n_states`` actions, row t used at step t (0: stationary, one row)
    steps: int = 0
    #: version 3: the executor (node name) asked to run it; '' = any executor
    executor: str = ''
    #: version 4: the features the learner's own model expects of the policy (its ybar(x));
    #: beside a ``vector`` policy, how far the robot's demonstration lands from the learner's
    #: nominal model shows in ``|features - expected|`` (empty: not given)
    expected: List[float] = field(default_factory=list)
    #: version 4 (also): True: the policy is already demonstrated and only a Score of a run
    #: of it is asked for (the archived run's score was lost with every node that had it)
    score_only: bool = False


@dataclass
class Demonstration:
    """Executor -> learner: the features of one run of a candidate."""

    policy_id: int
    task: str
    features: List[float]
    length: int = 0
    wall_time_s: float = 0.0
    errors: List[str] = field(default_factory=list)
    frames_path: str = ''
    #: version 2: the observed (s, a, s') triplets of the run (may be empty)
    transitions: List[List[int]] = field(default_factory=list)
    #: version 2: which executor ran it (its node name)
    executor: str = ''
    #: version 3: the session of the candidate it demonstrates ('' = unknown, an old sender)
    session: str = ''
    #: version 3: this run's id, shared with its Score ('' = unknown)
    run: str = ''


@dataclass
class Transitions:
    """
    Executor -> learner: a discrete world's description and random triplets.

    State features, start, discount and horizon, and random (s, a, s') triplets for the
    learner's transition model.
    """

    task: str
    n_states: int
    n_actions: int
    triplets: List[List[int]]
    state_features: List[List[float]] = field(default_factory=list)
    start: int = 0
    gamma: float = 0.95
    horizon: int = 0
    #: version 2: the executor (node name) that describes the world and will run candidates
    executor: str = ''


@dataclass
class Score:
    """
    Executor -> scripted feedback only: the task's hidden true utility of a demonstration.

    ``subject`` 'recommendation': of the learner's recommendation (BestPolicy) instead, a
    policy of its own that is not a demonstration; ``policy_id`` is then the best so far's
    (BestPolicy.best_policy_id, for reference), ``iteration`` the answers it follows.
    """

    policy_id: int
    task: str
    true_utility: float
    subject: str = 'demonstration'
    iteration: int = 0
    normalised: Optional[float] = None
    success: bool = False
    session: str = ''
    #: version 2: the run (Demonstration.run) it scores ('' = unknown, or a recommendation)
    run: str = ''


@dataclass
class Query:
    """Learner -> feedback: ask whether the new demonstration beats the best so far."""

    query_id: int
    new_policy_id: int
    best_policy_id: int
    iteration: int = 0
    session: str = ''


@dataclass
class Preference:
    """Feedback node -> learner: the strict answer to one query."""

    query_id: int
    winner: str
    source: str = 'human'
    latency_s: float = 0.0
    #: version 2: the session of the query it answers ('' = unknown, an old sender)
    session: str = ''


@dataclass
class Status:
    """Learner (transient local): where the session stands."""

    node: str
    state: str
    iteration: int = 0
    n_queries: int = 0
    n_answers: int = 0
    open_query_id: Optional[int] = None
    best_policy_id: Optional[int] = None
    task: str = ''
    w_mean: List[float] = field(default_factory=list)
    w_spread: List[float] = field(default_factory=list)
    noise_estimate: Optional[float] = None
    rejected: Dict[str, int] = field(default_factory=dict)
    rejected_total: int = 0
    last_rejection: str = ''
    session: str = ''
    #: version 2: how far a long start-up task (the executor's triplets) is, 0..1; None: n/a
    progress: Optional[float] = None
    #: version 3 (learner): the candidate whose demonstration it waits for, if any
    pending_policy_id: Optional[int] = None
    #: version 4 (learner): the query of the last answer stored (what an undo retracts), if any
    last_answer_id: Optional[int] = None


@dataclass
class BestPolicy:
    """
    Learner (transient local): the policy to deploy now.

    Optimal for the posterior-mean utility (the paper's output), with the best demonstrated
    policy id for reference.
    """

    iteration: int
    task: str
    best_policy_id: Optional[int] = None
    kind: str = 'tabular'
    actions: List[int] = field(default_factory=list)
    params: List[float] = field(default_factory=list)
    parameterisation: str = ''
    w_mean: List[float] = field(default_factory=list)
    session: str = ''
    #: version 2: as Candidate.steps
    steps: int = 0


@dataclass
class Command:
    """Any -> a node: a control action (reset, save, replay_best, stop)."""

    command: str
    target: str = ''
    request_id: int = 0


@dataclass
class Feedback:
    """A person's answer as parsed from lenient ``/pf/feedback`` text."""

    winner: str
    query_id: Optional[int] = None


SCHEMAS = {
    'pf_msgs/Candidate': Candidate,
    'pf_msgs/Demonstration': Demonstration,
    'pf_msgs/Transitions': Transitions,
    'pf_msgs/Score': Score,
    'pf_msgs/Query': Query,
    'pf_msgs/Preference': Preference,
    'pf_msgs/Status': Status,
    'pf_msgs/BestPolicy': BestPolicy,
    'pf_msgs/Command': Command,
    'pf_msgs/Feedback': Feedback,
}
SCHEMA_NAMES = {cls: name for name, cls in SCHEMAS.items()}
#: the first version of every schema
SCHEMA_VERSION = 1
#: the current version of each schema (what ``encode`` writes)
VERSIONS: Dict[str, int] = {name: SCHEMA_VERSION for name in SCHEMAS}
VERSIONS.update({'pf_msgs/Candidate': 4, 'pf_msgs/Demonstration': 3, 'pf_msgs/Status': 4,
                 'pf_msgs/BestPolicy': 2, 'pf_msgs/Transitions': 2, 'pf_msgs/Preference': 2,
                 'pf_msgs/Score': 2})

Upgrade = Callable[[Dict[str, Any]], Dict[str, Any]]


def added(**defaults: Any) -> Upgrade:
    """Return an upgrade adding fields with their defaults (refused if the old body has them)."""
    def upgrade(data: Dict[str, Any]) -> Dict[str, Any]:
        for name in defaults:
            if name in data:
                raise KeyError(name)
        return {**data, **defaults}
    return upgrade


#: (schema, version v) -> the upgrade of a version-v body to version v + 1
UPGRADES: Dict[Tuple[str, int], Upgrade] = {
    ('pf_msgs/Candidate', 1): added(steps=0),
    ('pf_msgs/Candidate', 2): added(executor=''),
    ('pf_msgs/Candidate', 3): added(expected=[], score_only=False),
    ('pf_msgs/Transitions', 1): added(executor=''),
    ('pf_msgs/Demonstration', 1): added(transitions=[], executor=''),
    ('pf_msgs/Demonstration', 2): added(session='', run=''),
    ('pf_msgs/Score', 1): added(run=''),
    ('pf_msgs/Status', 1): added(progress=None),
    ('pf_msgs/Status', 2): added(pending_policy_id=None),
    ('pf_msgs/Status', 3): added(last_answer_id=None),
    ('pf_msgs/Preference', 1): added(session=''),
    ('pf_msgs/BestPolicy', 1): added(steps=0),
}
