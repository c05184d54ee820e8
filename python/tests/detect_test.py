"""The module gives the command's results: byte-identical CSV (track ids included) on the same
clip, through detect(), through a frame-by-frame loop over cv2 frames, and through the example
script."""
import gc
import os
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

import aerostack
from conftest import CLIP_FRAMES, run_cli

REPO = Path(__file__).resolve().parents[2]


def csv_line(frame, d):
    x, y, w, h = d.box
    return f"{frame},{d.track_id},{x:.2f},{y:.2f},{w:.2f},{h:.2f},{d.score:.4f},-1,-1,-1\n"


@pytest.mark.parametrize("method", ["segmentation", "detector"])
def test_detect_writes_the_commands_csv(binary, clip, tmp_path, method):
    cli_csv = tmp_path / "cli.csv"
    run_cli(binary, "detect", clip, "--method", method, "--out", cli_csv, "--no-progress")
    results = list(aerostack.detect(clip, method=method))
    # The command's tracker runs too: the same track ids.
    assert any(d.track_id >= 1 for r in results for d in r.detections)
    assert [r.frame for r in results] == list(range(CLIP_FRAMES))
    py_csv = tmp_path / "py.csv"
    aerostack.write_csv(py_csv, results)
    expected = cli_csv.read_bytes()
    assert expected.count(b"\n") > 4 * CLIP_FRAMES, "the clip should give detections"
    assert py_csv.read_bytes() == expected
    # Formatted here instead of by write_csv: the same bytes.
    text = "".join(csv_line(r.frame, d) for r in results for d in r.detections)
    assert text.encode() == expected


def test_detect_options_and_frame_range(binary, clip, tmp_path):
    cli_csv = tmp_path / "cli.csv"
    run_cli(binary, "detect", clip, "--tracker", "off", "--stacking", "off", "--first-frame", 5,
            "--max-frames", 20,
            "--set", "stacking.h_min=10", "--out", cli_csv, "--no-progress")
    results = list(aerostack.detect(str(clip), stacking="off", first_frame=5, max_frames=20,
                                    tracker="off", **{"stacking.h_min": 10}))
    assert all(d.track_id == -1 for r in results for d in r.detections)
    assert len(results) == 20
    text = "".join(csv_line(r.frame, d) for r in results for d in r.detections)
    assert text == cli_csv.read_text()


def test_cv2_frame_loop_matches_the_command_on_a_video(binary, clip, tmp_path):
    video = clip / "clip.avi"
    cli_csv = tmp_path / "cli.csv"
    run_cli(binary, "detect", video, "--method", "detector", "--gsd", 0.3, "--out", cli_csv,
            "--no-progress")
    cap = cv2.VideoCapture(str(video))
    assert cap.isOpened()
    pipeline = aerostack.Pipeline(method="detector", gsd=0.3, fps=cap.get(cv2.CAP_PROP_FPS))
    lines, frame_index = [], 0
    while True:
        ok, frame = cap.read()  # BGR, H x W x 3 uint8
        if not ok:
            break
        assert frame.ndim == 3 and frame.dtype == np.uint8
        lines += [csv_line(frame_index, d) for d in pipeline.process(frame)]
        frame_index += 1
    assert frame_index == CLIP_FRAMES
    assert pipeline.frame == CLIP_FRAMES - 1
    assert "".join(lines) == cli_csv.read_text()
    assert len(lines) > 4 * CLIP_FRAMES


def test_png_frames_grey_and_colour_give_the_same_detections(clip):
    files = sorted((clip / "frames").iterdir())
    scene = (clip / "scene.toml").read_text()
    assert "gsd_m_per_px = 0.3" in scene and "fps = 25" in scene
    reference = [csv_line(r.frame, d) for r in aerostack.detect(clip) for d in r.detections]
    grey, colour = aerostack.Pipeline(), aerostack.Pipeline()
    lines_grey, lines_colour = [], []
    for i, f in enumerate(files):
        lines_grey += [csv_line(i, d) for d in grey.process(cv2.imread(str(f), cv2.IMREAD_GRAYSCALE))]
        lines_colour += [csv_line(i, d) for d in colour.process(cv2.imread(str(f), cv2.IMREAD_COLOR))]
    assert lines_grey == reference
    assert lines_colour == reference


def test_example_script_writes_the_commands_csv(binary, clip, tmp_path):
    video = clip / "clip.avi"
    cli_csv = tmp_path / "cli.csv"
    run_cli(binary, "detect", video, "--method", "detector", "--gsd", 0.3, "--out", cli_csv,
            "--no-progress")
    out = tmp_path / "example.csv"
    result = subprocess.run([sys.executable, str(REPO / "examples/python/detect_video.py"),
                             str(video), str(out)], capture_output=True, text=True,
                            env=dict(os.environ))
    assert result.returncode == 0, result.stderr
    assert out.read_bytes() == cli_csv.read_bytes()


def test_evaluate_matches_the_commands_json(binary, clip, tmp_path):
    cli_csv, cli_json = tmp_path / "cli.csv", tmp_path / "m.json"
    run_cli(binary, "detect", clip, "--out", cli_csv, "--no-progress")
    run_cli(binary, "eval", "--gt", clip / "gt_moving.txt", "--det", cli_csv, "--json", cli_json)
    import json
    expected = json.loads(cli_json.read_text())
    got = aerostack.evaluate(clip / "gt_moving.txt", cli_csv)
    for key in ("tp", "fp", "fn", "precision", "recall", "f_score", "n_moda", "n_modp"):
        assert got[key] == expected[key], key
    assert got["tp"] > 0
    # The results themselves instead of the file: the same counts.
    from_results = aerostack.evaluate(str(clip / "gt_moving.txt"), list(aerostack.detect(clip)))
    assert (from_results["tp"], from_results["fp"], from_results["fn"]) == \
        (got["tp"], got["fp"], got["fn"])
    stricter = aerostack.evaluate(clip / "gt_moving.txt", cli_csv, iou=0.9)
    assert stricter["tp"] < got["tp"]


def test_simulate_writes_the_commands_bytes(binary, tmp_path):
    run_cli(binary, "simulate", "--preset", "overtake", "--frames", 5, "--seed", 3, "--size",
            "320x240", "--out", tmp_path / "cli", "--no-progress")
    summary = aerostack.simulate("overtake", 5, 3, tmp_path / "py", size="320x240")
    assert summary["frames"] == 5 and (summary["width"], summary["height"]) == (320, 240)
    for name in ("gt_moving.txt", "gt_all.txt", "homographies.txt", "scene.toml"):
        cli_file, py_file = tmp_path / "cli" / name, tmp_path / "py" / name
        if cli_file.exists():
            assert py_file.read_bytes() == cli_file.read_bytes(), name
    cli_frames = sorted((tmp_path / "cli" / "frames").iterdir())
    py_frames = sorted((tmp_path / "py" / "frames").iterdir())
    assert [f.name for f in cli_frames] == [f.name for f in py_frames]
    assert all(a.read_bytes() == b.read_bytes() for a, b in zip(cli_frames, py_frames))


def os_threads():
    return len(os.listdir("/proc/self/task"))


def test_detect_stopped_early_releases_its_threads(clip):
    list(aerostack.detect(clip, max_frames=5))  # OpenCV's worker pool exists from here on
    gc.collect()
    baseline = os_threads()
    it = aerostack.detect(clip)
    assert [next(it).frame for _ in range(3)] == [0, 1, 2]
    assert os_threads() > baseline  # the read-ahead (and overlapped stage) threads run
    it.close()
    gc.collect()
    assert os_threads() == baseline
