"""Type stubs of the package aerostack."""
from typing import Any, Iterator, Optional, Union

from ._core import (ConfigDict, Detection, FrameResult, PathLike, Pipeline, __version__,
                    default_config, evaluate, simulate, write_csv)

__all__ = ["Detection", "FrameResult", "Pipeline", "default_config", "detect", "evaluate",
           "simulate", "write_csv", "__version__"]


def detect(path: PathLike, config: Union[None, PathLike, ConfigDict] = None, *,
           first_frame: Optional[int] = None, max_frames: Optional[int] = None,
           **options: Any) -> Iterator[FrameResult]:
    """Runs the pipeline over a video, image folder or pattern (`aerostack detect PATH`) and
    yields one FrameResult per frame."""
