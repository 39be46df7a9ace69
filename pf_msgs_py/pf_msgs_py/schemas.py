"""The suite's message schemas as plain dataclasses (no middleware import).

Every message travels as JSON inside ``std_msgs/msg/String``; ``codec.py`` adds the ``schema``
name and ``version`` fields and validates on decode. Field types are restricted to what the
validator understands: ``int``, ``float`` (finite), ``str``, ``bool``, ``List[...]`` of those,
``List[List[int]]``, ``Dict[str, int]`` and ``Optional[...]`` of those.
"""
from dataclasses import dataclass, field
from typing import Dict, List, Optional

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
    steps: int = 0  # tabular over time: `actions` holds `steps` rows of n_states (0: one row)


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
    transitions: List[List[int]] = field(default_factory=list)  # observed (s, a, s') moves
    executor: str = ''


@dataclass
class Transitions:
    """Executor -> learner: a discrete world's description (state features, start, discount,
    horizon) and random (s, a, s') triplets for the learner's transition model."""

    task: str
    n_states: int
    n_actions: int
    triplets: List[List[int]]
    state_features: List[List[float]] = field(default_factory=list)
    start: int = 0
    gamma: float = 0.95
    horizon: int = 0


@dataclass
class Score:
    """Executor -> scripted feedback only: the task's hidden true utility of a demonstration."""

    policy_id: int
    task: str
    true_utility: float
    subject: str = 'demonstration'
    iteration: int = 0
    normalised: Optional[float] = None
    success: bool = False
    session: str = ''


@dataclass
class Query:
    """Learner -> feedback: is the new demonstration better than the best so far?"""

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


@dataclass
class BestPolicy:
    """Learner (transient local): the policy to deploy now, optimal for the posterior-mean
    utility (the paper's output), with the best demonstrated policy id for reference."""

    iteration: int
    task: str
    best_policy_id: Optional[int] = None
    kind: str = 'tabular'
    actions: List[int] = field(default_factory=list)
    params: List[float] = field(default_factory=list)
    parameterisation: str = ''
    w_mean: List[float] = field(default_factory=list)
    session: str = ''
    steps: int = 0  # as Candidate.steps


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
SCHEMA_VERSION = 1
