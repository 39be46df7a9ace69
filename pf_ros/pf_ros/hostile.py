"""
A malformed-input corpus for every topic the nodes subscribe to.

For the hostile-input tests and ``scripts/bench_reliability.py``: :func:`corpus` gives, per
topic key, labelled payloads that each node reading the topic must refuse and count exactly
once (with a reason), without changing its state: not JSON, not an object, wrong schema or
version, missing and extra fields, wrong types, NaN and infinite numbers, huge strings and
arrays, giant integers, and ids that are unknown, stale, from the future, of another session
or duplicates. :data:`READERS` says which node reads which topic.
"""
import json
import time
from typing import Any, Dict, List, Tuple

from pf_msgs_py import (
    BestPolicy, Candidate, Command, Demonstration, encode, Preference, Query, Score, Status,
    to_dict, Transitions,
)
from pf_msgs_py.codec import MAX_TEXT

#: topic key -> the nodes (of a scripted or topic-mode graph) that read it
READERS = {
    'transitions': ('learner',), 'demonstration': ('learner',), 'preference': ('learner',),
    'score': ('learner', 'feedback'), 'candidate': ('executor',), 'best_policy': ('executor',),
    'query': ('executor', 'feedback'), 'status': ('executor', 'feedback'),
    'command': ('learner', 'executor', 'feedback'), 'feedback': ('feedback',),
}
#: wire type of each topic's payloads
TYPES = {'transitions': Transitions, 'demonstration': Demonstration, 'preference': Preference,
         'score': Score, 'candidate': Candidate, 'best_policy': BestPolicy, 'query': Query,
         'status': Status, 'command': Command}


def _body(msg: Any) -> Dict[str, Any]:
    return to_dict(msg)


def _text(body: Dict[str, Any]) -> str:
    return json.dumps(body)


def _generic(sample: Any) -> List[Tuple[str, str]]:
    """Return the schema-level malformations of a well-formed sample."""
    body = _body(sample)
    required = [k for k in body if k not in ('schema', 'version')][0]
    int_field = next(k for k, v in body.items()
                     if isinstance(v, int) and not isinstance(v, bool) and k != 'version')
    str_field = next((k for k, v in body.items() if isinstance(v, str) and k != 'schema'),
                     None)
    out = [
        ('not_json', '{"schema": '), ('not_object', '[1, 2, 3]'), ('empty', ''),
        ('wrong_schema', _text(dict(body, schema='pf_msgs/Nothing'))),
        ('wrong_version', _text(dict(body, version=99))),
        ('missing_field', _text({k: v for k, v in body.items() if k != required})),
        ('extra_field', _text(dict(body, colour='red'))),
        ('wrong_type', _text(dict(body, **{int_field: 'seven'}))),
        ('giant_integer', _text(dict(body, **{int_field: 10 ** 40}))),
        ('negative_id', _text(dict(body, **{int_field: -1}))),
        ('deep_nesting', '{"schema": ' + '[' * 100000 + ']' * 100000 + '}'),
        ('huge_text', _text(dict(body, **{str_field or 'padding': 'x' * (MAX_TEXT + 10)}))),
    ]
    floats = [k for k, v in body.items() if isinstance(v, float)]
    if floats:
        field = f'"{floats[0]}": {json.dumps(body[floats[0]])}'
        out.append(('nan', _text(body).replace(field, f'"{floats[0]}": NaN')))
        out.append(('infinity', _text(body).replace(field, f'"{floats[0]}": 1e999')))
    return out


def send(probe: Any, items: Dict[str, List[Tuple[str, str]]], flood: int = 0,
         timeout: float = 60.0) -> Dict[str, Any]:
    """
    Publish a corpus from a :class:`pf_ros.chaos.SessionProbe`; wait for every count.

    ``flood``: that many more copies of one malformed preference, back to back. Returns
    ``tried`` (payload x reading node), ``counted`` (the nodes' rejection counts grew by as
    much in all), ``by_node`` (expected, counted) and ``seconds`` (until every count was in).
    """
    t0 = time.monotonic()
    nodes = sorted({n for key in items for n in READERS[key]})
    before = {n: probe.status[n].rejected_total for n in nodes}
    expected = dict.fromkeys(nodes, 0)
    for key, payloads in items.items():
        for _, payload in payloads:
            probe.publisher(key).publish(payload)
            for n in READERS[key]:
                expected[n] += 1
    for _ in range(flood):
        probe.publisher('preference').publish('{"flood": true}')
        expected['learner'] += 1

    def grown() -> Dict[str, int]:
        return {n: probe.status[n].rejected_total - before[n] for n in nodes}

    probe.wait(lambda: all(grown()[n] >= expected[n] for n in nodes), timeout)
    seconds = time.monotonic() - t0
    probe.rt.spin(timeout_s=1.0)  # a count beyond the expected one shows too
    counted = grown()
    return {'tried': sum(expected.values()), 'counted': sum(counted.values()),
            'by_node': {n: (expected[n], counted[n]) for n in nodes}, 'seconds': seconds}


