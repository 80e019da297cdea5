"""Headless videos of trials: collect ``rgb_array`` frames, write MP4 or GIF.

Any environment created with ``render_mode="rgb_array"`` works. Offscreen MuJoCo rendering
needs an OpenGL platform without a display: set ``MUJOCO_GL=egl`` (or ``osmesa`` with
``PYOPENGL_PLATFORM=osmesa``) before importing mujoco.

Writing needs the ``video`` extra (``pip install compskill[video]``: imageio, imageio-ffmpeg);
GIFs need only imageio.

Example::

    env = gymnasium.make("compskill/NunchakuFlip-v0", render_mode="rgb_array")
    rec = VideoRecorder(fps=50, every=20)     # one frame per 20 steps at 1 kHz
    obs, info = env.reset(seed=0)
    rec.capture(env)
    for action in actions:
        env.step(action)
        rec.capture(env)
    rec.save("trial.mp4")
    env.close()
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from compskill._io import atomic_path
from compskill._validation import check_int, check_real

__all__ = ["VideoRecorder", "frame_strip", "write_video"]

_FORMATS = (".mp4", ".gif")


def _import_imageio() -> Any:
    try:
        import imageio.v2 as imageio
    except ImportError as exc:  # pragma: no cover - depends on the installation
        raise ImportError(
            "writing videos needs imageio; install the 'video' extra: pip install compskill[video]"
        ) from exc
    return imageio


def _check_frames(frames: Sequence[np.ndarray], name: str = "frames") -> list[np.ndarray]:
    out = [np.asarray(f) for f in frames]
    if not out:
        raise ValueError(f"{name}: expected at least one frame, got 0")
    shape = out[0].shape
    for i, f in enumerate(out):
        if f.ndim != 3 or f.shape[2] not in (3, 4):
            raise ValueError(f"{name}[{i}]: expected an (H, W, 3) image, got shape {f.shape}")
        if f.shape != shape:
            raise ValueError(f"{name}[{i}]: expected shape {shape} like frame 0, got {f.shape}")
    return [np.ascontiguousarray(f[..., :3], dtype=np.uint8) for f in out]


def write_video(
    frames: Sequence[np.ndarray], path: str | os.PathLike[str], *, fps: float = 30.0
) -> Path:
    """Write frames to ``path`` (``.mp4`` with H.264, or ``.gif``) atomically.

    Parameters
    ----------
    frames : sequence of ndarray of shape (H, W, 3), uint8
        The frames, all of one size (MP4 needs even H and W; odd sizes are padded).
    path : str or path-like
        Output file; its suffix picks the format.
    fps : float, default 30.0
        Frames per second.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    ValueError
        If there are no frames, their shapes differ, or the suffix is not .mp4 or .gif.
    ImportError
        If imageio (or imageio-ffmpeg for MP4) is missing.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in _FORMATS:
        raise ValueError(f"path: expected a .mp4 or .gif file name, got {path.name!r}")
    fps = check_real(fps, "fps", low=0.0, low_open=True, high=1000.0)
    imgs = _check_frames(frames)
    imageio = _import_imageio()
    with atomic_path(path) as tmp:
        if suffix == ".gif":
            imageio.mimsave(tmp, imgs, format="GIF", duration=1000.0 / fps, loop=0)
        else:
            h, w = imgs[0].shape[:2]
            ph, pw = h % 2, w % 2
            if ph or pw:
                imgs = [np.pad(f, ((0, ph), (0, pw), (0, 0)), mode="edge") for f in imgs]
            with imageio.get_writer(
                tmp,
                format="FFMPEG",
                fps=fps,
                codec="libx264",
                pixelformat="yuv420p",
                macro_block_size=1,
            ) as writer:
                for f in imgs:
                    writer.append_data(f)
    return path


def frame_strip(frames: Sequence[np.ndarray], *, columns: int = 4) -> np.ndarray:
    """Tile frames into one image (row-major), e.g. for a key-frame figure.

    Parameters
    ----------
    frames : sequence of ndarray of shape (H, W, 3)
    columns : int, default 4

    Returns
    -------
    ndarray of shape (rows * H, columns * W, 3), uint8
    """
    imgs = _check_frames(frames)
    columns = check_int(columns, "columns", low=1)
    h, w = imgs[0].shape[:2]
    rows = -(-len(imgs) // columns)
    out = np.full((rows * h, columns * w, 3), 255, dtype=np.uint8)
    for i, f in enumerate(imgs):
        r, c = divmod(i, columns)
        out[r * h : (r + 1) * h, c * w : (c + 1) * w] = f
    return out


class VideoRecorder:
    """Collect frames from an environment every ``every`` calls of :meth:`capture`.

    Parameters
    ----------
    fps : float, default 50.0
        Playback rate of the written video.
    every : int, default 1
        Keep one frame per ``every`` captures (20 gives 50 fps of a 1 kHz simulation in real
        time when ``fps=50``).
    """

    def __init__(self, fps: float = 50.0, every: int = 1) -> None:
        self.fps = check_real(fps, "fps", low=0.0, low_open=True, high=1000.0)
        self.every = check_int(every, "every", low=1)
        self.frames: list[np.ndarray] = []
        self._calls = 0

    def capture(self, env: Any) -> None:
        """Render ``env`` (``render_mode="rgb_array"``) if this call is one to keep.

        Raises
        ------
        ValueError
            If the environment returns no frame (another render mode).
        """
        keep = self._calls % self.every == 0
        self._calls += 1
        if not keep:
            return
        frame = env.render()
        if frame is None:
            raise ValueError("env: render() returned None; create it with render_mode='rgb_array'")
        self.frames.append(np.asarray(frame).copy())

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the frames collected so far (see :func:`write_video`)."""
        return write_video(self.frames, path, fps=self.fps)
