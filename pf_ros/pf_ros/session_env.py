"""
The discovery settings of a running session, as a file a second terminal can read.

``scripts/teach.sh`` and ``scripts/session.sh`` write ``<session folder>/pf.env`` (shell
syntax: ``export NAME='value'``); ``pf-say --session FOLDER`` and ``pf-status --session
FOLDER`` read it, so that they reach the session's private ROS domain without copying
ROS_DOMAIN_ID and CYCLONEDDS_URI by hand (``source FOLDER/pf.env`` works as well).
"""
import os
import shlex
from typing import Dict

FILE = 'pf.env'


def read_session_env(folder: str) -> Dict[str, str]:
    """Return the variables of ``folder/pf.env``; ValueError with the reason if unreadable."""
    path = os.path.join(folder, FILE)
    try:
        with open(path, encoding='utf-8') as fh:
            text = fh.read()
    except OSError as exc:
        raise ValueError(f'no session settings at {path} ({exc.strerror}); is it the folder '
                         f'scripts/teach.sh printed?') from None
    out = {}
    for line in text.splitlines():
        words = shlex.split(line, comments=True)
        if words[:1] == ['export']:
            words = words[1:]
        for word in words:
            name, sep, value = word.partition('=')
            if sep and name.isidentifier():
                out[name] = value
    return out


def apply_session_env(folder: str) -> Dict[str, str]:
    """Set this process's environment from ``folder/pf.env``; returns what was set."""
    env = read_session_env(folder)
    os.environ.update(env)
    return env
