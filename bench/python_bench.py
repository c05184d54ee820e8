"""Python overhead: a Pipeline.process loop against `aerostack detect` on the same frames.

    PYTHONPATH=build/python python3 bench/python_bench.py [--frames 100] [--size 1280x720]
        [--preset urban] [--method detector] [--threads 0] [--repeats 3] [--binary build/bin/aerostack]

Simulates a clip (seed 1) as PNG frames, then runs, alternating, `repeats` times each:
  cli            aerostack detect DIR --out CSV: the fps it reports (frames decoded on its
                 read-ahead thread)
  python         Pipeline.process over the frames, decoded beforehand with cv2.imread
  python+imread  cv2.imread and Pipeline.process in one loop (no read-ahead)
  python detect  aerostack.detect(DIR) (the command's frame source, no read-ahead)
and prints the best run of each (fps, stage-sum ms/frame) and python / cli. Both sides also
write or compare detections: the Python CSV must equal the command's.
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import cv2

import aerostack


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=100)
    ap.add_argument("--size", default="1280x720")
    ap.add_argument("--preset", default="urban")
    ap.add_argument("--method", default="detector")
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--binary", default=os.environ.get("AEROSTACK_BINARY", "build/bin/aerostack"))
    args = ap.parse_args()

    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        clip = tmp / "clip"
        aerostack.simulate(args.preset, args.frames, 1, clip, size=args.size)
        files = sorted((clip / "frames").iterdir())
        frames = [cv2.imread(str(f), cv2.IMREAD_GRAYSCALE) for f in files]
        scene = dict(gsd=0.3, fps=25.0)  # the simulator's defaults, as scene.toml states
        options = dict(method=args.method, threads=args.threads, **scene)

        def cli():
            out = subprocess.run([args.binary, "detect", str(clip), "--method", args.method,
                                  "--threads", str(args.threads), "--out", str(tmp / "cli.csv"),
                                  "--no-progress"], capture_output=True, text=True, check=True)
            fps = float(re.search(r"([0-9.]+) fps", out.stdout).group(1))
            stages = re.search(r"per-stage ms/frame:(.*?)\(", out.stdout).group(1)
            return fps, sum(float(v) for v in re.findall(r" ([0-9]+\.[0-9]+)", stages))

        def python_loop(read):
            pipeline = aerostack.Pipeline(**options)
            lines = []
            start = time.perf_counter()
            for i, f in enumerate(files if read else frames):
                frame = cv2.imread(str(f), cv2.IMREAD_GRAYSCALE) if read else f
                for d in pipeline.process(frame):
                    x, y, w, h = d.box
                    lines.append(f"{i},{d.track_id},{x:.2f},{y:.2f},{w:.2f},{h:.2f},"
                                 f"{d.score:.4f},-1,-1,-1\n")
            seconds = time.perf_counter() - start
            (tmp / "py.csv").write_text("".join(lines))
            return len(files) / seconds, sum(pipeline.stage_times.values()) / len(files)

        def python_detect():
            start = time.perf_counter()
            results = list(aerostack.detect(clip, method=args.method, threads=args.threads))
            seconds = time.perf_counter() - start
            aerostack.write_csv(tmp / "py.csv", results)
            return len(results) / seconds, float("nan")

        variants = {"cli": cli, "python": lambda: python_loop(False),
                    "python+imread": lambda: python_loop(True), "python detect": python_detect}
        best = {name: (0.0, 0.0) for name in variants}
        for _ in range(args.repeats):
            for name, run in variants.items():
                fps, stage_ms = run()
                if name != "cli" and (tmp / "py.csv").read_bytes() != (tmp / "cli.csv").read_bytes():
                    sys.exit(f"error: {name} gave other detections than the command")
                if fps > best[name][0]:
                    best[name] = (fps, stage_ms)

    print(f"python_bench --frames {args.frames} --size {args.size} --preset {args.preset} "
          f"--method {args.method} --threads {args.threads} --repeats {args.repeats} "
          f"(best of {args.repeats}, same detections on every run)")
    print("| variant | fps | stage-sum ms/frame | fps / cli fps |")
    print("|---|---|---|---|")
    cli_fps = best["cli"][0]
    for name, (fps, stage_ms) in best.items():
        print(f"| {name} | {fps:.1f} | {stage_ms:.2f} | {fps / cli_fps:.3f} |")


if __name__ == "__main__":
    main()
