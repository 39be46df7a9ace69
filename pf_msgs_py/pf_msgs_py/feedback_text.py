"""
Lenient parsing of a person's answer as typed on ``/pf/feedback``.

Accepted (case and surrounding punctuation ignored): ``new``, ``best``, ``tie``, ``skip``,
``undo`` (retract the last answer), and
``1`` (= new), ``0`` (= best), a few synonyms (``n``/``b``/``t``/``s``, ``yes``/``no``,
``=``, ``equal``, ``pass``), optionally with a query id as ``#12``, ``12`` after the word, or
``query 12``. A JSON ``pf_msgs/Preference`` or ``{"winner": ..., "query_id": ...}`` object is
accepted too.
"""
import json
import re

from pf_msgs_py.codec import MessageError
from pf_msgs_py.schemas import Feedback

#: Longest feedback text read (a person types a word and maybe a query id).
MAX_FEEDBACK = 4096
#: Largest query id accepted (a session never asks this many questions).
MAX_QUERY_ID = 2 ** 31 - 1

SYNONYMS = {
    'new': 'new', 'n': 'new', '1': 'new', 'yes': 'new', 'y': 'new', 'better': 'new',
    'best': 'best', 'b': 'best', '0': 'best', 'no': 'best', 'old': 'best', 'worse': 'best',
    'tie': 'tie', 't': 'tie', '=': 'tie', 'equal': 'tie', 'same': 'tie',
    'skip': 'skip', 's': 'skip', 'pass': 'skip', '?': 'skip',
    'undo': 'undo', 'u': 'undo', 'retract': 'undo',
}
_WORD = r'(?P<word>[a-z]+|[01]|=|\?)'
_ID = r'(?:#\s*|query\s*#?\s*|q\s*#?\s*)?(?P<qid>\d+)'
_PATTERNS = [
    re.compile(rf'^{_WORD}(?:[\s,:;]+{_ID})?$'),
    re.compile(rf'^{_ID}[\s,:;]+{_WORD}$'),
]


def parse_feedback(text: str) -> Feedback:
    """Parse lenient answer text; raise :class:`MessageError` (reason ``bad_feedback``)."""
    if not isinstance(text, str):
        raise MessageError('bad_feedback', 'feedback must be text')
    raw = text.strip()
    if raw.startswith('{'):
        if len(raw) > MAX_FEEDBACK:
            raise MessageError('too_large', f'{len(raw)} characters of feedback')
        try:
            data = json.loads(raw)
        except (ValueError, RecursionError):
            raise MessageError('bad_feedback', 'looks like JSON but is not') from None
        if not isinstance(data, dict) or 'winner' not in data:
            raise MessageError('bad_feedback', 'a JSON answer needs a "winner"')
        text = str(data['winner'])
        qid = data.get('query_id')
        if qid is not None and (isinstance(qid, bool) or not isinstance(qid, int) or qid < 0
                                or qid > MAX_QUERY_ID):
            raise MessageError('bad_feedback',
                               f'query_id must be an integer in [0, {MAX_QUERY_ID}]')
        fb = _word(text.strip().lower())
        return Feedback(winner=fb, query_id=qid)
    if len(raw) > MAX_FEEDBACK:
        raise MessageError('too_large', f'{len(raw)} characters of feedback')
    low = raw.lower().strip(' .!\t\r\n"\'')
    if '#' in low and not low.startswith('#'):
        low = low.replace('#', ' #')
    low = re.sub(r'\s+', ' ', low)
    for pat in _PATTERNS:
        m = pat.match(low)
        if m:
            winner = _word(m.group('word'))
            qid = m.group('qid')
            if qid is not None and len(qid.lstrip('0')) > len(str(MAX_QUERY_ID)):
                raise MessageError('bad_feedback', f'query id {qid[:12]}... is too large')
            return Feedback(winner=winner, query_id=int(qid) if qid is not None else None)
    raise MessageError('bad_feedback',
                       f'cannot read {raw[:40]!r}; answer new, best, tie, skip (or 1/0) or undo, '
                       'optionally followed by #<query id>')


def _word(word: str) -> str:
    try:
        return SYNONYMS[word]
    except KeyError:
        raise MessageError('bad_feedback', f'unknown answer {word!r}; use new, best, tie, skip '
                           'or undo') from None
