"""Progress bars with an ETA for long work (triplets, sessions, benchmarks), on stderr."""
import sys
from typing import Any


class NoBar:
    """What progress() gives off a terminal: counts, prints written lines, shows no bar."""

    def __init__(self, total: int):
        self.total = total
        self.n = 0

    def update(self, k: int = 1) -> None:
        """Count k more steps."""
        self.n += k

    def write(self, line: str, file: Any = None) -> None:
        """Print a line (as tqdm.write does beside a bar)."""
        print(line, file=file or sys.stdout, flush=True)

    def set_postfix_str(self, text: str) -> None:
        """Ignore the bar's postfix (there is no bar)."""

    def close(self) -> None:
        """End the work (nothing to clear)."""


def progress(total: int, desc: str) -> Any:
    """
    Return a tqdm bar on stderr, or a NoBar when stderr is not a terminal or tqdm is missing.

    tqdm is the optional extra ``pf_sim_bridge[bench]``; without it long work just runs.
    """
    if not sys.stderr.isatty():
        return NoBar(total)
    try:
        from tqdm import tqdm
    except ImportError:
        return NoBar(total)
    return tqdm(total=total, desc=desc, file=sys.stderr, smoothing=0.1)
