"""
What a person sees of a gridworld demonstration: a text map and an animation.

Both shade each cell by the share of the run's discounted time spent there, the features the
learner sees (gamma 0.95: the first few dozen steps count most), so a person judges what the
learner is told. The text map (for a terminal, over ssh too) marks the start ``[ ]`` and the
cell where the run ended ``( )``; the animation shows the robot (red) moving, each cell
tinting as the time in it adds up, the start outlined in green.
"""
from typing import List, Sequence

import numpy as np

#: a cell's shade by its share of the discounted time: (upper bound of the share, character)
SHADES = ((0.0, '.'), (0.05, ':'), (0.15, '+'), (0.35, '#'), (1.0, '@'))
LEGEND = ('time spent (early steps count more): . none  : <5%  + <15%  # <35%  @ more;  '
          '[ ] start  ( ) end')


def states_of(triplets: np.ndarray) -> np.ndarray:
    """Return the states a run visited, in order, from its (s, a, s') moves."""
    moves = np.asarray(triplets, dtype=int).reshape(-1, 3)
    if len(moves) == 0:
        raise ValueError('a run without moves has nothing to show')
    return np.concatenate([moves[:1, 0], moves[:, 2]])


def shade(share: float) -> str:
    """Return the character of a cell holding this share of the time."""
    if share <= 0.0:
        return SHADES[0][1]
    return next(ch for bound, ch in SHADES[1:] if share < bound or bound == 1.0)


def text_map(size: int, y: Sequence[float], start: int, end: int) -> str:
    """Return a size x size map of a run's time shares y (S,), start and end marked."""
    y = np.clip(np.asarray(y, dtype=float), 0.0, None)
    if y.shape != (size * size,):
        raise ValueError(f'a {size} x {size} map needs {size * size} shares, got {y.shape}')
    shares = y / y.sum() if y.sum() > 0 else y
    rows = []
    for r in range(size):
        cells = []
        for c in range(size):
            s = r * size + c
            ch = shade(float(shares[s]))
            cells.append(f'({ch})' if s == end else f'[{ch}]' if s == start else f' {ch} ')
        rows.append(''.join(cells))
    return '\n'.join(rows)


def frames(size: int, states: Sequence[int], start: int, gamma: float, cell: int = 32,
           every_step: int = 60, rest: int = 20, top: int = 18) -> List[np.ndarray]:
    """
    Return the animation of a run as RGB images (H, W, 3), its end last.

    One image per step for the first every_step steps (where the discounted time is), then
    rest images over the remaining steps; a white band of top pixels above the grid holds a
    caption.
    """
    states = np.asarray(states, dtype=int)
    weights = gamma ** np.arange(len(states))
    total = np.zeros(size * size)
    np.add.at(total, states, weights)
    scale = total.max() if total.max() > 0 else 1.0
    side = size * cell + 1
    yy, xx = np.mgrid[0:cell, 0:cell]
    disk = (yy - cell / 2) ** 2 + (xx - cell / 2) ** 2 <= (cell * 0.3) ** 2
    n = len(states)
    later = np.linspace(min(every_step, n - 1), n - 1, rest)
    steps = np.unique(np.concatenate([np.arange(min(every_step, n)), later]).astype(int))
    out = []
    acc = np.zeros(size * size)
    done = 0
    for t in steps:
        np.add.at(acc, states[done:t + 1], weights[done:t + 1])
        done = t + 1
        img = np.full((side, side, 3), 255, dtype=np.uint8)
        for s in range(size * size):
            r, c = divmod(s, size)
            tint = acc[s] / scale  # 0 white .. 1 deep blue
            colour = (255 - 200 * tint, 255 - 150 * tint, 255 - 40 * tint)
            img[r * cell + 1:(r + 1) * cell, c * cell + 1:(c + 1) * cell] = colour
        img[::cell, :] = 160  # grid lines
        img[:, ::cell] = 160
        r, c = divmod(start, size)
        for edge in (slice(r * cell, r * cell + 3), slice((r + 1) * cell - 2, (r + 1) * cell + 1)):
            img[edge, c * cell:(c + 1) * cell + 1] = (0, 160, 0)
        for edge in (slice(c * cell, c * cell + 3), slice((c + 1) * cell - 2, (c + 1) * cell + 1)):
            img[r * cell:(r + 1) * cell + 1, edge] = (0, 160, 0)
        r, c = divmod(int(states[t]), size)
        block = img[r * cell:(r + 1) * cell, c * cell:(c + 1) * cell]
        block[disk] = (220, 30, 30)
        out.append(np.concatenate([np.full((top, side, 3), 255, dtype=np.uint8), img]))
    return out
