"""Pipeline: every accepted array layout gives the grey uint8 frame's detections; options,
config files and dicts end up as the command's; reset, stage times, threads."""
import threading
import tomllib
from pathlib import Path

import cv2
import numpy as np
import pytest

import aerostack
from conftest import run_cli

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def frames(clip):
    files = sorted((clip / "frames").iterdir())[:25]
    return [cv2.imread(str(f), cv2.IMREAD_GRAYSCALE) for f in files]


def run(frames, convert=lambda f: f, **options):
    pipeline = aerostack.Pipeline(**options)
    return [[(d.box, d.score, d.source, d.stack_id) for d in pipeline.process(convert(f))]
            for f in frames]


@pytest.fixture(scope="module")
def reference(frames):
    result = run(frames)
    assert sum(map(len, result)) > 20, "the clip should give detections"
    return result


def embedded(f):
    big = np.zeros((f.shape[0] + 7, f.shape[1] + 13), np.uint8)
    big[3:3 + f.shape[0], 5:5 + f.shape[1]] = f
    view = big[3:3 + f.shape[0], 5:5 + f.shape[1]]  # rows strided: used in place
    assert not view.flags.c_contiguous
    return view


CONVERSIONS = {
    "row_strided_view": embedded,
    "fortran_order": np.asfortranarray,
    "every_other_column_of_a_doubled_frame": lambda f: np.repeat(f, 2, axis=1)[:, ::2],
    "h_w_1": lambda f: f[:, :, None],
    "uint16_scaled": lambda f: f.astype(np.uint16) * 257,
    "bgr": lambda f: cv2.cvtColor(f, cv2.COLOR_GRAY2BGR),
    "bgra": lambda f: cv2.cvtColor(f, cv2.COLOR_GRAY2BGRA),
    "bgr_uint16": lambda f: cv2.cvtColor(f, cv2.COLOR_GRAY2BGR).astype(np.uint16) * 257,
    "read_only": lambda f: np.frombuffer(f.tobytes(), np.uint8).reshape(f.shape),
}


@pytest.mark.parametrize("name", sorted(CONVERSIONS))
def test_array_layouts_give_the_grey_frames_detections(frames, reference, name):
    assert run(frames, CONVERSIONS[name]) == reference


def test_the_frame_is_not_kept_after_process(frames, reference):
    # One buffer reused for every frame: the pipeline must not read it later.
    pipeline = aerostack.Pipeline()
    buffer = np.empty_like(frames[0])
    got = []
    for f in frames:
        buffer[:] = f
        got.append([(d.box, d.score, d.source, d.stack_id) for d in pipeline.process(buffer)])
        buffer[:] = 0
    assert got == reference


def test_reset_starts_over(frames, reference):
    pipeline = aerostack.Pipeline()
    for f in frames[:10]:
        pipeline.process(f)
    pipeline.reset()
    again = [[(d.box, d.score, d.source, d.stack_id) for d in pipeline.process(f)] for f in frames]
    assert again == reference


def test_reset_starts_the_track_ids_over(frames):
    def ids(pipeline):
        return [[d.track_id for d in pipeline.process(f)] for f in frames]
    fresh = ids(aerostack.Pipeline())
    assert any(i >= 1 for frame in fresh for i in frame)
    pipeline = aerostack.Pipeline()
    ids(pipeline)
    pipeline.reset()
    assert ids(pipeline) == fresh


def test_detection_fields(frames):
    pipeline = aerostack.Pipeline(method="detector", h_min=10)  # stacks serve within 25 frames
    per_frame = [pipeline.process(f) for f in frames]
    detections = [d for ds in per_frame for d in ds]
    assert detections
    for d in detections:
        assert d.box == (d.x, d.y, d.w, d.h) and d.w > 0 and d.h > 0
        assert d.method == "detector" and d.source in ("roi", "stack")
        assert (d.stack_id >= 0) == (d.source == "stack")
        assert d.track_id >= -1
        assert "Detection(box=" in repr(d)
    assert {d.source for d in detections} == {"roi", "stack"}
    # Confirmed tracks number from 1, and no frame holds one id twice.
    assert any(d.track_id >= 1 for d in detections)
    for ds in per_frame:
        ids = [d.track_id for d in ds if d.track_id >= 1]
        assert len(ids) == len(set(ids))
    untracked = aerostack.Pipeline(method="detector", h_min=10, tracker="off")
    assert all(d.track_id == -1 for f in frames for d in untracked.process(f))


def test_frame_result_arrays(clip):
    results = list(aerostack.detect(clip, max_frames=15))
    r = max(results, key=len)
    assert r.boxes.shape == (len(r), 4) and r.boxes.dtype == np.float64
    assert r.boxes.tolist() == [list(d.box) for d in r.detections]
    assert r.scores.tolist() == [d.score for d in r.detections]
    assert [x.time_s for x in results[:3]] == [0.0, 0.04, 0.08]


def test_stage_times_and_timestamps(frames):
    pipeline = aerostack.Pipeline()
    assert pipeline.frame == -1
    for i, f in enumerate(frames[:5]):
        pipeline.process(f, time_s=0.5 * i)
    assert pipeline.frame == 4 and pipeline.time_s == 2.0
    times = pipeline.stage_times
    assert {"motion", "detection"} <= set(times) and all(v >= 0 for v in times.values())
    assert times["motion"] > 0


def test_two_threads_give_the_sequential_results(frames, reference):
    got = [None, None]

    def work(i):
        got[i] = run(frames, threads=1)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert got == [reference, reference]


def test_default_config_is_the_commands(binary):
    expected = tomllib.loads(run_cli(binary, "config", "--defaults").stdout)
    assert aerostack.default_config() == expected


def test_config_file_dict_and_keywords(binary):
    path = REPO / "configs" / "egtest01.toml"
    as_dict = tomllib.loads(path.read_text())
    from_file = aerostack.Pipeline(path).config
    assert aerostack.Pipeline(config=as_dict).config == from_file
    expected = tomllib.loads(run_cli(binary, "config", "--check", path).stdout)
    assert from_file == expected
    p = aerostack.Pipeline({"stacking": {"h_min": 12}}, stacking="mean", gsd=0.25, fps=30,
                           stack_size=(90, 250), **{"stacking.height": 40})
    c = p.config
    assert c["pipeline"]["stacking"] == "mean"
    assert (c["pipeline"]["gsd_m_per_px"], c["pipeline"]["fps"]) == (0.25, 30.0)
    assert (c["stacking"]["h_min"], c["stacking"]["height"]) == (12, 40)
    assert (c["stacking"]["area_width_px"], c["stacking"]["area_length_px"]) == (90, 250)
    # Named keywords win over the dict, as named flags win over --config.
    assert aerostack.Pipeline({"stacking": {"h_min": 12}}, h_min=7).config["stacking"]["h_min"] == 7


def test_help_shows_the_api():
    assert "process" in aerostack.Pipeline.__doc__ or aerostack.Pipeline.process.__doc__
    assert "GIL" in aerostack.Pipeline.process.__doc__
    assert "yields one FrameResult" in aerostack.detect.__doc__
    stubs = Path(aerostack.__file__).with_name("__init__.pyi")
    assert stubs.exists() and Path(aerostack.__file__).with_name("py.typed").exists()
