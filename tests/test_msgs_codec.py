"""pf_msgs_py: round trips, strict validation with reasons, lenient feedback text."""
import json
import pathlib

import pytest

from pf_msgs_py import (
    BestPolicy, Candidate, Command, decode, decode_any, Demonstration, encode, Feedback,
    MessageError, parse_feedback, Preference, Query, SCHEMA_VERSION, SCHEMAS, Score, Status,
    Transitions, VERSIONS,
)
from pf_msgs_py import schemas

SAMPLES = [
    Candidate(policy_id=3, task='gridworld', actions=[0, 1, 4], iteration=2, session='s'),
    Candidate(policy_id=0, task='cart', kind='vector', params=[0.5, -1.0], parameterisation='k'),
    Demonstration(policy_id=3, task='gridworld', features=[0.25, 0.75], length=300,
                  wall_time_s=0.01, errors=['fell']),
    Transitions(task='g', n_states=2, n_actions=2, triplets=[[0, 1, 1], [1, 0, 0]],
                state_features=[[1.0, 0.0], [0.0, 1.0]], start=0, gamma=0.9, horizon=10),
    Score(policy_id=1, task='g', true_utility=-0.5, subject='recommendation', iteration=4,
          normalised=0.97, success=True),
    Query(query_id=7, new_policy_id=8, best_policy_id=5, iteration=6, session='abc'),
    Preference(query_id=7, winner='tie', source='scripted', latency_s=0.5),
    Status(node='learner', state='waiting_answer', open_query_id=7, w_mean=[0.1, 0.2],
           rejected={'preference:unknown_query': 2}, rejected_total=2, noise_estimate=0.3),
    BestPolicy(iteration=4, task='g', best_policy_id=5, actions=[1, 2], w_mean=[0.5, 0.5]),
    Command(command='reset', target='learner', request_id=3),
]


@pytest.mark.parametrize('msg', SAMPLES, ids=lambda m: type(m).__name__)
def test_round_trip(msg):
    text = encode(msg)
    data = json.loads(text)
    assert data['schema'] == 'pf_msgs/' + type(msg).__name__
    assert data['version'] == VERSIONS[data['schema']]
    assert decode(text, type(msg)) == msg
    assert decode_any(text) == msg


def _wire(**fields):
    body = {'schema': 'pf_msgs/Demonstration', 'version': 1, 'policy_id': 1, 'task': 'g',
            'features': [0.5, 0.5]}
    body.update(fields)
    return json.dumps({k: v for k, v in body.items() if v is not ...})


@pytest.mark.parametrize('text, reason', [
    ('not json', 'not_json'),
    ('[1, 2]', 'not_object'),
    (_wire(schema='pf_msgs/Query'), 'wrong_schema'),
    (_wire(schema=...), 'wrong_schema'),
    (_wire(version=4), 'wrong_version'),
    (_wire(version=True), 'wrong_version'),
    (_wire(features=...), 'missing_field'),
    (_wire(colour='red'), 'unknown_field'),
    (_wire(policy_id='1'), 'wrong_type'),
    (_wire(policy_id=True), 'wrong_type'),
    (_wire(policy_id=-1), 'out_of_range'),
    (_wire(features=[0.5, 'x']), 'wrong_type'),
    (_wire(features=[]), 'bad_value'),
    (_wire(features=[1.0, 1e999]), 'not_finite'),
    ('{"schema": "pf_msgs/Demonstration", "version": 1, "policy_id": 1, "task": "g", '
     '"features": [NaN]}', 'not_finite'),
    ('{"schema": "pf_msgs/Demonstration", "version": 1, "policy_id": 1, "task": "g", '
     '"features": [Infinity]}', 'not_finite'),
])
def test_strict_decode_rejects_with_reason(text, reason):
    with pytest.raises(MessageError) as err:
        decode(text, Demonstration)
    assert err.value.reason == reason
    assert str(err.value)


