"""Drive ``scripts/teach.sh`` on a pseudo-terminal, as a person at the keyboard would.

Used by the teaching test and by ``scripts/bench_teach.py``: it sends single keys (and
Ctrl-C) to the terminal and reads what the person would see. Stdlib only (``pty``).
"""
import os
import pty
import re
import select
import signal
import subprocess
import time
from typing import List, Optional

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ANSI = re.compile(r'\x1b\[[0-9;]*[A-Za-z]|\r')
QUESTION = re.compile(r'== query #(\d+) ==  Is the NEW demonstration \(policy (\d+)\) better '
                      r'than the BEST so far \(policy (\d+)\)')


class TeachDriver:
    """``teach.sh TASK ARGS`` on a pty; ``expect`` a pattern in its output, ``key`` a key."""

    def __init__(self, task: str, args: List[str], env: Optional[dict] = None,
                 log: Optional[str] = None):
        master, slave = pty.openpty()
        self.proc = subprocess.Popen(['bash', os.path.join(ROOT, 'scripts', 'teach.sh'), task]
                                     + list(args), stdin=slave, stdout=slave, stderr=slave,
                                     env=env, start_new_session=True)
        os.close(slave)
        self.fd = master
        self.text = ''   # everything read, escapes removed
        self.pos = 0     # where the next expect() starts looking
        self.log = open(log, 'w', encoding='utf-8') if log else None

    def _read(self, timeout: float) -> bool:
        ready, _, _ = select.select([self.fd], [], [], timeout)
        if not ready:
            return False
        try:
            data = os.read(self.fd, 65536)
        except OSError:
            return False
        if not data:
            return False
        chunk = ANSI.sub('', data.decode('utf-8', 'replace'))
        self.text += chunk
        if self.log:
            self.log.write(chunk)
            self.log.flush()
        return True

    def expect(self, pattern: str, timeout: float = 60.0) -> re.Match:
        """Wait for ``pattern`` (a regex) after the last match; AssertionError on timeout."""
        rx = re.compile(pattern)
        deadline = time.monotonic() + timeout
        while True:
            m = rx.search(self.text, self.pos)
            if m:
                self.pos = m.end()
                return m
            left = deadline - time.monotonic()
            if left <= 0 or (not self._read(min(left, 0.2)) and self.proc.poll() is not None
                             and not self._read(0.1)):
                tail = self.text[-1500:]
                raise AssertionError(f'no {pattern!r} within {timeout} s; screen ends:\n{tail}')

    def key(self, k: str) -> None:
        os.write(self.fd, k.encode())

    def interrupt(self) -> None:
        """Ctrl-C as the terminal sends it: SIGINT to the foreground process group."""
        os.killpg(self.proc.pid, signal.SIGINT)

    def wait(self, timeout: float = 60.0) -> int:
        deadline = time.monotonic() + timeout
        while self.proc.poll() is None and time.monotonic() < deadline:
            self._read(0.2)
        while self._read(0.1):
            pass
        return self.proc.wait(timeout=max(0.1, deadline - time.monotonic()))

    def close(self) -> None:
        if self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGTERM)
            try:
                self.proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(self.proc.pid, signal.SIGKILL)
        try:
            os.close(self.fd)
        except OSError:
            pass
        if self.log:
            self.log.close()
