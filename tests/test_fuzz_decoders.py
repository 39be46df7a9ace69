"""Property-based fuzzing of every decoder.

Any input is decoded or refused with a MessageError (a reason), never another exception.
"""
import json

from hypothesis import given, settings, strategies as st
import pytest

from pf_msgs_py import decode, MessageError, parse_feedback, Query, SCHEMAS
from pf_msgs_py.codec import to_dict

SCALARS = st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=20)
JSON = st.recursive(SCALARS, lambda inner: st.lists(inner, max_size=5)
                    | st.dictionaries(st.text(max_size=10), inner, max_size=5), max_leaves=30)


def _refused_or_decoded(call, text):
    try:
        call(text)
    except MessageError as exc:
        assert exc.reason


@pytest.mark.parametrize('cls', list(SCHEMAS.values()), ids=list(SCHEMAS))
@settings(max_examples=40, deadline=None)
@given(body=st.dictionaries(st.text(max_size=12), JSON, max_size=8), data=st.data())
def test_any_object_with_the_schema_name_decodes_or_is_refused(cls, body, data):
    name = next(k for k, v in SCHEMAS.items() if v is cls)
    body = dict(body, schema=name, version=data.draw(st.sampled_from([1, 2, 3, 0, '1', None])))
    text = json.dumps(body, allow_nan=True)
    _refused_or_decoded(lambda t: decode(t, cls), text)


@pytest.mark.parametrize('cls', list(SCHEMAS.values()), ids=list(SCHEMAS))
@settings(max_examples=20, deadline=None)
@given(text=st.text(max_size=200) | st.binary(max_size=200))
def test_any_text_decodes_or_is_refused(cls, text):
    _refused_or_decoded(lambda t: decode(t, cls), text)


@settings(max_examples=150, deadline=None)
@given(text=st.text(max_size=300)
       | st.from_regex(r'(new|best|undo|1|0)\s*#?\d{0,6000}', fullmatch=True))
def test_any_feedback_text_parses_or_is_refused(text):
    _refused_or_decoded(parse_feedback, text)


@pytest.mark.parametrize('text', ['new #' + '9' * 5000, '[' * 3000 + ']' * 3000,
                                  '{"winner": ' * 2000, '{"winner": "new", "query_id": 1e400}'])
def test_hostile_feedback_is_refused_with_a_reason(text):
    with pytest.raises(MessageError):
        parse_feedback(text)


def test_deeply_nested_and_giant_messages_are_refused():
    query = to_dict(Query(1, 2, 3))
    for text in ['{"a":' * 5000 + '1' + '}' * 5000,
                 json.dumps(query)[:-1] + ', "x": ' + '9' * 5000 + '}',
                 json.dumps(dict(query, query_id=2 ** 70))]:
        with pytest.raises(MessageError):
            decode(text, Query)
