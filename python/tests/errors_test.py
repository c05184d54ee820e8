"""Bad input raises ValueError / OSError (TypeError for wrong Python types) with the
command's one-line message, and never crashes the interpreter."""
import numpy as np
import pytest

import aerostack
from conftest import run_cli


def cli_error(binary, *args):
    """The command's message for the same mistake, without the 'error: ' prefix."""
    result = run_cli(binary, *args, check=False)
    assert result.returncode == 1, result.stderr
    lines = result.stderr.strip().splitlines()
    assert lines[-1].startswith("error: ")
    return lines[-1][len("error: "):]


@pytest.mark.parametrize("kind,cli_args,py_options", [
    (ValueError, ["--method", "nope"], dict(method="nope")),
    (ValueError, ["--stacking", "sideways"], dict(stacking="sideways")),
    (ValueError, ["--set", "stacking.h_min=-5"], {"stacking.h_min": -5}),
    (ValueError, ["--set", "stacking.no_such_key=1"], {"stacking.no_such_key": 1}),
    (ValueError, ["--set", "nosection.key=1"], {"nosection.key": 1}),
    (ValueError, ["--gsd", "-1"], dict(gsd=-1.0)),
    (ValueError, ["--stack-size", "big"], dict(stack_size="big")),
    (OSError, ["--config", "no/such/config.toml"], dict(config="no/such/config.toml")),
    (OSError, ["--method", "detector", "--set", "detector.model_path=no/such.model"],
     {"method": "detector", "detector.model_path": "no/such.model"}),
])
def test_pipeline_options_fail_as_the_command_does(binary, clip, kind, cli_args, py_options):
    expected = cli_error(binary, "detect", clip, *cli_args, "--no-progress")
    with pytest.raises(kind) as e:
        aerostack.Pipeline(**py_options)
    assert str(e.value) == expected
    with pytest.raises(kind) as e:
        next(aerostack.detect(clip, **py_options))
    assert str(e.value) == expected


def test_config_dict_values_fail_as_set_does(binary, clip):
    expected = cli_error(binary, "detect", clip, "--set", "stacking.h_min=abc")
    with pytest.raises(ValueError) as e:
        aerostack.Pipeline({"stacking": {"h_min": "abc"}})
    assert str(e.value) == expected
    with pytest.raises(ValueError, match="expected a dict"):
        aerostack.Pipeline({"stacking": 3})
    with pytest.raises(TypeError):
        aerostack.Pipeline({"stacking": {"h_min": [1, 2]}})
    with pytest.raises(TypeError, match="unexpected keyword argument 'colour'"):
        aerostack.Pipeline(colour="red")
    with pytest.raises(TypeError):
        aerostack.Pipeline(h_min="many")
    with pytest.raises(TypeError):
        aerostack.Pipeline(config=42)


def test_missing_inputs(binary, tmp_path):
    missing = tmp_path / "missing.mp4"
    expected = cli_error(binary, "detect", missing)
    with pytest.raises(OSError) as e:
        next(aerostack.detect(missing))
    assert str(e.value) == expected
    bad_gt = tmp_path / "gt.txt"
    bad_gt.write_text("0,1,2\n")
    det = tmp_path / "det.csv"
    det.write_text("")
    expected = cli_error(binary, "eval", "--gt", bad_gt, "--det", det)
    with pytest.raises(ValueError) as e:
        aerostack.evaluate(bad_gt, det)
    assert str(e.value) == expected
    with pytest.raises(OSError):
        aerostack.evaluate(tmp_path / "no_gt.txt", det)
    with pytest.raises(ValueError):
        aerostack.simulate("nowhere", 5, 1, tmp_path / "sim")
    with pytest.raises(ValueError):
        aerostack.simulate("urban", 5, 1, tmp_path / "sim", size="huge")


@pytest.mark.parametrize("frame", [
    np.zeros((64, 64), np.float64),
    np.zeros((64, 64), np.int16),
    np.zeros((64, 64), np.bool_),
    np.zeros((64, 64), np.uint32),
    np.zeros((64, 64, 2), np.uint8),
    np.zeros((64, 64, 3, 1), np.uint8),
    np.zeros(64, np.uint8),
    np.zeros((), np.uint8),
    np.zeros((0, 0), np.uint8),
    np.zeros((0, 64), np.uint8),
    np.zeros((64, 0, 3), np.uint8),
    np.zeros((64, 64), ">u2"),
], ids=lambda f: f"{f.dtype.str}{f.shape}")
def test_unsupported_arrays_raise_value_error(frame):
    pipeline = aerostack.Pipeline()
    with pytest.raises(ValueError, match="^frame: "):
        pipeline.process(frame)
    pipeline.process(np.zeros((64, 64), np.uint8))  # still usable


def test_not_an_array_raises_type_error():
    pipeline = aerostack.Pipeline()
    for frame in ([[0, 1], [2, 3]], None, "frame.png"):
        with pytest.raises(TypeError, match="expected a numpy array"):
            pipeline.process(frame)


@pytest.mark.parametrize("method", ["segmentation", "detector", "baseline-diff"])
def test_tiny_changing_and_odd_frames_do_not_crash(method):
    pipeline = aerostack.Pipeline(method=method)
    rng = np.random.default_rng(1)
    for shape in [(1, 1), (2, 3), (5, 5), (17, 9), (64, 48), (64, 48), (48, 64), (300, 200)]:
        for _ in range(3):
            frame = rng.integers(0, 256, shape, dtype=np.uint8)
            try:
                detections = pipeline.process(frame)
            except ValueError as e:
                assert str(e)
                continue
            assert isinstance(detections, list)
    for frame in (np.zeros((100, 100), np.uint8), np.full((100, 100), 255, np.uint8)):
        assert isinstance(pipeline.process(frame), list)
