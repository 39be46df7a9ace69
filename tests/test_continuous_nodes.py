"""The humanoid's continuous tasks through the node graph (local backend).

The learner builds its optimiser from the plugin its parameters name (its own nominal robot),
sends parameter vectors; the executor runs them on its robot and sends the features back;
bad vectors and bad plugin parameters are refused with a reason and counted, never a crash.
"""
import numpy as np
import pytest

from pf_msgs_py import BestPolicy, Candidate, decode, Demonstration, Score
from pf_ros.learner_core import LearnerConfig, LearnerCore
from pf_ros.runtime import latched
from pf_ros.runtime.local import LocalBus, LocalRuntime, spin_all
from pf_ros.session_store import SessionStore
from pf_sim_bridge.executor_core import ExecutorConfig, ExecutorCore
from pf_sim_bridge.humanoid.continuous import example_params, N_FEATURES, N_PARAMS
from pf_sim_bridge.humanoid.continuous import PARAMETERISATION

#: a quick learner: few samples, one short sequence, a small rollout budget on 1 s rollouts
QUICK = {'task': 'nao_reach', 'optimiser': 'nao_reach_cmaes', 'n_samples': 200,
         'restarts': 1, 'max_steps': 2,
         'optimiser_options': '{budget: 12, processes: 1, duration: 1.0}'}


@pytest.fixture(scope='module')
def executor():
    core = ExecutorCore(ExecutorConfig(task='nao_reach'))
    yield core
    core.world.close()


def test_a_session_over_the_local_graph_sends_vectors_and_scores_recommendations():
    from pf_ros.feedback_node import FeedbackNode
    from pf_ros.learner_node import LearnerNode
    from pf_sim_bridge.executor_node import ExecutorNode
    bus = LocalBus()
    rts = {name: LocalRuntime(name, bus, parameters=params) for name, params in (
        ('executor', {'task': 'nao_reach'}), ('learner', dict(QUICK)),
        ('feedback', {}), ('probe', {}))}
    nodes = [ExecutorNode(rts['executor']), LearnerNode(rts['learner']),
             FeedbackNode(rts['feedback'])]
    got = {'candidate': [], 'demonstration': [], 'score': []}
    for topic, cls in (('candidate', Candidate), ('demonstration', Demonstration),
                       ('score', Score)):
        rts['probe'].create_subscription(f'/pf/{topic}',
                                         lambda d, t=topic, c=cls: got[t].append(decode(d, c)),
                                         latched(500))
    try:
        assert spin_all(list(rts.values()), lambda: len(
            [s for s in got['score'] if s.subject == 'recommendation']) >= 1, timeout_s=120)
    finally:
        for node in nodes:
            node.close()
    cand = got['candidate'][0]
    assert cand.kind == 'vector' and len(cand.params) == N_PARAMS and cand.actions == []
    assert cand.parameterisation == PARAMETERISATION and len(cand.expected) == N_FEATURES
    demo = got['demonstration'][0]
    assert demo.policy_id == cand.policy_id and len(demo.features) == N_FEATURES
    assert demo.length == 200  # 4 s of 50 Hz control ticks on the executor's robot
    recs = [s for s in got['score'] if s.subject == 'recommendation']
    assert all(s.normalised is not None and s.true_utility >= 0 for s in recs)
    learner = nodes[1].core
    assert learner.status().rejected_total == 0 and nodes[0].core.status().rejected_total == 0
    assert learner.loop.optimiser.rollouts_run > 0


def _candidate(**kw):
    fields = {'policy_id': 0, 'task': 'nao_reach', 'kind': 'vector',
              'params': example_params('raise_right').tolist(),
              'parameterisation': PARAMETERISATION, 'session': 's'}
    fields.update(kw)
    return Candidate(**fields)


