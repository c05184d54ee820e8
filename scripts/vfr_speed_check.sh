#!/usr/bin/env bash
# Track speeds from timestamps on a variable-frame-rate clip, against the
# simulator's ground truth.
#
#   scripts/vfr_speed_check.sh OUTDIR
#
# For each simulated clip (CLIPS, "preset:seed" words): every third frame
# (2, 5, 8, ...) is dropped and the others are written to OUTDIR/NAME/vfr.mkv
# with their original times (libx264 crf 12, no B-frames, pts = the frame's
# time, so the gaps are 80 ms and the rest 40 ms). `aerostack detect --method
# detector --tracks` runs on the full-rate frames and on the VFR clip; `eval
# --tracks` scores both runs' tracks of at least MIN_TRACK_S against the
# ground truth (the VFR run with --frames-by-time: its frames are the
# decoder's 0..N-1, scored as the ground-truth frame at their t_s). The
# ground truth's speed of a track is its vehicle's path over the track's time
# span, in steps of at least GT_STEP_S, through fully visible boxes only
# (evaluation/track_speed.h): image pixels times the GSD given to detect, as
# the tracker measures (the scene's slow zoom puts the simulator's metric
# speeds a few per cent off both). Prints each track's relative error and per
# run the mean and median signed error (bias) and absolute error, and for the
# vehicles with one long track in each run the difference of their errors;
# OUTDIR/summary.json holds the same. About 20 s per clip on 2 cores.
#
# Environment: AEROSTACK (binary, default build/bin/aerostack), CLIPS
# (default "calm:1 calm:2 calm:3 urban:1"), FRAMES (200), SIZE (960x540), GT_STEP_S
# (0.5), MIN_TRACK_S (2).
set -euo pipefail

