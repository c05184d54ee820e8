"""Type stubs of aerostack._core (the compiled part of the package aerostack)."""
import os
from typing import Any, Dict, Iterable, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

PathLike = Union[str, "os.PathLike[str]"]
ConfigDict = Dict[str, Dict[str, Union[bool, int, float, str]]]


class Detection:
    """One detected vehicle: an axis-aligned box in image pixels."""
    @property
    def box(self) -> Tuple[float, float, float, float]:
        """(x, y, w, h): top-left corner, width and height, image pixels."""
    @property
    def x(self) -> float: ...
    @property
    def y(self) -> float: ...
    @property
    def w(self) -> float: ...
    @property
    def h(self) -> float: ...
    @property
    def score(self) -> float:
        """Classifier confidence (detector), or 1 (segmentation)."""
    @property
    def method(self) -> str:
        """"segmentation", "detector" or "baseline-diff"."""
    @property
    def source(self) -> str:
        """"roi" (found in the motion ROI) or "stack" (in a stacked image)."""
    @property
    def stack_id(self) -> int:
        """Id of the stack's master vector when source == "stack", else -1."""
    @property
    def track_id(self) -> int:
        """Track id, -1 for an untracked detection."""


class FrameResult:
    """The detections of one frame."""
    @property
    def frame(self) -> int:
        """0-based frame index."""
    @property
    def time_s(self) -> float:
        """Seconds since the first frame."""
    @property
    def detections(self) -> List[Detection]: ...
    @property
    def boxes(self) -> npt.NDArray[np.float64]:
        """N x 4 array of (x, y, w, h)."""
    @property
    def scores(self) -> npt.NDArray[np.float64]:
        """N scores."""
    def __len__(self) -> int: ...


class Pipeline:
    """The per-frame pipeline of `aerostack detect` (motion, stacking, detection).

    config: None, a TOML config file's path, or {section: {key: value}}.
    options: method, stacking, init, tracker, stack_size, h_min, height, gsd, fps, threads,
    or "section.key" through **{...}. Bad values raise ValueError, unreadable files OSError.
    Detections carry the command's track ids (tracker="off": -1).
    """
    def __init__(self, config: Union[None, PathLike, ConfigDict] = None,
                 **options: Any) -> None: ...
    def process(self, frame: npt.NDArray[Union[np.uint8, np.uint16]],
                time_s: float = -1.0) -> List[Detection]:
        """Processes the next frame (uint8/uint16, H x W grey or H x W x 3 BGR) and returns
        its detections. The GIL is released meanwhile."""
    def reset(self) -> None:
        """Forgets all tracks and stacks (a new clip follows)."""
    @property
    def stage_times(self) -> Dict[str, float]:
        """Total milliseconds per stage since the pipeline was made."""
    @property
    def frame(self) -> int:
        """0-based index of the last processed frame (-1 before the first)."""
    @property
    def time_s(self) -> float:
        """Timestamp of the last processed frame, seconds."""
    @property
    def config(self) -> ConfigDict:
        """Every option in effect."""


class _DetectRun:
    def __init__(self, path: PathLike, config: Union[None, PathLike, ConfigDict] = None,
                 first_frame: Optional[int] = None, max_frames: Optional[int] = None,
                 **options: Any) -> None: ...
    def next(self) -> Optional[FrameResult]: ...
    @property
    def truncation_message(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def config(self) -> ConfigDict: ...


def evaluate(gt: PathLike, det: Union[PathLike, Iterable[FrameResult]], *,
             one_based: bool = False, iou: float = 0.1, frames: Optional[str] = None,
             dnc_overlap: str = "kernel", modp_convention: str = "f4de",
             dnc_classes: str = "motorcycle,bicycle,pedestrian") -> Dict[str, Any]:
    """Scores detections against ground truth (`aerostack eval --json`): tp, fp, fn,
    precision, recall, f_score, n_moda, n_modp, ..."""


def simulate(preset: str = "urban", frames: int = 100, seed: int = 1, out: PathLike = "sim",
             *, size: Optional[str] = None, video: Optional[str] = None,
             write_frames: bool = True, fault: Optional[str] = None,
             **options: Any) -> Dict[str, Any]:
    """Renders a synthetic clip with exact ground truth into `out` (`aerostack simulate`)."""


def default_config() -> ConfigDict:
    """Every option of the command's config file with its default."""


def write_csv(path: PathLike, results: Iterable[FrameResult], *, one_based: bool = False) -> None:
    """Writes MOTChallenge CSV as `aerostack detect --out` does."""