@pytest.mark.parametrize('msg, reason', [
    (Preference(query_id=1, winner='maybe'), 'bad_value'),
    (Preference(query_id=1, winner='new', source='robot'), 'bad_value'),
    (Command(command='explode'), 'bad_value'),
    (Candidate(policy_id=1, task='g', actions=[]), 'bad_value'),
    (Candidate(policy_id=1, task='g', kind='neural', actions=[1]), 'bad_value'),
    (Transitions(task='g', n_states=2, n_actions=2, triplets=[[0, 2, 1]]), 'out_of_range'),
    (Transitions(task='g', n_states=2, n_actions=2, triplets=[[0, 1]]), 'bad_value'),
    (Transitions(task='g', n_states=2, n_actions=2, triplets=[[0, 1, 1]],
                 state_features=[[1.0]]), 'wrong_dimension'),
    (Score(policy_id=1, task='g', true_utility=float('nan')), 'not_finite'),
    (Score(policy_id=1, task='g', true_utility=1.0, subject='vibes'), 'bad_value'),
])
def test_encode_refuses_invalid_messages(msg, reason):
    with pytest.raises(MessageError) as err:
        encode(msg)
    assert err.value.reason == reason


def test_integral_floats_accepted_as_ints():
    text = json.dumps({'schema': 'pf_msgs/Query', 'version': 1, 'query_id': 2.0,
                       'new_policy_id': 3, 'best_policy_id': 1})
    assert decode(text, Query).query_id == 2


@pytest.mark.parametrize('bad, reason', [
    (True, 'wrong_type'), (1.5, 'wrong_type'), ('1', 'wrong_type'), (2 ** 63, 'out_of_range'),
])
def test_a_long_policy_table_names_its_one_bad_entry(bad, reason):
    actions = [0, 1, 2, 3, 4] * 1500
    actions[4321] = bad
    with pytest.raises(MessageError) as err:
        encode(Candidate(policy_id=1, task='g', actions=actions, steps=300))
    assert (err.value.reason, err.value.detail.split(' ')[0]) == (reason, 'actions[4321]')


def test_long_lists_are_normalised_as_short_ones():
    text = json.dumps({'schema': 'pf_msgs/Demonstration', 'version': VERSIONS[
        'pf_msgs/Demonstration'], 'policy_id': 1, 'task': 'g', 'features': [0.5] * 999 + [1],
                       'transitions': [[0, 1, 2.0]] + [[1, 2, 3]] * 299})
    demo = decode(text, Demonstration)
    assert type(demo.features[-1]) is float and demo.features[-1] == 1.0
    assert type(demo.transitions[0][2]) is int and len(demo.transitions) == 300
    with pytest.raises(MessageError) as err:
        decode(text.replace('0.5, 1]', '0.5, 1e999]'), Demonstration)
    assert (err.value.reason, err.value.detail) == ('not_finite', 'features[999] is inf')


@pytest.mark.parametrize('text, winner, qid', [
    ('new', 'new', None), ('NEW', 'new', None), (' best ', 'best', None), ('tie', 'tie', None),
    ('skip', 'skip', None), ('1', 'new', None), ('0', 'best', None), ('new #4', 'new', 4),
    ('best#12', 'best', 12), ('#7 tie', 'tie', 7), ('0 #3', 'best', 3), ('skip, 9', 'skip', 9),
    ('query 5 new', 'new', 5), ('Yes!', 'new', None), ('n', 'new', None), ('b', 'best', None),
    ('{"winner": "best", "query_id": 2}', 'best', 2), ('{"winner": "1"}', 'new', None),
])
def test_lenient_feedback(text, winner, qid):
    assert parse_feedback(text) == Feedback(winner=winner, query_id=qid)


@pytest.mark.parametrize('text', [
    '', 'maybe', 'new #', 'new #x', '2', 'new best', '{"query_id": 3}', '{"winner": "new", '
    '"query_id": -1}', '{broken', 'new #4 #5',
])
def test_lenient_feedback_refuses_garbage(text):
    with pytest.raises(MessageError) as err:
        parse_feedback(text)
    assert err.value.reason == 'bad_feedback'


# -- versions: every recorded version of every schema still decodes ------------------------
DATA = pathlib.Path(__file__).parent / 'data' / 'msgs'


def recorded():
    return sorted(DATA.glob('*_v*.json'))