if [[ $# -ne 1 ]]; then
  echo "usage: $0 OUTDIR" >&2
  exit 2
fi
out=$1
root=$(cd "$(dirname "$0")/.." && pwd)
aerostack=${AEROSTACK:-$root/build/bin/aerostack}
clips=${CLIPS:-calm:1 calm:2 calm:3 urban:1}
frames=${FRAMES:-200}
size=${SIZE:-960x540}
gt_step_s=${GT_STEP_S:-0.5}
min_track_s=${MIN_TRACK_S:-2}
fps=25
gsd=0.3

[[ -x $aerostack ]] || { echo "error: $aerostack not found (build first: scripts/setup.sh)" >&2; exit 1; }
command -v ffmpeg > /dev/null || { echo "error: ffmpeg not found (apt-get install ffmpeg)" >&2; exit 1; }
command -v python3 > /dev/null || { echo "error: python3 not found" >&2; exit 1; }
mkdir -p "$out"

names=()
for clip in $clips; do
  preset=${clip%%:*}
  seed=${clip##*:}
  name=$preset-$seed
  dir=$out/$name
  names+=("$name")
  rm -rf "$dir"
  mkdir -p "$dir/kept"
  echo "== $name: simulate $frames frames $size" >&2
  "$aerostack" simulate --preset "$preset" --frames "$frames" --seed "$seed" --size "$size" \
    --out "$dir/sim" > /dev/null
  k=0
  for ((f = 0; f < frames; ++f)); do
    ((f % 3 == 2)) && continue
    ln "$dir/sim/frames/$(printf %06d $f).png" "$dir/kept/$(printf %06d $k).png"
    k=$((k + 1))
  done
  # Kept frame k is original frame floor(3k/2), shown at that frame's time.
  ffmpeg -v error -y -framerate $fps -i "$dir/kept/%06d.png" \
    -vf "setpts=floor(3*N/2)/($fps*TB)" -fps_mode passthrough \
    -c:v libx264 -crf 12 -bf 0 -pix_fmt yuv420p "$dir/vfr.mkv"
  echo "== $name: detect on the $frames frames and on the $k frames of vfr.mkv" >&2
  "$aerostack" detect "$dir/sim" --gsd $gsd --fps $fps --method detector \
    --json "$dir/full.jsonl" --tracks "$dir/full_tracks.csv" > "$dir/full_detect.txt" 2>&1
  "$aerostack" detect "$dir/vfr.mkv" --gsd $gsd --fps $fps --method detector \
    --json "$dir/vfr.jsonl" --tracks "$dir/vfr_tracks.csv" > "$dir/vfr_detect.txt" 2>&1
  grep -i "irregular\|gap" "$dir/vfr_detect.txt" >&2 || true
  common=(--gt "$dir/sim/gt_moving.txt" --homographies "$dir/sim/homographies.txt"
    --gsd "$gsd" --fps "$fps" --min-track-s "$min_track_s" --gt-step-s "$gt_step_s"
    --gt-min-visibility 1)
  "$aerostack" eval "${common[@]}" --det "$dir/full.jsonl" --tracks "$dir/full_tracks.csv" \
    --json "$dir/full_eval.json" > "$dir/full_eval.txt"
  "$aerostack" eval "${common[@]}" --det "$dir/vfr.jsonl" --tracks "$dir/vfr_tracks.csv" \
    --frames-by-time --json "$dir/vfr_eval.json" > "$dir/vfr_eval.txt"
done

python3 - "$out" "$fps" "${names[@]}" << 'EOF'
import json, math, sys

out, fps, names = sys.argv[1], float(sys.argv[2]), sys.argv[3:]
summary = {"clips": {}, "pooled": {}}
pooled = {"full": [], "vfr": [], "paired": []}

def median(v):
    v = sorted(v)
    n = len(v)
    return 0.0 if n == 0 else (v[n // 2] if n % 2 else (v[n // 2 - 1] + v[n // 2]) / 2)

def stats(errors):
    n = len(errors)
    return {"tracks": n,
            "median_relative": median(errors),
            "median_abs_relative": median([abs(e) for e in errors]),
            "mean_relative": sum(errors) / n if n else 0.0,
            "mean_abs_relative": sum(abs(e) for e in errors) / n if n else 0.0,
            "max_abs_relative": max((abs(e) for e in errors), default=0.0)}

def line(label, s):
    return (f"{label:<12} {s['tracks']:3d} tracks  bias {100 * s['mean_relative']:+5.1f} %  "
            f"mean |err| {100 * s['mean_abs_relative']:4.1f} %  max |err| "
            f"{100 * s['max_abs_relative']:4.1f} %  median {100 * s['median_relative']:+5.1f} %  "
            f"median |err| {100 * s['median_abs_relative']:4.1f} %")

for name in names:
    # The VFR run's frames must sit at the original frames' times.
    for k, l in enumerate(open(f"{out}/{name}/vfr.jsonl")):
        t = json.loads(l)["t_s"]
        if abs(t * fps - 3 * k // 2) > 0.01:
            sys.exit(f"error: {name}/vfr.jsonl frame {k}: t_s {t}, expected {(3 * k // 2) / fps}")
    clip = {}
    print(f"{name}: track (gt vehicle)  duration s  speed km/h  gt km/h  relative error")
    for run in ("full", "vfr"):
        ts = json.load(open(f"{out}/{name}/{run}_eval.json"))["track_speed"]
        errors = []
        for r in sorted(ts["rows"], key=lambda r: (r["gt_id"], r["track_id"])):
            errors.append(r["relative_error"])
            print(f"  {run:<4} {r['track_id']:3d} ({r['gt_id']:3d})  {r['duration_s']:9.2f}  "
                  f"{r['speed_kmh']:10.2f}  {r['gt_speed_kmh']:7.2f}  "
                  f"{100 * r['relative_error']:+6.1f} %")
        clip[run] = stats(errors)
        clip[run]["rows"] = ts["rows"]
        pooled[run] += errors
    for run in ("full", "vfr"):
        print("  " + line(run, clip[run]))
    # Vehicles with one long track in each run: the VFR run's error minus the
    # full-rate run's, free of what the two runs share.
    by_gt = {run: {} for run in ("full", "vfr")}
    for run in by_gt:
        for r in clip[run]["rows"]:
            by_gt[run].setdefault(r["gt_id"], []).append(r["relative_error"])
    diffs = [v[0] - by_gt["full"][g][0] for g, v in by_gt["vfr"].items()
             if len(v) == 1 and len(by_gt["full"].get(g, [])) == 1]
    clip["paired_vfr_minus_full"] = stats(diffs)
    pooled["paired"] += diffs
    print("  " + line("vfr - full", clip["paired_vfr_minus_full"]) + "  (same vehicles)")
    summary["clips"][name] = clip
print("all clips:")
for run in ("full", "vfr", "paired"):
    summary["pooled"][run] = stats(pooled[run])
    print("  " + line("vfr - full" if run == "paired" else run, summary["pooled"][run]))
with open(f"{out}/summary.json", "w") as f:
    json.dump(summary, f, indent=1)
EOF
