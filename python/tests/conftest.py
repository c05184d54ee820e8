"""Shared fixtures: the command's binary and a short simulated clip made by it."""
import os
import subprocess
from pathlib import Path

import pytest

CLIP_FRAMES = 50


@pytest.fixture(scope="session")
def binary() -> str:
    path = os.environ.get("AEROSTACK_BINARY", "build/bin/aerostack")
    if not Path(path).exists():
        pytest.fail(f"{path}: aerostack binary not found (set AEROSTACK_BINARY)")
    return path


def run_cli(binary, *args, check=True):
    """Runs the command; returns the CompletedProcess (text)."""
    result = subprocess.run([binary, *map(str, args)], capture_output=True, text=True)
    if check and result.returncode != 0:
        raise AssertionError(f"aerostack {' '.join(map(str, args))} failed: {result.stderr}")
    return result


@pytest.fixture(scope="session")
def clip(binary, tmp_path_factory) -> Path:
    """CLIP_FRAMES frames of the urban preset, 960x540, seed 1: PNG frames, ground truth, an
    MJPG video (about 8 detections a frame)."""
    out = tmp_path_factory.mktemp("clip")
    run_cli(binary, "simulate", "--preset", "urban", "--frames", CLIP_FRAMES, "--seed", 1,
            "--size", "960x540", "--out", out, "--video", out / "clip.avi", "--no-progress")
    return out
