"""
Frames of demonstrations as a person sees them: captions, side by side, GIFs, PNGs.

World-independent (RGB arrays, Pillow): a world's renderer gives frames (the humanoid's
offscreen camera, the gridworld's map), and these write them. ``side_by_side`` joins two
demonstrations (new vs best so far) into one labelled strip, ``compose_pair`` does it for two
GIFs already written (captioned with their policy ids).
"""
import os
from typing import List, Sequence, Tuple

import numpy as np
from PIL import Image, ImageDraw


def label(frame: np.ndarray, text: str) -> np.ndarray:
    """Return the frame with a caption in its top-left corner."""
    img = Image.fromarray(frame)
    draw = ImageDraw.Draw(img)
    draw.rectangle([0, 0, 8 + 7 * len(text), 16], fill=(255, 255, 255))
    draw.text((4, 3), text, fill=(0, 0, 0))
    return np.asarray(img)


def side_by_side(left: Sequence[np.ndarray], right: Sequence[np.ndarray],
                 labels: Tuple[str, str] = ('new', 'best so far'),
                 gap: int = 6) -> List[np.ndarray]:
    """Two frame sequences joined left | right; the shorter one holds its last frame."""
    if not left or not right:
        raise ValueError('both demonstrations need at least one frame')
    n = max(len(left), len(right))
    out = []
    for i in range(n):
        a = label(left[min(i, len(left) - 1)], labels[0])
        b = label(right[min(i, len(right) - 1)], labels[1])
        h = max(a.shape[0], b.shape[0])
        canvas = np.full((h, a.shape[1] + gap + b.shape[1], 3), 255, dtype=np.uint8)
        canvas[:a.shape[0], :a.shape[1]] = a
        canvas[:b.shape[0], a.shape[1] + gap:] = b
        out.append(canvas)
    return out


def load_gif(path: str) -> List[np.ndarray]:
    """Return the RGB frames of a GIF."""
    frames = []
    with Image.open(path) as img:
        for i in range(getattr(img, 'n_frames', 1)):
            img.seek(i)
            frames.append(np.asarray(img.convert('RGB')))
    return frames


def compose_pair(new_gif: str, best_gif: str, out: str, new_id: int, best_id: int) -> str:
    """
    Write one GIF of two rendered demonstrations, new on the left and best on the right.

    Each is captioned with its role and policy id; written atomically (a reader never sees
    half a file).
    """
    frames = side_by_side(load_gif(new_gif), load_gif(best_gif),
                          labels=(f'new: policy {new_id}', f'best: policy {best_id}'))
    tmp = out + '.tmp.gif'
    save_gif(frames, tmp)
    os.replace(tmp, out)
    return out


def save_frames(frames: Sequence[np.ndarray], folder: str, prefix: str = 'frame') -> List[str]:
    """Write frames as numbered PNGs; returns their paths."""
    os.makedirs(folder, exist_ok=True)
    paths = []
    for i, frame in enumerate(frames):
        path = os.path.join(folder, f'{prefix}_{i:04d}.png')
        Image.fromarray(frame).save(path)
        paths.append(path)
    return paths


def save_gif(frames: Sequence[np.ndarray], path: str, fps: float = 10.0) -> str:
    """Write frames as a looping GIF; returns its path."""
    if not frames:
        raise ValueError('no frames to write')
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    images = [Image.fromarray(f) for f in frames]
    images[0].save(path, save_all=True, append_images=images[1:],
                   duration=int(round(1000.0 / fps)), loop=0)
    return path
