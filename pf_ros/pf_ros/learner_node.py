"""
The ``learner`` node: PF's posterior, query selection and policy optimisation on the graph.

Subscribes pf/transitions, pf/demonstration, pf/preference, pf/score (kept to send again to
a restarted feedback node, never read), pf/command; publishes pf/candidate, pf/query,
pf/score (again), pf/status, pf/best_policy, pf/utility (std_msgs/Float64MultiArray),
/diagnostics; Trigger services ~/reset and ~/save.
Run: ``ros2 run pf_ros learner --ros-args --params-file config/gridworld.yaml`` or
``pf-learner [--transport dds] --ros-args -p task:=gridworld``.
"""
import functools
import sys
from typing import Any, List, Optional

from pf_msgs_py import Command, Demonstration, Preference, Score, Transitions
from pf_ros.graph import declare, NodeShell, run_node, SERVICES, stop_requested
from pf_ros.learner_core import LearnerConfig, LearnerCore
from pf_ros.prior import PRIOR_NAMES
from pf_ros.query import SELECTIONS
from pf_ros.runtime import Runtime
from pf_ros.runtime.parameters import ParamSpec
from pf_ros.session_store import SessionStore

_D = LearnerConfig().parameters()
#: Declared parameters (LearnerConfig's but the competence grid) and their descriptors.
_SPECS = {
    'task': ParamSpec(_D['task'], "the world the session learns in; must match the executor's"),
    'competence': ParamSpec(
        _D['competence'], 'M_A, the user competence the learner assumes; live: applies from '
        'the next answer. 0 = learn it online (chosen at start-up only)',
        read_only=False, low=0.0, high=100.0),
    'prior': ParamSpec(_D['prior'], 'latent law of w', choices=PRIOR_NAMES),
    'smoothness': ParamSpec(_D['smoothness'], 'diffusion-kernel scales over the state graph, '
                            'learned from the answers',
                            constraints='each in [0, 1e4]; [0.0] turns smoothing off'),
    'n_samples': ParamSpec(_D['n_samples'], 'weighted posterior samples of w', low=10,
                           high=10_000_000),
    'mcmc_steps': ParamSpec(_D['mcmc_steps'], 'Metropolis moves per rejuvenation', low=0,
                            high=100_000),
    'mcmc_budget': ParamSpec(_D['mcmc_budget'], 'answer likelihoods per rejuvenation; past '
                             'it, fewer Metropolis moves (at least 1), then fewer samples '
                             'moved', low=0.0, high=1e15),
    'lapse': ParamSpec(_D['lapse'], 'probability that an answer is a random slip', low=0.0,
                       high=0.5),
    'restarts': ParamSpec(_D['restarts'], 'EUS_NL query-sequence restarts', low=1,
                          high=10_000),
    'max_steps': ParamSpec(_D['max_steps'], 'steps per query sequence', low=1, high=10_000),
    'pool': ParamSpec(_D['pool'], 'utilities drawn from the posterior whose optimal policies '
                      'seed the query search (off unless above restarts)', low=0, high=1_000_000),
    'draws': ParamSpec(_D['draws'], 'ids and kg selection: the optimal policies of this '
                       'many more posterior draws join the candidates, those that beat the best '
                       'so far under at least a fifth of the posterior (0: off)', low=0,
                       high=1_000_000),
    'learn_moves': ParamSpec(_D['learn_moves'], "every demonstration's (s, a, s') moves "
                             "refine the learner's model"),
    'pool_slips': ParamSpec(_D['pool_slips'], "each move's slip rate (the robot staying put) "
                            "is shrunk toward its action's rate from the other states"),
    'centred': ParamSpec(_D['centred'], 'where the features are shares of time, w has no '
                         'part along the all-ones direction, which no answer can see'),
    'goals': ParamSpec(_D['goals'], 'share of the prior on goals, places a person may want '
                       '(a connected region of up to 4 states valued alike, or a state with the '
                       'others worth less the more moves away), weighed exactly by the answers; '
                       'tabular worlds with time-share features; 0: none', low=0.0, high=0.99),
    'reach_weighted': ParamSpec(_D['reach_weighted'], 'the prior weight of a state the robot '
                                'can spend less than half the horizon in is scaled by 0.5 / that '
                                'share, so a state reached only late is as likely the goal as '
                                'one near the start; tabular worlds with time-share features'),
    'plateau_goals': ParamSpec(_D['plateau_goals'], 'ids and kg selection, time-share '
                               'features: once the best so far has stood for this many '
                               'answers, the goals ("go to s and stay") of the states no '
                               'demonstration has held for a fifth of its time (less where a '
                               'run cannot hold it for half its length) join the candidates '
                               '(0: off)', low=0, high=1_000_000),
    'selection': ParamSpec(_D['selection'], "how a query is chosen among PF's candidates: "
                           'the highest EUS_NL (eus_nl, the paper), information-directed (ids), '
                           'the knowledge gradient (kg), or auto: ids where the optimiser is '
                           'exact (tabular), else eus_nl',
                           choices=SELECTIONS),
    'seed': ParamSpec(_D['seed'], 'learner random seed', low=0, high=2 ** 31 - 1),
    'session_dir': ParamSpec(_D['session_dir'], 'folder of the durable session (SQLite); '
                             'empty: in memory'),
    'override_session': ParamSpec(_D['override_session'], 'resume a stored session although '
                                  'its parameters differ (recorded in the store)'),
    'demonstration_timeout_s': ParamSpec(
        _D['demonstration_timeout_s'], 'a candidate whose demonstration has not come back after '
        'this is re-sent, to the next executor when there are several (0: never)', low=0.0,
        high=1e6),
    'optimiser': ParamSpec(_D['optimiser'], 'continuous worlds: the optimiser plugin holding '
                           "the learner's own model of the world (entry point of "
                           'pf_ros.optimisers, or module:factory); empty: policy iteration on '
                           "the executor's triplets"),
    'optimiser_options': ParamSpec(_D['optimiser_options'], "the plugin's options, a YAML "
                                   'mapping such as "{budget: 24}"'),
}
#: every LearnerConfig field but the grid is declared; one missing above gets a bare, read-only
#: spec (tests/test_runtime_params.py checks that none is missing)
PARAMS = {name: _SPECS.get(name, ParamSpec(default)) for name, default in _D.items()
          if name != 'competence_grid'}
