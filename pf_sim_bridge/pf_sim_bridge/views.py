"""
What a person sees of a run: a drawn animation where no camera films it, and a text summary.

The gridworld's, cartpole's and bicycle's views return (frames, text): RGB images for a GIF
(``pf_sim_bridge.frames`` writes them) and text for the terminal (over ssh too), whose last
paragraph, a legend, the terminal shows once under two runs side by side.

- The gridworld: both shade each cell by the share of the run's discounted time spent there,
  the features the learner sees (gamma 0.95: the first few dozen steps count most), so a
  person judges what the learner is told. The text map marks the start ``[ ]`` and the cell
  where the run ended ``( )``; the animation shows the robot (red) moving, each cell tinting
  as the time in it adds up, the start outlined in green.
- The cartpole and the bicycle: how long the pole stayed up (the ride lasted) and how far it
  leaned, and an animation of the first seconds (the pole on its cart; the bicycle seen from
  behind, its tilt as it is).
- The humanoid has a camera (``humanoid.render``); its text is, on the posture lattices, the
  postures a run took, in order, and for a motion where its hands were and for how long, so
  that a terminal without a viewer (ssh) shows them too.
"""
from typing import Any, Callable, Dict, List, Sequence, Tuple

import numpy as np
from PIL import Image, ImageDraw

#: a cell's shade by its share of the discounted time: (upper bound of the share, character)
SHADES = ((0.0, '.'), (0.05, ':'), (0.15, '+'), (0.35, '#'), (1.0, '@'))
GRID_LEGEND = ('time spent (early steps count more): . none  : <5%  + <15%  # <35%  @ more;  '
               '[ ] start  ( ) end')
#: seconds of a cartpole or bicycle run its animation shows, and their legend
ANIMATION_S = 20.0
CONTINUOUS_LEGEND = f'the animation shows the first {ANIMATION_S:.0f} s of each'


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