@pytest.mark.parametrize('change,reason', [
    ({'kind': 'tabular', 'actions': [0, 1], 'params': []}, 'candidate:unsupported_kind'),
    ({'parameterisation': 'bicycle_4_29_2'}, 'candidate:wrong_parameterisation'),
    ({'params': [0.1] * (N_PARAMS - 1)}, 'candidate:wrong_dimension'),
    ({'params': [2.0] * N_PARAMS}, 'candidate:invalid_policy'),
    ({'task': 'nao_wave'}, 'candidate:wrong_task'),
])
def test_bad_vector_candidates_are_refused_and_counted(executor, change, reason):
    before = dict(executor.rejected)
    steps = executor.world.robot.steps
    out = executor.on_candidate(_candidate(policy_id=100, **change))
    assert [k for k, _ in out] == ['status']
    assert executor.rejected[reason] == before.get(reason, 0) + 1
    assert executor.world.robot.steps == steps  # the robot never moved


def test_executor_runs_a_vector_and_scores_a_recommendation_on_its_recorded_optimum(executor):
    out = dict(executor.on_candidate(_candidate(policy_id=1)))
    demo, score = out['demonstration'], out['score']
    assert len(demo.features) == N_FEATURES and demo.errors == []
    assert 0.8 < score.true_utility <= 1.0  # the hand-made raise holds the hand up
    rest = dict(executor.on_candidate(_candidate(policy_id=2,
                                                 params=example_params('rest').tolist())))
    assert rest['score'].true_utility < 0.1
    best = BestPolicy(iteration=1, task='nao_reach', kind='vector',
                      params=example_params('raise_right').tolist(),
                      parameterisation=PARAMETERISATION)
    (_, rec), = executor.on_best_policy(best)
    world = executor.world
    assert rec.normalised == pytest.approx(
        (rec.true_utility - world.random_policy_value())
        / (world.optimal_value() - world.random_policy_value()))
    assert rec.normalised > 0.9 and rec.success == (rec.normalised >= 0.95)


@pytest.mark.parametrize('params,reason', [
    ({'optimiser': 'no_such_plugin'}, 'parameter:bad_optimiser'),
    ({'optimiser_options': '[1, 2]'}, 'parameter:bad_optimiser'),
    ({'optimiser_options': '{budget: 12, nonsense: 3}'}, 'parameter:bad_optimiser'),
    ({'optimiser_options': '{budget: [oops'}, 'parameter:bad_optimiser'),
])
def test_a_bad_plugin_parameter_is_refused_and_the_learner_waits(params, reason):
    core = LearnerCore(LearnerConfig(**dict(QUICK, **params)))
    out = core.begin()
    assert [k for k, _ in out] == ['status']
    assert core.rejected == {reason: 1} and core.state == 'waiting_world'
    assert core.last_rejection.startswith(reason)


def test_a_vector_session_resumes_from_its_store(tmp_path):
    config = LearnerConfig(**dict(QUICK, optimiser_options='{budget: 12, processes: 1, '
                                                           'duration: 0.5}'))
    store = SessionStore(str(tmp_path / 's'))
    core = LearnerCore(config, store)
    (_, first), = [o for o in core.begin() if o[0] == 'candidate']
    rng = np.random.default_rng(0)
    out = core.on_demonstration(Demonstration(policy_id=first.policy_id, task='nao_reach',
                                              features=rng.uniform(0, .2, N_FEATURES).tolist()))
    (_, second), = [o for o in out if o[0] == 'candidate']
    core.close()
    store.close()
    again = LearnerCore(LearnerConfig(**dict(QUICK, optimiser_options=config.optimiser_options)),
                        SessionStore(str(tmp_path / 's')))
    (_, resent), = [o for o in again.begin() if o[0] == 'candidate']
    again.close()
    assert again.resumed and resent.policy_id == second.policy_id
    assert resent.params == pytest.approx(second.params)  # floats, not truncated to ints


def test_a_plugin_learner_refuses_a_discrete_world_description():
    from pf_msgs_py import Transitions
    core = LearnerCore(LearnerConfig(**QUICK))
    out = core.on_transitions(Transitions(task='nao_reach', n_states=2, n_actions=1,
                                          triplets=[[0, 0, 1]]))
    assert [k for k, _ in out] == ['status'] and core.rejected == {'transitions:unexpected': 1}
    assert core.loop is None  # no tabular model was built in place of the plugin's


