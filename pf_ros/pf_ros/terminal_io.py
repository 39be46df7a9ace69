"""
The terminal's edge: keys read raw from a tty (line mode otherwise), a status line, a viewer.

Nothing here decides anything: ``pf_ros.terminal`` does. Raw mode is termios' cbreak (one key
at a time, no echo, Ctrl-C still a signal) and is always restored.
"""
import os
import queue
import shutil
import subprocess
import sys
import threading
from typing import IO, List, Optional

try:  # POSIX only; line mode elsewhere
    import termios
    import tty as _tty
except ImportError:  # pragma: no cover
    termios = None


class KeyReader:
    """Keys (tty) or lines (pipe, file) from ``stream`` on a thread, into a queue."""

    def __init__(self, stream: Optional[IO] = None):
        self.stream = stream if stream is not None else sys.stdin
        self.keys: 'queue.Queue[str]' = queue.Queue()
        self.raw = False
        self._saved = None
        self.closed = False

    def start(self) -> 'KeyReader':
        try:
            fd = self.stream.fileno()
            self.raw = termios is not None and os.isatty(fd)
        except (AttributeError, OSError, ValueError):
            fd, self.raw = -1, False
        if self.raw:
            try:
                self._saved = termios.tcgetattr(fd)
                _tty.setcbreak(fd)
            except termios.error:
                self.raw = False
        threading.Thread(target=self._read_keys if self.raw else self._read_lines,
                         args=(fd,), daemon=True).start()
        return self

    def _read_keys(self, fd: int) -> None:
        while True:
            try:
                data = os.read(fd, 1)
            except OSError:
                break
            if not data:
                break
            self.keys.put(data.decode('utf-8', 'replace'))
        self.closed = True

    def _read_lines(self, fd: int) -> None:
        for line in self.stream:
            self.keys.put(line.strip())
        self.closed = True

    def take(self) -> List[str]:
        """Every key (or line) read since the last call."""
        out = []
        while not self.keys.empty():
            out.append(self.keys.get())
        return out

    def restore(self) -> None:
        """Give the terminal back as it was."""
        if self._saved is not None:
            try:
                termios.tcsetattr(self.stream.fileno(), termios.TCSADRAIN, self._saved)
            except (termios.error, OSError, ValueError):
                pass
            self._saved = None


def printable(text: str) -> str:
    """Return text with every character a terminal would act on (escapes, controls) as '?'."""
    return ''.join(ch if ch.isprintable() or ch == '\n' else '?' for ch in text)


class Screen:
    """
    Messages on their own lines, and one status line rewritten in place on a tty.

    What is shown may come from the network (pf-say's text, node names, refusals): it is
    shown as printable characters only, so no message can clear or rewrite the screen.
    """

    def __init__(self, out: Optional[IO] = None):
        self.out = out if out is not None else sys.stdout
        try:
            self.tty = os.isatty(self.out.fileno())
        except (AttributeError, OSError, ValueError):
            self.tty = False
        self._status = ''

    def say(self, text: str) -> None:
        if self.tty and self._status:
            self.out.write('\r\x1b[K')
        self.out.write(printable(text) + '\n')
        if self.tty and self._status:
            self.out.write(self._status)
        self.out.flush()

    def status(self, text: str) -> None:
        """Rewrite the status line (a tty only: a log should not fill with it)."""
        if not self.tty:
            return
        width = shutil.get_terminal_size((100, 20)).columns - 1
        self._status = printable(text.replace('\n', ' '))[:max(width, 20)]
        self.out.write('\r\x1b[K' + self._status)
        self.out.flush()

    def end(self) -> None:
        if self.tty and self._status:
            self.out.write('\n')
            self.out.flush()
        self._status = ''


def has_display() -> bool:
    return bool(os.environ.get('DISPLAY') or os.environ.get('WAYLAND_DISPLAY'))


def viewer() -> Optional[str]:
    """Return the program that opens files on the desktop; None without one or PF_NO_VIEWER."""
    if os.environ.get('PF_NO_VIEWER'):
        return None
    if sys.platform == 'darwin':
        return shutil.which('open')
    return shutil.which('xdg-open') if has_display() else None


def open_file(path: str) -> bool:
    """Open ``path`` in the viewer, detached; never raises. True when a viewer was started."""
    program = viewer()
    if program is None or not os.path.exists(path):
        return False
    try:
        subprocess.Popen([program, path], stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                         stderr=subprocess.DEVNULL, start_new_session=True)
    except OSError:
        return False
    return True


#: the most of a text picture the terminal reads (a map or summary is a few hundred bytes)
PICTURE_LIMIT = 8192


def read_picture(path: str, limit: int = PICTURE_LIMIT) -> Optional[str]:
    """Return a text picture the executor wrote, or None; never raises, never reads much."""
    try:
        with open(path, 'rb') as fh:
            data = fh.read(limit + 1)
    except OSError:
        return None
    text = data[:limit].decode('utf-8', errors='replace')
    return printable(text) + ('\n[cut: the picture is longer]' if len(data) > limit else '')
