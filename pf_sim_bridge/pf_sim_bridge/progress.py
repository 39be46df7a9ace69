"""Progress bars with an ETA for long work (triplets, sessions, benchmarks), on stderr."""
import sys
from typing import Any, Optional


def progress(total: int, desc: str) -> Optional[Any]:
    """
    Return a tqdm bar on stderr, or None when stderr is not a terminal or tqdm is missing.

    tqdm is the optional extra ``pf_sim_bridge[bench]``; without it long work just runs.
    """
    if not sys.stderr.isatty():
        return None
    try:
        from tqdm import tqdm
    except ImportError:
        return None
    return tqdm(total=total, desc=desc, file=sys.stderr, smoothing=0.1)
