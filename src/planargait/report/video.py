"""Video of an evaluation episode: GIF always, MP4 where imageio's ffmpeg is available."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from planargait.atomic import atomic_path


def write_videos(frames: list[np.ndarray], stem: str | Path, fps: float) -> list[Path]:
    import imageio.v3 as iio

    paths = []
    gif = Path(f"{stem}.gif")
    with atomic_path(gif) as tmp:
        iio.imwrite(tmp, np.stack(frames), extension=".gif", duration=1000.0 / fps, loop=0)
    paths.append(gif)
    try:
        import imageio_ffmpeg  # noqa: F401
    except ImportError:
        return paths
    mp4 = Path(f"{stem}.mp4")
    with atomic_path(mp4) as tmp:
        _write_mp4(tmp, frames, fps)
    paths.append(mp4)
    return paths


def _write_mp4(path: Path, frames: list[np.ndarray], fps: float) -> None:
    import imageio.v2 as imageio

    with imageio.get_writer(path, format="FFMPEG", mode="I", fps=fps, codec="libx264", macro_block_size=8) as writer:
        for frame in frames:
            writer.append_data(frame)