def corpus(session: str, open_query: int, pending_policy: int, best_policy: int,
           n_states: int = 25) -> Dict[str, List[Tuple[str, str]]]:
    """
    Return topic key -> [(label, payload)] of inputs to refuse, against a live session.

    ``open_query``: the learner's open query id (answered ones are 1 .. open_query - 1);
    ``pending_policy``/``best_policy``: a policy id not yet demonstrated and the best so far.
    """
    actions = [0] * n_states
    out: Dict[str, List[Tuple[str, str]]] = {}
    demo = Demonstration(policy_id=pending_policy, task='gridworld',
                         features=[0.04] * n_states, session=session)
    out['demonstration'] = _generic(demo) + [
        ('stale_id', encode(Demonstration(policy_id=best_policy, task='gridworld',
                                          features=[0.04] * n_states, session=session))),
        ('future_id', encode(Demonstration(policy_id=pending_policy + 50, task='gridworld',
                                           features=[0.04] * n_states, session=session))),
        ('forged_session', encode(Demonstration(policy_id=pending_policy, task='gridworld',
                                                features=[0.04] * n_states, session='forged'))),
        ('wrong_dimension', encode(Demonstration(policy_id=pending_policy, task='gridworld',
                                                 features=[0.5, 0.5], session=session))),
        ('huge_array', encode(Demonstration(policy_id=pending_policy, task='gridworld',
                                            features=[0.1] * 200000, session=session))),
        ('wrong_task', encode(Demonstration(policy_id=pending_policy, task='bicycle',
                                            features=[0.04] * n_states, session=session))),
    ]
    pref = Preference(query_id=open_query, winner='new', source='human', session=session)
    out['preference'] = _generic(pref) + [
        ('bad_winner', _text(dict(_body(pref), winner='maybe'))),
        ('unknown_id', encode(Preference(query_id=open_query + 40, winner='new',
                                         session=session))),
        ('future_id', encode(Preference(query_id=2 ** 62, winner='new', session=session))),
        ('forged_session', encode(Preference(query_id=open_query, winner='new',
                                             session='forged'))),
    ]
    if open_query > 1:
        out['preference'] += [
            ('duplicate_id', encode(Preference(query_id=open_query - 1, winner='best',
                                               session=session)))]
    world = Transitions(task='gridworld', n_states=2, n_actions=1, triplets=[[0, 0, 1]])
    out['transitions'] = _generic(world) + [
        ('wrong_task', encode(Transitions(task='bicycle', n_states=2, n_actions=1,
                                          triplets=[[0, 0, 1]]))),
        ('outside_world', _text(dict(_body(world), triplets=[[0, 0, 9]]))),
    ]
    score = Score(policy_id=pending_policy, task='gridworld', true_utility=0.5,
                  session=session)
    out['score'] = _generic(score) + [
        ('forged_session', encode(Score(policy_id=pending_policy + 60, task='gridworld',
                                        true_utility=0.5, session='forged'))),
        ('bad_subject', _text(dict(_body(score), subject='gossip'))),
    ]
    cand = Candidate(policy_id=pending_policy, task='gridworld', actions=actions,
                     session=session)
    out['candidate'] = _generic(cand) + [
        ('wrong_dimension', encode(Candidate(policy_id=pending_policy, task='gridworld',
                                             actions=[1, 2], session=session))),
        ('huge_array', encode(Candidate(policy_id=pending_policy, task='gridworld',
                                        actions=[0] * 300000, session=session))),
        ('invalid_action', encode(Candidate(policy_id=pending_policy, task='gridworld',
                                            actions=[9] * n_states, session=session))),
        ('wrong_task', encode(Candidate(policy_id=pending_policy, task='bicycle',
                                        actions=actions, session=session))),
    ]
    best = BestPolicy(iteration=1, task='gridworld', actions=actions, session=session)
    out['best_policy'] = _generic(best) + [
        ('wrong_dimension', encode(BestPolicy(iteration=1, task='gridworld', actions=[0]))),
    ]
    query = Query(query_id=open_query, new_policy_id=pending_policy,
                  best_policy_id=best_policy, session=session)
    out['query'] = [item for item in _generic(query) if item[0] != 'negative_id'] + [
        ('negative_id', _text(dict(_body(query), query_id=-4)))]
    status = Status(node='intruder', state='idle', session=session)
    out['status'] = _generic(status) + [
        ('bad_progress', _text(dict(_body(status), progress=3.0)))]
    out['command'] = _generic(Command(command='save')) + [
        ('bad_command', _text(dict(_body(Command(command='save')), command='format_disk')))]
    out['feedback'] = [
        ('unreadable', 'perhaps'), ('empty', ''), ('no_id', 'best #'),
        ('giant_id', 'new #' + '9' * 5000), ('huge_text', 'new ' * 5000),
        ('deep_json', '{"winner": ' + '[' * 50000 + ']' * 50000 + '}'),
        ('json_without_winner', '{"query_id": 1}'),
        ('json_bad_id', '{"winner": "new", "query_id": 1e400}'),
        ('unknown_id', f'new #{open_query + 30}'),
    ]
    if open_query > 1:
        out['feedback'].append(('stale_id', f'best #{open_query - 1}'))
    return out
