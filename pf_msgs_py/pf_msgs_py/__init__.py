"""Message schemas of the Programming-by-Feedback suite, their JSON codec and validation."""
from pf_msgs_py.codec import decode, decode_any, encode, from_dict, MessageError, to_dict
from pf_msgs_py.feedback_text import parse_feedback
from pf_msgs_py.schemas import (
    BestPolicy, Candidate, Command, Demonstration, Feedback, Preference, Query, SCHEMA_VERSION,
    SCHEMAS, Score, Status, Transitions, VERSIONS,
)

__all__ = [
    'BestPolicy', 'Candidate', 'Command', 'decode', 'decode_any', 'Demonstration', 'encode',
    'Feedback', 'from_dict', 'MessageError', 'parse_feedback', 'Preference', 'Query',
    'SCHEMA_VERSION', 'SCHEMAS', 'Score', 'Status', 'to_dict', 'Transitions', 'VERSIONS',
]
