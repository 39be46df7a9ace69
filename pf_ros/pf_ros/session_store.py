"""
The durable session store of the learner: SQLite (stdlib) in WAL mode, one file per session.

Every write is its own committed transaction (``synchronous=FULL``), so when a method returns
the event is on disk: the learner node stores an answer before it acknowledges it. A learner
restarted on the same folder reads back the world, demonstrations, answers, the pending
candidate and the parameters, and resumes.
"""
import contextlib
import fcntl
import io
import json
import os
import sqlite3
import threading
import time
from typing import Any, Dict, Iterator, List, Optional, Tuple
import urllib.parse
import zipfile

import numpy as np

SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS demonstrations (
    policy_id INTEGER PRIMARY KEY, policy TEXT NOT NULL, features TEXT NOT NULL,
    info TEXT NOT NULL, t REAL NOT NULL, expected TEXT, transitions TEXT, arrays BLOB);
CREATE TABLE IF NOT EXISTS answers (
    query_id INTEGER PRIMARY KEY, new_policy_id INTEGER NOT NULL,
    best_policy_id INTEGER NOT NULL, answer TEXT NOT NULL, source TEXT NOT NULL,
    latency_s REAL NOT NULL, t REAL NOT NULL);
CREATE TABLE IF NOT EXISTS retracted (
    id INTEGER PRIMARY KEY AUTOINCREMENT, query_id INTEGER NOT NULL,
    new_policy_id INTEGER NOT NULL, best_policy_id INTEGER NOT NULL, answer TEXT NOT NULL,
    source TEXT NOT NULL, latency_s REAL NOT NULL, t REAL NOT NULL, retracted_t REAL NOT NULL);
CREATE TABLE IF NOT EXISTS belief (
    id INTEGER PRIMARY KEY CHECK (id = 0), n_answers INTEGER NOT NULL, best_policy_id INTEGER,
    posterior BLOB NOT NULL, rng TEXT NOT NULL, t REAL NOT NULL);