def test_a_recorded_sample_of_every_version_of_every_schema():
    have = {p.stem for p in recorded()}
    want = {f'{name.split("/")[1]}_v{v}' for name in SCHEMAS
            for v in range(SCHEMA_VERSION, VERSIONS[name] + 1)}
    assert want <= have, sorted(want - have)
    for (name, v) in schemas.UPGRADES:
        assert v < VERSIONS[name]
    for name in SCHEMAS:  # one upgrade per bump
        assert all((name, v) in schemas.UPGRADES for v in range(1, VERSIONS[name]))


@pytest.mark.parametrize('path', recorded(), ids=lambda p: p.stem)
def test_recorded_sample_decodes_to_the_current_dataclass(path):
    text = path.read_text()
    data = json.loads(text)
    cls = SCHEMAS[data['schema']]
    msg = decode(text, cls)
    assert isinstance(msg, cls) and decode_any(text) == msg
    again = json.loads(encode(msg))
    assert again['version'] == VERSIONS[data['schema']]
    for key, value in data.items():  # nothing recorded is lost
        if key != 'version':
            assert again[key] == value, key


def test_version_1_gets_the_defaults_of_the_new_fields():
    cand = decode((DATA / 'Candidate_v1.json').read_text(), Candidate)
    assert cand.steps == 0
    demo = decode((DATA / 'Demonstration_v1.json').read_text(), Demonstration)
    assert demo.transitions == [] and demo.executor == ''
    assert decode((DATA / 'Status_v1.json').read_text(), Status).progress is None
    assert decode((DATA / 'Candidate_v2.json').read_text(), Candidate).steps == 2
    assert decode((DATA / 'Candidate_v2.json').read_text(), Candidate).executor == ''
    assert decode((DATA / 'Transitions_v1.json').read_text(), Transitions).executor == ''


@pytest.mark.parametrize('text, reason', [
    # a field that version 1 did not have, in a version-1 message
    ('{"schema": "pf_msgs/Candidate", "version": 1, "policy_id": 1, "task": "g", '
     '"actions": [0], "steps": 1}', 'unknown_field'),
    ('{"schema": "pf_msgs/Candidate", "version": 5, "policy_id": 1, "task": "g", '
     '"actions": [0]}', 'wrong_version'),
    ('{"schema": "pf_msgs/Candidate", "version": 0, "policy_id": 1, "task": "g", '
     '"actions": [0]}', 'wrong_version'),
    ('{"schema": "pf_msgs/Candidate", "version": 2, "policy_id": 1, "task": "g", '
     '"actions": [0, 1, 2], "steps": 2}', 'wrong_dimension'),
    ('{"schema": "pf_msgs/Demonstration", "version": 2, "policy_id": 1, "task": "g", '
     '"features": [1.0], "transitions": [[0, 1]]}', 'bad_value'),
    ('{"schema": "pf_msgs/Status", "version": 2, "node": "x", "state": "collecting", '
     '"progress": 1.5}', 'out_of_range'),
])
def test_version_errors(text, reason):
    with pytest.raises(MessageError) as err:
        decode_any(text)
    assert err.value.reason == reason


def test_candidate_v4_carries_a_parameter_vector_and_the_learners_expected_features():
    old = decode((DATA / 'Candidate_v3.json').read_text(), Candidate)
    assert old.expected == [] and old.kind == 'tabular'
    new = decode((DATA / 'Candidate_v4.json').read_text(), Candidate)
    assert new.kind == 'vector' and len(new.params) == 22 and new.actions == []
    assert len(new.expected) == 23 and new.parameterisation == 'nao_oscillator_22'
    v3 = json.loads((DATA / 'Candidate_v3.json').read_text())
    with pytest.raises(MessageError) as err:  # a v3 body cannot carry the v4 field
        decode(json.dumps(dict(v3, expected=[0.5])), Candidate)
    assert err.value.reason == 'unknown_field'
    with pytest.raises(MessageError) as err:
        decode(json.dumps(dict(json.loads((DATA / 'Candidate_v4.json').read_text()),
                               expected=[0.1, 'x'])), Candidate)
    assert err.value.reason == 'wrong_type'