DEFAULTS = {name: spec.default for name, spec in PARAMS.items()}


class LearnerNode(NodeShell):
    """Shell around :class:`LearnerCore`."""

    def __init__(self, rt: Runtime):
        super().__init__(rt)
        p = declare(rt, PARAMS)
        config = LearnerConfig(**p)
        store = SessionStore(p['session_dir']) if p['session_dir'] else None
        try:
            if store is not None:
                store.claim()  # one learner per session folder
            self.core = LearnerCore(config, store, node_name=rt.node_name)
        except ValueError:
            if store is not None:
                store.close()
            raise
        self.advertise('candidate', 'query', 'status', 'best_policy', 'utility', 'score')
        self.subscribe('transitions', Transitions, self.core.on_transitions, self.core.reject)
        self.subscribe('demonstration', Demonstration, self.core.on_demonstration,
                       self.core.reject)
        self.subscribe('preference', Preference, self.core.on_preference, self.core.reject)
        self.subscribe('score', Score, self.core.on_score, self.core.reject)
        self.subscribe('command', Command, self._on_command, self.core.reject)
        for name, command in SERVICES['learner']:
            rt.create_service(name, lambda c=command: self._trigger(c))
        rt.add_on_set_parameter(self._on_parameter)
        self.count_refused_parameters(self.core.reject)
        rt.create_timer(1.0, self._tick)
        self.publish_all([('status', self.core.status())])  # and logs a damaged store's parts
        rt.logger.info(f'learner ready: task={config.task} M_A={config.competence} '
                       f'session_dir={p["session_dir"] or "(memory)"} backend={rt.backend}')
        if config.optimiser:
            rt.logger.info(f'optimiser plugin {config.optimiser}: proposing the first policy')
            self.publish_all(self.core.begin())

    def _tick(self) -> None:
        """Re-send an overdue candidate (see LearnerCore.tick); return freed memory."""
        out = self.core.tick()
        if self.core.dispatch_note:
            self.rt.logger.warning(self.core.dispatch_note)
        self.publish_all(out)
        return_freed_memory()

    def _on_command(self, msg: Command):
        if stop_requested(self.rt, msg):
            return []
        out, (ok, text) = self.core.on_command(msg)
        self.rt.logger.info(f'command {msg.command}: {text}')
        return out + [('status', self.core.status())]

    def _on_parameter(self, name: str, value) -> Optional[str]:
        """Apply a live parameter change (competence); return why it is refused, if it is."""
        if name == 'competence':
            try:
                self.core.set_competence(value)
            except ValueError as exc:
                return str(exc)
            self.publish('status', self.core.status())
        return None

    def _trigger(self, command: str):
        out, result = self.core.on_command(Command(command=command))
        self.publish_all(out + [('status', self.core.status())])
        return result

    def close(self) -> None:
        self.core.close()
        if self.core.store is not None:
            self.core.store.close()


def return_freed_memory() -> bool:
    """
    Give the heap's free pages back to the system (glibc's malloc_trim; else a no-op).

    The posterior's temporaries grow with the archive (answers x samples); freed, they stay in
    the heap, so that a long session's memory would follow its largest temporary. Trimmed
    once a second (the node's tick) they are returned. (Fixing glibc's mmap threshold did it
    too, but mapped and zeroed every temporary above it again: rejuvenation ran 2.7 times
    slower.) Returns whether anything was returned.
    """
    libc = _libc()
    return bool(libc.malloc_trim(0)) if libc is not None else False


@functools.lru_cache(maxsize=1)
def _libc() -> Optional[Any]:
    """Return glibc (loaded once), or None where it is not the C library."""
    try:
        import ctypes
        libc = ctypes.CDLL('libc.so.6')
        return libc if hasattr(libc, 'malloc_trim') else None
    except OSError:
        return None


def main(args: Optional[List[str]] = None) -> int:
    return run_node('learner', LearnerNode, args, PARAMS)


if __name__ == '__main__':
    sys.exit(main())