CREATE TABLE IF NOT EXISTS scores (policy_id INTEGER PRIMARY KEY, body TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS events (
    id INTEGER PRIMARY KEY AUTOINCREMENT, kind TEXT NOT NULL, body TEXT NOT NULL, t REAL NOT NULL);
"""


def _arrays(policy: Any, moves: List[List[int]]) -> bytes:
    """
    Return a demonstration's policy table and moves as bytes, in the smallest integers.

    A JSON header line (dtype and shape of each) and the raw arrays: reading them back
    (:func:`_read_arrays`) costs microseconds, where the JSON tables cost milliseconds each.
    """
    from pf_ros.loop import compact
    arrays = [np.ascontiguousarray(compact(np.asarray(policy))),
              np.ascontiguousarray(compact(np.asarray(moves, dtype=np.int64).reshape(-1, 3)))]
    head = json.dumps([[a.dtype.str, list(a.shape)] for a in arrays]).encode('ascii')
    return b''.join([head, b'\n'] + [a.tobytes() for a in arrays])


def _read_arrays(blob: bytes) -> List[np.ndarray]:
    """Return the arrays :func:`_arrays` wrote."""
    head, _, body = bytes(blob).partition(b'\n')
    out, at = [], 0
    for dtype, shape in json.loads(head):
        n = int(np.prod(shape)) * np.dtype(dtype).itemsize
        out.append(np.frombuffer(body, dtype=dtype, count=int(np.prod(shape)),
                                 offset=at).reshape(shape))
        at += n
    return out


#: what reading a damaged store's rows back can raise (JSON, numpy's arrays, SQLite, a row of
#: another shape): a reader refuses the part, it does not crash
UNREADABLE = (ValueError, TypeError, KeyError, IndexError, AttributeError, EOFError, OSError,
              zipfile.BadZipFile, sqlite3.DatabaseError)


class _NotASession(Exception):
    """A database that is not a session's store (ValueError to the caller)."""


class SessionStore:
    """A session folder holding ``session.sqlite`` (and whatever else the session renders)."""

    FILE = 'session.sqlite'
    #: the lock file of the learner that holds the folder (claim)
    CLAIM = 'learner.lock'
    #: how long opening waits for another process that is setting up the same store
    OPEN_WAIT_S = 10.0

    def __init__(self, folder: str, read_only: bool = False):
        """
        Open (or, unless read_only, create) the store of a session folder.

        read_only: for readers such as ``pf-report``: the database is never written, the
        folder never made, and a file that is not a session's store is refused. Either way a
        database that holds other tables but none of a session's is refused (ValueError),
        never added to.
        """
        self.folder = folder
        self.path = os.path.join(folder, self.FILE)
        if read_only:
            self._db = self._connect_read_only()
        else:
            os.makedirs(folder, exist_ok=True)
            self._db = sqlite3.connect(self.path, isolation_level=None,
                                       check_same_thread=False)
        self._lock = threading.Lock()
        self._claim: Optional[Any] = None
        deadline = time.monotonic() + self.OPEN_WAIT_S
        while True:
            try:
                self._check_tables(read_only)
                if not read_only:
                    self._db.execute('PRAGMA journal_mode=WAL')
                    self._db.execute('PRAGMA synchronous=FULL')
                    self._db.executescript(SCHEMA)
                    self._migrate()
                return
            except sqlite3.OperationalError as exc:
                # another process setting up the same new store (the learner and a session
                # monitor start together): SQLite refuses at once rather than wait; so we do
                if 'locked' in str(exc) and time.monotonic() < deadline:
                    time.sleep(0.05)
                    continue
                error = str(exc)
            except sqlite3.DatabaseError as exc:  # never write over a file we cannot read
                error = str(exc)
            except _NotASession as exc:
                error = str(exc)
            self._db.close()
            advice = '' if read_only else '; move it away or choose another session_dir'
            raise ValueError(f'{self.path} is not a usable session database ({error})'
                             f'{advice}') from None

    def _connect_read_only(self) -> sqlite3.Connection:
        """Return a connection that cannot write (ValueError when there is no file)."""
        if not os.path.isfile(self.path):
            raise ValueError(f'no session database at {self.path}')
        uri = 'file:' + urllib.parse.quote(os.path.abspath(self.path)) + '?mode=ro'
        return sqlite3.connect(uri, uri=True, isolation_level=None, check_same_thread=False)

    def _check_tables(self, read_only: bool) -> None:
        """Raise _NotASession unless the file is a session's store (or, to write, empty)."""
        have = {row[0] for row in self._db.execute(
            "SELECT name FROM sqlite_master WHERE type = 'table'")}
        if 'meta' in have or not (have or read_only):
            return
        raise _NotASession(f'it holds tables {", ".join(sorted(have))}, not a session\'s'
                           if have else 'it holds no tables')

    def _migrate(self) -> None:
        """Add the columns a session written by an earlier version lacks (NULL = unknown)."""
        have = {row[1] for row in self._db.execute('PRAGMA table_info(demonstrations)')}
        for column, kind in (('expected', 'TEXT'), ('transitions', 'TEXT'),
                             ('arrays', 'BLOB')):
            if column not in have:
                self._db.execute(f'ALTER TABLE demonstrations ADD COLUMN {column} {kind}')

    @contextlib.contextmanager
    def _transaction(self) -> Iterator[None]:
        """
        Make the statements inside one atomic write.

        The connection autocommits each statement (isolation_level=None), so without this a
        kill between two statements of one event would keep half of it: a pending candidate
        without the belief it consumed random draws from, an answer both retracted and not.
        """
        with self._lock:  # one connection, possibly shared by a node's threads
            self._db.execute('BEGIN IMMEDIATE')
            done = False
            try:
                yield
                done = True
            finally:  # whatever stopped it (an error, an interrupt): none of it is kept
                self._db.execute('COMMIT' if done else 'ROLLBACK')

    # meta -------------------------------------------------------------------------------
    def set_meta(self, key: str, value: Any) -> None:
        with self._transaction():
            self._db.execute('INSERT OR REPLACE INTO meta VALUES (?, ?)',
                             (key, json.dumps(value)))

    def get_meta(self, key: str, default: Any = None) -> Any:
        """Return a stored value (ValueError naming the file when it cannot be read)."""
        try:
            row = self._db.execute('SELECT value FROM meta WHERE key = ?', (key,)).fetchone()
            return default if row is None else json.loads(row[0])
        except (ValueError, sqlite3.DatabaseError) as exc:
            raise ValueError(f'{self.path}: its {key!r} cannot be read ({exc}); move the '
                             'session away or choose another session_dir') from None

    # events -----------------------------------------------------------------------------
    def add_demonstration(self, policy_id: int, policy: List[Any], features: List[float],
                          info: Optional[Dict[str, Any]] = None,
                          expected: Optional[List[float]] = None,
                          transitions: Optional[List[List[int]]] = None) -> None:
        """
        Commit one demonstration (its policy, features, model-expected features and moves).

        The pending candidate clears.
        """
        moves = [[int(v) for v in row] for row in (transitions or [])]
        with self._transaction():
            self._db.execute(
                'INSERT INTO demonstrations (policy_id, policy, features, info, t, expected, '
                'transitions, arrays) VALUES (?, ?, ?, ?, ?, ?, ?, ?)',
                (int(policy_id), json.dumps(list(policy)),
                 json.dumps([float(v) for v in features]), json.dumps(info or {}), time.time(),
                 None if expected is None else json.dumps([float(v) for v in expected]),
                 json.dumps(moves), _arrays(policy, moves)))
            self._db.execute("DELETE FROM meta WHERE key = 'pending'")

    def add_answer(self, query_id: int, new_policy_id: int, best_policy_id: int, answer: str,
                   source: str = 'human', latency_s: float = 0.0) -> None:
        """Commit one answer; raises sqlite3.IntegrityError if the query was answered."""
        with self._transaction():
            self._db.execute('INSERT INTO answers VALUES (?, ?, ?, ?, ?, ?, ?)',
                             (int(query_id), int(new_policy_id), int(best_policy_id), answer,
                              source, float(latency_s), time.time()))
            self._db.execute("DELETE FROM meta WHERE key = 'reopened'")

    def retract(self, query_id: int) -> None:
        """
        Undo an answer: it moves to the retracted table (both facts are kept).

        Its query is remembered as re-opened, so a restart asks it again.
        """
        with self._transaction():
            row = self._db.execute('SELECT * FROM answers WHERE query_id = ?',
                                   (int(query_id),)).fetchone()
            if row is None:
                raise KeyError(f'no stored answer to query {query_id}')
            self._db.execute('INSERT INTO retracted (query_id, new_policy_id, best_policy_id, '
                             'answer, source, latency_s, t, retracted_t) VALUES '
                             '(?, ?, ?, ?, ?, ?, ?, ?)', tuple(row) + (time.time(),))
            self._db.execute('DELETE FROM answers WHERE query_id = ?', (int(query_id),))
            self._db.execute('INSERT OR REPLACE INTO meta VALUES (?, ?)', (
                'reopened', json.dumps({'query_id': row[0], 'new_policy_id': row[1],
                                        'best_policy_id': row[2]})))

    def set_belief(self, n_answers: int, best_policy_id: Optional[int],
                   posterior: Dict[str, np.ndarray], rng_state: Dict[str, Any]) -> None:
        """Keep the learner's latest belief (one row, replaced), so a restart need not refit."""
        with self._transaction():
            self._write_belief(n_answers, best_policy_id, posterior, rng_state)

    def _write_belief(self, n_answers: int, best_policy_id: Optional[int],
                      posterior: Dict[str, np.ndarray], rng_state: Dict[str, Any]) -> None:
        buf = io.BytesIO()
        np.savez(buf, **posterior)
        self._db.execute('INSERT OR REPLACE INTO belief VALUES (0, ?, ?, ?, ?, ?)',
                         (int(n_answers), best_policy_id, buf.getvalue(),
                          json.dumps(rng_state), time.time()))

    def belief(self) -> Optional[Dict[str, Any]]:
        """Return the stored belief: n_answers, best_policy_id, posterior (arrays), rng_state."""
        row = self._db.execute('SELECT n_answers, best_policy_id, posterior, rng FROM belief'
                               ).fetchone()
        if row is None:
            return None
        with np.load(io.BytesIO(row[2])) as arrays:
            posterior = {k: arrays[k] for k in arrays.files}
        return {'n_answers': int(row[0]), 'best_policy_id': row[1], 'posterior': posterior,
                'rng_state': json.loads(row[3])}

    def set_score(self, policy_id: int, body: Dict[str, Any]) -> None:
        """
        Keep a demonstration's score as the executor sent it (for scripted feedback only).

        The learner never reads it; it sends it again to a restarted feedback node.
        """
        with self._transaction():
            self._db.execute('INSERT OR REPLACE INTO scores VALUES (?, ?)',
                             (int(policy_id), json.dumps(body)))

    def scores(self) -> Dict[int, Dict[str, Any]]:
        """Return the kept scores by policy id."""
        rows = self._db.execute('SELECT policy_id, body FROM scores')
        return {int(pid): json.loads(body) for pid, body in rows}

    def retracted(self) -> List[Tuple[int, str]]:
        """Return the undone answers as (query id, answer), oldest first."""
        rows = self._db.execute('SELECT query_id, answer FROM retracted ORDER BY id')
        return [(int(q), str(a)) for q, a in rows]

    def set_pending(self, policy_id: int, policy: List[Any],
                    expected: Optional[List[float]] = None,
                    belief: Optional[Dict[str, Any]] = None) -> None:
        """
        Remember the candidate sent for demonstration, so a restart re-sends the same one.

        ``belief`` (set_belief's arguments): the belief after proposing it, kept in the same
        transaction (proposing consumed random draws a restart must not draw again). The id
        is never given again in this session (next_policy_id), even if the candidate is
        withdrawn (an undone answer): an executor may still hold a run of it under that id.
        """
        with self._transaction():
            self._db.execute('INSERT OR REPLACE INTO meta VALUES (?, ?)', (
                'pending', json.dumps({'policy_id': int(policy_id), 'policy': list(policy),
                                       'expected': expected})))
            self._db.execute('INSERT OR REPLACE INTO meta VALUES (?, ?)', (
                'next_policy_id', json.dumps(max(self.next_policy_id(), int(policy_id) + 1))))
            if belief is not None:
                self._write_belief(**belief)

    def pending(self) -> Optional[Tuple[int, List[Any]]]:
        """Return the pending candidate as (policy id, policy), or None."""
        p = self.get_meta('pending')
        return None if p is None else (int(p['policy_id']), list(p['policy']))

    def next_policy_id(self) -> int:
        """Return the least policy id this session has not proposed (0 if none)."""
        return int(self.get_meta('next_policy_id', 0))

    def pending_expected(self) -> Optional[List[float]]:
        """Return the pending candidate's model-expected features, when stored."""
        p = self.get_meta('pending')
        return None if p is None else p.get('expected')

    def log_event(self, kind: str, body: Dict[str, Any]) -> None:
        with self._transaction():
            self._db.execute('INSERT INTO events (kind, body, t) VALUES (?, ?, ?)',
                             (kind, json.dumps(body), time.time()))

    # reading back -----------------------------------------------------------------------
    def demonstration_records(self) -> List[Dict[str, Any]]:
        """
        Return every demonstration with its policy, features, expected features and moves.

        Expected features are None when not stored; the records are in policy-id order.
        """
        rows = self._db.execute('SELECT policy_id, features, expected, arrays, '
                                'CASE WHEN arrays IS NULL THEN policy END, '
                                'CASE WHEN arrays IS NULL THEN transitions END '
                                'FROM demonstrations ORDER BY policy_id')
        out = []
        for pid, f, e, arrays, p, tr in rows:
            if arrays is not None:  # binary copies: a resume reads no JSON tables
                policy, moves = _read_arrays(arrays)
            else:
                policy, moves = json.loads(p), json.loads(tr) if tr else []
            out.append({'policy_id': int(pid), 'policy': policy, 'features': json.loads(f),
                        'expected': None if e is None else json.loads(e),
                        'transitions': moves})
        return out

    def demonstrations(self) -> Dict[int, Tuple[List[Any], List[float]]]:
        rows = self._db.execute(
            'SELECT policy_id, policy, features FROM demonstrations ORDER BY policy_id')
        return {int(pid): (json.loads(p), json.loads(f)) for pid, p, f in rows}

    def answers(self) -> List[Tuple[int, int, int, str]]:
        rows = self._db.execute('SELECT query_id, new_policy_id, best_policy_id, answer '
                                'FROM answers ORDER BY query_id')
        return [(int(q), int(n), int(b), str(a)) for q, n, b, a in rows]

    def answer_details(self) -> List[Dict[str, Any]]:
        """Every stored answer with its source, latency and time, in query order."""
        rows = self._db.execute('SELECT query_id, new_policy_id, best_policy_id, answer, source, '
                                'latency_s, t FROM answers ORDER BY query_id')
        keys = ('query_id', 'new_policy_id', 'best_policy_id', 'answer', 'source', 'latency_s',
                't')
        return [dict(zip(keys, row)) for row in rows]

    def demonstration_times(self) -> List[Tuple[int, float, Dict[str, Any]]]:
        """(policy id, time stored, info) of every demonstration, in time order."""
        rows = self._db.execute('SELECT policy_id, t, info FROM demonstrations ORDER BY t')
        return [(int(pid), float(t), json.loads(info)) for pid, t, info in rows]

    def events(self, kind: Optional[str] = None) -> List[Dict[str, Any]]:
        """Return what was logged, oldest first, optionally of one kind: kind, t and body."""
        sql = 'SELECT kind, body, t FROM events'
        rows = (self._db.execute(sql + ' WHERE kind = ? ORDER BY id', (kind,)) if kind
                else self._db.execute(sql + ' ORDER BY id'))
        return [{'kind': k, 'body': json.loads(b), 't': float(t)} for k, b, t in rows]

    def n_answers(self) -> int:
        return int(self._db.execute('SELECT COUNT(*) FROM answers').fetchone()[0])

    def is_empty(self) -> bool:
        """Whether no demonstration is stored (ValueError naming the file if unreadable)."""
        try:
            return self._db.execute('SELECT 1 FROM demonstrations LIMIT 1').fetchone() is None
        except sqlite3.DatabaseError as exc:
            raise ValueError(f'{self.path} cannot be read ({exc}); move the session away or '
                             'choose another session_dir') from None

    # housekeeping -----------------------------------------------------------------------
    def reset(self) -> None:
        """Forget the session (a new one starts in the same folder)."""
        with self._transaction():
            for table in ('meta', 'demonstrations', 'answers', 'retracted', 'belief', 'scores'):
                self._db.execute(f'DELETE FROM {table}')
        self.log_event('reset', {})

    def checkpoint(self) -> str:
        """Fold the WAL into the database file and write a JSON export; return its path."""
        self._db.execute('PRAGMA wal_checkpoint(TRUNCATE)')
        out = os.path.join(self.folder, 'session.json')
        export = {
            'meta': {k: json.loads(v) for k, v in self._db.execute('SELECT key, value FROM meta')},
            'demonstrations': {str(k): {'policy': p, 'features': f}
                               for k, (p, f) in self.demonstrations().items()},
            'answers': [dict(zip(('query_id', 'new_policy_id', 'best_policy_id', 'answer'), a))
                        for a in self.answers()],
        }
        tmp = out + '.tmp'
        with open(tmp, 'w', encoding='utf-8') as fh:
            json.dump(export, fh)
        os.replace(tmp, out)
        return out

    def claim(self) -> None:
        """
        Hold the folder for this learner; ValueError when another learner holds it.

        Two learners writing one session would each take the other's answers for their own.
        An advisory lock (flock), released when the store closes or the process ends, however
        it ends, so a learner restarted after a crash claims the folder again at once.
        """
        fh = open(os.path.join(self.folder, self.CLAIM), 'a+', encoding='utf-8')
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            fh.seek(0)
            holder = fh.read().strip() or 'a learner'
            fh.close()
            raise ValueError(f'session {self.folder} is in use by another learner ({holder}); '
                             'stop that one first, or choose another session_dir') from None
        fh.seek(0)
        fh.truncate()
        fh.write(f'pid {os.getpid()}\n')
        fh.flush()
        self._claim = fh

    def close(self) -> None:
        self._db.close()
        if self._claim is not None:
            self._claim.close()  # releases the claim
            self._claim = None
