"""aerostack: moving vehicle detection in top-view aerial video, improved by image stacking.

Teutsch, Krueger, Beyerer: Moving object detection in top-view aerial videos improved by
image stacking, Optical Engineering 56(8), 2017.

    import cv2, aerostack
    pipeline = aerostack.Pipeline(method="detector", gsd=0.3, fps=25)
    cap = cv2.VideoCapture("video.mp4")
    while True:
        ok, frame = cap.read()
        if not ok:
            break
        for d in pipeline.process(frame):     # BGR or grey numpy array
            x, y, w, h = d.box

    for result in aerostack.detect("video.mp4", method="detector"):
        print(result.frame, result.boxes)     # N x 4 array of (x, y, w, h)

Options are those of `aerostack detect` (see default_config()); bad values raise
ValueError with the command's one-line message, unreadable files OSError.
"""
import warnings as _warnings
from typing import Any, Iterator, Optional

from ._core import (Detection, FrameResult, Pipeline, __version__, default_config, evaluate,
                    simulate, write_csv)
from . import _core

__all__ = ["Detection", "FrameResult", "Pipeline", "default_config", "detect", "evaluate",
           "simulate", "write_csv", "__version__"]


def detect(path: Any, config: Any = None, *, first_frame: Optional[int] = None,
           max_frames: Optional[int] = None, **options: Any) -> Iterator[FrameResult]:
    """Runs the pipeline over a video file, an image folder or a pattern ("frames/%05d.png"),
    as `aerostack detect PATH` does, and yields one FrameResult per frame.

    config and **options as for Pipeline; first_frame (0-based) and max_frames select frames.
    The frame rate comes from the video unless fps is given; a folder written by
    `aerostack simulate` (or simulate()) brings its GSD and frame rate along; otherwise,
    without gsd, the GSD is estimated from the first 90 frames as the command does. The input is
    opened (and bad options rejected) when iteration starts. A truncated input ends the
    iteration with a RuntimeWarning naming where it stopped.
    """
    run = _core._DetectRun(path, config, first_frame, max_frames, **options)
    while True:
        result = run.next()
        if result is None:
            break
        yield result
    if run.truncation_message:
        _warnings.warn(run.truncation_message, RuntimeWarning, stacklevel=2)