def grid_frames(size: int, states: Sequence[int], start: int, gamma: float, cell: int = 32,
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


def gridworld(size: int, y: Sequence[float], triplets: np.ndarray, start: int,
              gamma: float) -> Tuple[List[np.ndarray], str]:
    """Return the view of a gridworld run from its features y and its moves."""
    states = states_of(triplets)
    text = text_map(size, y, start, int(states[-1]))
    return grid_frames(size, states, start, gamma), text + '\n\n' + GRID_LEGEND


def duration(steps: int, dt: float) -> str:
    """Return steps of dt seconds as minutes and seconds (tenths under 10 s)."""
    if steps * dt < 9.95:
        return f'{steps * dt:.1f} s'
    minutes, seconds = divmod(int(round(steps * dt)), 60)
    if not minutes:
        return f'{seconds} s'
    return f'{minutes} min {seconds} s' if seconds else f'{minutes} min'


def _lasted(what: str, steps: int, n_steps: int, dt: float) -> str:
    end = '' if steps >= n_steps else ', then it fell'
    return (f'{what} {duration(steps, dt)} of {duration(n_steps, dt)} '
            f'({steps} of {n_steps} steps){end}')


def _lean(name: str, angles_deg: np.ndarray) -> str:
    if len(angles_deg) == 0:
        return f'{name}: -'
    a = np.abs(angles_deg)
    return f'{name}: mean {a.mean():.1f} deg, at most {a.max():.1f} deg'


def _film(states: np.ndarray, seconds: float, dt: float,
          draw_state: Callable[[Any, np.ndarray], None]) -> List[np.ndarray]:
    """
    Return the first seconds of a run as images (at most 100), drawn by draw_state.

    Each image is a 160 x 120 scene above its time, the ground line drawn; a run with no state
    gives one blank image.
    """
    shown = min(len(states), max(1, int(round(seconds / dt))))
    frames = []
    for t in np.unique(np.linspace(0, shown - 1, min(100, shown)).astype(int)):
        img = Image.new('RGB', (160, 138), (255, 255, 255))
        draw = ImageDraw.Draw(img)
        draw.line([(10, 118), (150, 118)], fill=(120, 120, 120), width=2)  # track or road
        draw_state(draw, states[t])
        draw.text((6, 124), f't {t * dt:4.1f} s', fill=(0, 0, 0))
        frames.append(np.asarray(img))
    return frames or [np.full((138, 160, 3), 255, dtype=np.uint8)]


def _legend(seconds: float) -> str:
    return f'the animation shows the first {seconds:.0f} s of each'


def cartpole(states: np.ndarray, n_steps: int, dt: float,
             seconds: float = ANIMATION_S) -> Tuple[List[np.ndarray], str]:
    """Return the view of a cartpole run from its states (angle, rate) before each step."""
    states = np.asarray(states, dtype=float).reshape(-1, 2)
    text = '\n'.join([_lasted('kept the pole up', len(states), n_steps, dt),
                      _lean('pole angle', np.degrees(states[:, 0]))])

    def draw_state(draw: Any, state: np.ndarray) -> None:
        draw.rectangle([60, 100, 100, 114], fill=(90, 90, 160))  # the cart
        tip = (80 + 60 * np.sin(state[0]), 100 - 60 * np.cos(state[0]))
        draw.line([(80, 100), tip], fill=(200, 40, 40), width=4)  # the pole
    return _film(states, seconds, dt, draw_state), text + '\n\n' + _legend(seconds)


def bicycle(states: np.ndarray, n_steps: int, dt: float, fall: float,
            seconds: float = ANIMATION_S) -> Tuple[List[np.ndarray], str]:
    """Return the view of a ride from its states (tilt, rate, handlebar, rate) after each step."""
    states = np.asarray(states, dtype=float).reshape(-1, 4)
    text = '\n'.join([_lasted('rode', len(states), n_steps, dt),
                      _lean('tilt', np.degrees(states[:, 0]))
                      + f' (it falls past {np.degrees(fall):.0f})'])

    def draw_state(draw: Any, state: np.ndarray) -> None:
        tilt, bar = float(state[0]), float(state[2])
        top = (80 + 80 * np.sin(tilt), 118 - 80 * np.cos(tilt))
        draw.line([(80, 118), top], fill=(40, 40, 40), width=5)  # the bicycle from behind
        half = 18 * np.cos(bar)  # the handlebar, foreshortened as it turns
        draw.line([(top[0] - half, top[1] + 6), (top[0] + half, top[1] + 6)],
                  fill=(40, 120, 200), width=3)
        draw.ellipse([top[0] - 7, top[1] - 16, top[0] + 7, top[1] - 2], fill=(200, 40, 40))
    return _film(states, seconds, dt, draw_state), text + '\n\n' + _legend(seconds)


def postures(names: Sequence[str], states: Sequence[int], falls: int = 0) -> str:
    """Return the postures a lattice run took, in order (x k: held for k steps), and its falls."""
    parts: List[str] = []
    states = [int(s) for s in states]
    if not states:
        return 'no posture recorded'
    if min(states) < 0 or max(states) >= len(names):
        raise ValueError(f'postures {states} outside the lattice of {len(names)}')
    i = 0
    while i < len(states):
        j = i
        while j + 1 < len(states) and states[j + 1] == states[i]:
            j += 1
        parts.append(names[states[i]] + (f' x{j - i + 1}' if j > i else ''))
        i = j + 1
    fell = 'no fall' if not falls else f'{falls} fall' + ('s' if falls > 1 else '')
    return ', '.join(parts) + f' ({fell})'


#: the top of the humanoid's head above its head link's centre (m), as the reach task counts it
HEAD_TOP = 0.09


def motion(traj: Dict[str, np.ndarray], fell: bool) -> str:
    """Return where a humanoid motion's hands were and for how long, its lean and any fall."""
    t = np.asarray(traj['t'], dtype=float)
    if len(t) == 0:
        return 'no motion recorded'
    tick = float(t[0]) if len(t) == 1 else float(np.median(np.diff(t)))
    head = np.asarray(traj['head'])[:, 2] + HEAD_TOP
    shoulder = np.asarray(traj['r_shoulder'])[:, 2]
    lines = []
    for side in ('right', 'left'):
        hand = np.asarray(traj[f'{side[0]}_hand'])
        lines.append(f'{side} hand: above the head {np.sum(hand[:, 2] > head) * tick:.1f} s, '
                     f'above the shoulder {np.sum(hand[:, 2] > shoulder) * tick:.1f} s '
                     f'of {len(t) * tick:.1f} s')
    forward = 0.5 * (np.asarray(traj['r_hand'])[:, 0] + np.asarray(traj['l_hand'])[:, 0])
    lines.append(f'hands forward at most {forward.max():.2f} m; torso tilt at most '
                 f'{np.max(traj["tilt_deg"]):.0f} deg; ' + ('it fell' if fell else 'no fall'))
    return '\n'.join(lines)