@pytest.mark.parametrize('task', ['nao_reach', 'nao_wave', 'nao_balance'])
def test_each_continuous_task_has_a_recorded_optimum_above_random_parameters(task):
    import json
    from pf_sim_bridge.executor_core import make_world
    from pf_sim_bridge.humanoid.continuous import OPTIMA_PATH
    world = make_world(task)
    try:
        assert 0.0 < world.random_policy_value() < world.optimal_value() <= 1.0
        entry = json.load(open(OPTIMA_PATH, encoding='utf-8'))['tasks'][task[len('nao_'):]]
        assert entry['command'].startswith('scripts/humanoid_optimum.sh')
        assert len(entry['params']) == N_PARAMS and entry['evaluations'] >= 500
        # the record reproduces: its parameters score its optimum on the executor's robot
        assert world.policy_value(np.array(entry['params'])) == pytest.approx(
            world.optimal_value(), abs=1e-9)
    finally:
        world.close()
    with pytest.raises(ValueError, match='one target'):
        make_world(task, 'right_hand_up')


#: the paper's continuous worlds as executor tasks: (task, parameterisation, a valid vector)
PAPER = [('cartpole', 'cartpole_feedback_3', [0.5, 0.5, 0.0]),
         ('cartpole', 'cartpole_q_30', [0.0] * 30),
         ('bicycle', 'bicycle_net_4_29_2', [0.0] * 205)]


@pytest.mark.parametrize('task,family,params', PAPER)
def test_the_paper_worlds_run_vectors_of_their_families_and_refuse_others(task, family, params):
    core = ExecutorCore(ExecutorConfig(task=task))
    assert core.status().state == 'ready' and core.status().progress is None  # no triplets

    def send(policy_id, **kw):
        fields = {'policy_id': policy_id, 'task': task, 'kind': 'vector',
                  'params': list(params), 'parameterisation': family, 'session': 's'}
        fields.update(kw)
        return dict(core.on_candidate(Candidate(**fields)))

    out = send(1)
    demo, score = out['demonstration'], out['score']
    assert len(demo.features) == core.world.dim and demo.errors == []
    assert 1 <= demo.length <= core.world.n_steps and 0.0 <= score.true_utility <= 1.0
    # the demonstration's length is the steps it lasted: no utility is earned after a fall
    assert score.true_utility <= demo.length / core.world.n_steps + 1e-12
    other = 'nao_oscillator_22' if task == 'cartpole' else 'cartpole_feedback_3'
    for policy_id, change, reason in (
            (2, {'parameterisation': other}, 'wrong_parameterisation'),
            (3, {'params': list(params) + [0.0]}, 'wrong_dimension'),
            (4, {'params': [float('nan')] * len(params)}, 'invalid_policy'),
            (5, {'kind': 'tabular', 'params': [], 'actions': [0]}, 'unsupported_kind')):
        assert list(send(policy_id, **change)) == ['status']
        assert core.rejected[f'candidate:{reason}'] == 1, core.last_rejection
    assert core.n_demonstrations == 1
    best = BestPolicy(iteration=1, task=task, kind='vector', params=list(params),
                      parameterisation=family)
    (_, rec), = core.on_best_policy(best)
    world = core.world
    assert rec.normalised == pytest.approx(
        (rec.true_utility - world.random_policy_value()) / (1.0 - world.random_policy_value()))
    with pytest.raises(ValueError, match='one target'):
        ExecutorCore(ExecutorConfig(task=task, target='upright'))


def test_a_cartpole_feedback_out_of_its_box_is_refused():
    core = ExecutorCore(ExecutorConfig(task='cartpole'))
    out = core.on_candidate(Candidate(policy_id=1, task='cartpole', kind='vector',
                                      params=[2.0, 0.0, 0.0],
                                      parameterisation='cartpole_feedback_3', session='s'))
    assert [k for k, _ in out] == ['status']
    assert core.rejected == {'candidate:invalid_policy': 1}
    assert '[-1, 1]' in core.last_rejection


def test_a_rendered_motion_is_written_with_where_its_hands_were(executor, tmp_path):
    executor.config.render_dir = str(tmp_path)
    try:
        out = dict(executor.on_candidate(_candidate(policy_id=7)))
    finally:
        executor.config.render_dir = ''
    assert out['demonstration'].frames_path == str(tmp_path / 'policy_7.gif')
    text = (tmp_path / 'policy_7.txt').read_text()
    assert text.startswith('right hand: above the head ') and 'no fall' in text
