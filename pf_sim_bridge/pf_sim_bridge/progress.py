"""Progress bars with an ETA for long work (triplets, sessions, benchmarks), on stderr."""
import sys
import time
from typing import Any


class NoBar:
    """
    What progress() gives off a terminal: counts, prints written lines, shows no bar.

    With `report`, a line on stderr at each tenth of the work (with the time spent and an
    estimate of the time left), so a benchmark run into a log file still shows it is going.
    """

    def __init__(self, total: int, desc: str = '', report: bool = False):
        self.total = total
        self.n = 0
        self.desc = desc
        self.report = report
        self._start = time.monotonic()
        self._tenths = 0

    def update(self, k: int = 1) -> None:
        """Count k more steps (and report a tenth of the work done, when asked to)."""
        self.n += k
        if not self.report or self.total <= 0:
            return
        tenths = min(10, self.n * 10 // self.total)
        if tenths > self._tenths:
            self._tenths = tenths
            spent = time.monotonic() - self._start
            left = spent * max(self.total - self.n, 0) / self.n
            print(f'{self.desc}: {self.n}/{self.total} done, {spent:.0f} s, about {left:.0f} s '
                  'to go', file=sys.stderr, flush=True)

    def write(self, line: str, file: Any = None) -> None:
        """Print a line (as tqdm.write does beside a bar)."""
        print(line, file=file or sys.stdout, flush=True)

    def set_postfix_str(self, text: str) -> None:
        """Ignore the bar's postfix (there is no bar)."""

    def close(self) -> None:
        """End the work (nothing to clear)."""


def progress(total: int, desc: str, report: bool = False) -> Any:
    """
    Return a tqdm bar on stderr, or a NoBar when stderr is not a terminal or tqdm is missing.

    tqdm is the optional extra ``pf_sim_bridge[bench]``; without it long work just runs.
    report: off a terminal, print a line at each tenth of the work (benchmarks into a log).
    """
    if not sys.stderr.isatty():
        return NoBar(total, desc, report)
    try:
        from tqdm import tqdm
    except ImportError:
        return NoBar(total, desc, report)
    return tqdm(total=total, desc=desc, file=sys.stderr, smoothing=0.1)
