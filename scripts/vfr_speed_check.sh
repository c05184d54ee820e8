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
# vehicles with one long track in each run the difference of their errors.
# The same is done with the detector replaced by the ground truth's boxes
# ("oracle": the moving vehicles' boxes at each run's frames, tracked by
# `aerostack track` with the run's own estimated homographies and frame
# times), which isolates the time base and the tracker's speed from the
# detector's errors. OUTDIR/summary.json holds the same. About 25 s per clip
# on 2 cores.
#
# Environment: AEROSTACK (binary, default build/bin/aerostack), CLIPS
# (default "calm:1 calm:2 calm:3 urban:1"), FRAMES (200), SIZE (960x540), GT_STEP_S
# (0.5), MIN_TRACK_S (2), ARGS (options for every detect and track run, e.g.
# "--set tracking.accel_sigma_mps2=3").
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
read -r -a extra <<< "${ARGS:-}"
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
  "$aerostack" detect "$dir/sim" --gsd $gsd --fps $fps --method detector "${extra[@]}" \
    --json "$dir/full.jsonl" --tracks "$dir/full_tracks.csv" \
    --write-homographies "$dir/full_h.txt" > "$dir/full_detect.txt" 2>&1
  "$aerostack" detect "$dir/vfr.mkv" --gsd $gsd --fps $fps --method detector "${extra[@]}" \
    --json "$dir/vfr.jsonl" --tracks "$dir/vfr_tracks.csv" \
    --write-homographies "$dir/vfr_h.txt" > "$dir/vfr_detect.txt" 2>&1
  grep -i "irregular\|gap" "$dir/vfr_detect.txt" >&2 || true
  common=(--gt "$dir/sim/gt_moving.txt" --homographies "$dir/sim/homographies.txt"
    --gsd "$gsd" --fps "$fps" --min-track-s "$min_track_s" --gt-step-s "$gt_step_s"
    --gt-min-visibility 1)
  "$aerostack" eval "${common[@]}" --det "$dir/full.jsonl" --tracks "$dir/full_tracks.csv" \
    --json "$dir/full_eval.json" > "$dir/full_eval.txt"
  "$aerostack" eval "${common[@]}" --det "$dir/vfr.jsonl" --tracks "$dir/vfr_tracks.csv" \
    --frames-by-time --json "$dir/vfr_eval.json" > "$dir/vfr_eval.txt"
  for run in full vfr; do
    # Ground-truth boxes at the run's frames and times, tracked, then the
    # tracked boxes back into JSON Lines (eval --frames-by-time needs t_s).
    python3 - "$dir/sim/gt_moving.txt" "$dir/$run.jsonl" $fps "$dir/oracle_$run.jsonl" << 'PY'
import json, sys
gt_path, run_path, fps, out_path = sys.argv[1], sys.argv[2], float(sys.argv[3]), sys.argv[4]
boxes = {}
for l in open(gt_path):
    f, _, x, y, w, h, consider = l.strip().split(",")[:7]
    if int(consider) == 1:
        boxes.setdefault(int(f), []).append({"x": float(x), "y": float(y), "w": float(w),
                                             "h": float(h), "score": 1.0, "method": "oracle",
                                             "source": "roi"})
with open(out_path, "w") as o:
    for l in open(run_path):
        r = json.loads(l)
        o.write(json.dumps({"frame": r["frame"], "t_s": r["t_s"],
                            "detections": boxes.get(round(r["t_s"] * fps), [])}) + "\n")
PY
    "$aerostack" track --det "$dir/oracle_$run.jsonl" --homographies "$dir/${run}_h.txt" \
      --gsd $gsd --fps $fps --image-size "$size" "${extra[@]}" --out "$dir/oracle_${run}_tracked.csv" \
      --tracks "$dir/oracle_${run}_tracks.csv" > /dev/null
    python3 - "$dir/oracle_${run}_tracked.csv" "$dir/oracle_$run.jsonl" \
      "$dir/oracle_${run}_ids.jsonl" << 'PY'
import json, sys
csv_path, jsonl_path, out_path = sys.argv[1:4]
rows = {}
for l in open(csv_path):
    p = l.strip().split(",")
    rows.setdefault(int(p[0]), []).append({"id": int(p[1]), "x": float(p[2]), "y": float(p[3]),
                                           "w": float(p[4]), "h": float(p[5]),
                                           "score": float(p[6]), "method": "oracle",
                                           "source": "roi"})
with open(out_path, "w") as o:
    for l in open(jsonl_path):
        r = json.loads(l)
        o.write(json.dumps({"frame": r["frame"], "t_s": r["t_s"],
                            "detections": rows.get(r["frame"], [])}) + "\n")
PY
    by_time=()
    [[ $run == vfr ]] && by_time=(--frames-by-time)
    "$aerostack" eval "${common[@]}" --det "$dir/oracle_${run}_ids.jsonl" \
      --tracks "$dir/oracle_${run}_tracks.csv" "${by_time[@]}" \
      --json "$dir/oracle_${run}_eval.json" > "$dir/oracle_${run}_eval.txt"
  done
done

python3 - "$out" "$fps" "${names[@]}" << 'EOF'
import json, math, sys

out, fps, names = sys.argv[1], float(sys.argv[2]), sys.argv[3:]
summary = {"clips": {}, "pooled": {}}
runs = ("full", "vfr", "oracle_full", "oracle_vfr")
pooled = {run: [] for run in runs + ("paired", "oracle_paired")}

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
    return (f"{label:<17} {s['tracks']:3d} tracks  bias {100 * s['mean_relative']:+5.1f} %  "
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
    for run in runs:
        ts = json.load(open(f"{out}/{name}/{run}_eval.json"))["track_speed"]
        errors = []
        for r in sorted(ts["rows"], key=lambda r: (r["gt_id"], r["track_id"])):
            errors.append(r["relative_error"])
            print(f"  {run:<11} {r['track_id']:3d} ({r['gt_id']:3d})  {r['duration_s']:9.2f}  "
                  f"{r['speed_kmh']:10.2f}  {r['gt_speed_kmh']:7.2f}  "
                  f"{100 * r['relative_error']:+6.1f} %")
        clip[run] = stats(errors)
        clip[run]["rows"] = ts["rows"]
        pooled[run] += errors
    for run in runs:
        print("  " + line(run, clip[run]))
    # Vehicles with one long track in each run: the VFR run's error minus the
    # full-rate run's, free of what the two runs share.
    for prefix, label in (("", "paired"), ("oracle_", "oracle_paired")):
        by_gt = {run: {} for run in ("full", "vfr")}
        for run in by_gt:
            for r in clip[prefix + run]["rows"]:
                by_gt[run].setdefault(r["gt_id"], []).append(r["relative_error"])
        diffs = [v[0] - by_gt["full"][g][0] for g, v in by_gt["vfr"].items()
                 if len(v) == 1 and len(by_gt["full"].get(g, [])) == 1]
        clip[label] = stats(diffs)
        pooled[label] += diffs
        print("  " + line(prefix + "vfr - full", clip[label]) + "  (same vehicles)")
    summary["clips"][name] = clip
print("all clips:")
labels = {"paired": "vfr - full", "oracle_paired": "oracle_vfr - full"}
for run in runs + ("paired", "oracle_paired"):
    summary["pooled"][run] = stats(pooled[run])
    print("  " + line(labels.get(run, run), summary["pooled"][run]))
with open(f"{out}/summary.json", "w") as f:
    json.dump(summary, f, indent=1)
EOF
