#!/usr/bin/env bash
# Tracking figures: simulator urban and overtake (1280x720, 400 frames, seeds
# 1-3) and the UAVDT clips M0703 and M1303 (--gsd 0.06 --fps 30), detector
# with median stacking. Each clip is detected once (JSON Lines + estimated
# homographies, with the aerostack tracker online), then tracked again by
# `aerostack track` with both trackers, so they see identical detections,
# and scored by `aerostack eval` (tracking metrics; on the simulator also the
# track speeds against the ground truth's, through the true homographies).
#   scripts/tracking_acceptance.sh [OUT_DIR]      (default /tmp/tracking_acceptance)
# Set STAGE=track to reuse the detections in OUT_DIR, SEEDS to choose the
# simulator seeds ("1 2 3"), REAL=0 to skip the UAVDT clips, and TRACK_ARGS
# to pass options to `aerostack track` (e.g. "--set tracking.max_coast_s=1").
# Prints one line per clip and tracker; the per-clip eval output is in
# OUT_DIR/<clip>/.
set -euo pipefail
cd "$(dirname "$0")/.."
B=${AEROSTACK:-build/bin/aerostack}
OUT=${1:-/tmp/tracking_acceptance}
DATA=${AEROSTACK_SHARED:-../shared}/data/uavdt
STAGE=${STAGE:-all}
FRAMES=${FRAMES:-400}
SEEDS=${SEEDS:-1 2 3}
REAL=${REAL:-1}
read -r -a TRACK_EXTRA <<< "${TRACK_ARGS:-}"
mkdir -p "$OUT"

detect() {  # clip_dir input [flags...]
  local d=$1 input=$2
  shift 2
  "$B" detect "$input" --method detector --stacking median --no-progress \
    --json "$d/det.jsonl" --out "$d/online.csv" --tracks "$d/online_tracks.csv" \
    --write-homographies "$d/est_h.txt" "$@" > "$d/detect.txt" 2>&1
}

score() {  # clip_dir gt true_h gsd fps image_size
  local d=$1 gt=$2 true_h=$3 gsd=$4 fps=$5 size=$6
  for t in aerostack sort; do
    "$B" track --det "$d/det.jsonl" --homographies "$d/est_h.txt" --tracker "$t" \
      --gsd "$gsd" --fps "$fps" --image-size "$size" --tracks-only --out "$d/$t.csv" --tracks "$d/${t}_tracks.csv" "${TRACK_EXTRA[@]}" \
      > "$d/track_$t.txt"
    local speed=()
    [ -n "$true_h" ] && speed=(--tracks "$d/${t}_tracks.csv" --homographies "$true_h" --gsd "$gsd" --fps "$fps")
    "$B" eval --gt "$gt" --det "$d/$t.csv" --tracking --json "$d/eval_$t.json" "${speed[@]}" \
      > "$d/eval_$t.txt" 2>&1
    python3 - "$d" "$t" <<'PY'
import json, sys
d, t = sys.argv[1], sys.argv[2]
j = json.load(open(f"{d}/eval_{t}.json"))
k = j["tracking"]
s = j.get("track_speed")
speed = f"  speed MAE {s['mae_kmh']:.2f} km/h over {s['tracks']} tracks >= {s['min_duration_s']:g} s" if s else ""
print(f"{d.split('/')[-1]:<12} {t:<9} IDF1 {k['idf1']:.4f}  HOTA {k['hota']:.4f}  DetA {k['deta']:.4f}  "
      f"AssA {k['assa']:.4f}  MOTA {k['mota']:.4f}  IDSW {k['id_switches']} "
      f"({k['id_switches_per_100_gt_tracks']:.1f}/100 gt tracks, {k['gt_tracks']} gt)  "
      f"f-score {j['f_score']:.4f}{speed}")
PY
  done
}

for preset in urban overtake; do
  for seed in $SEEDS; do
    d="$OUT/$preset-$seed"
    mkdir -p "$d"
    if [ "$STAGE" = all ]; then
      "$B" simulate --preset "$preset" --frames "$FRAMES" --seed "$seed" --size 1280x720 \
        --out "$d/sim" --no-progress > "$d/simulate.txt"
      detect "$d" "$d/sim/frames"
    fi
    score "$d" "$d/sim/gt_moving.txt" "$d/sim/homographies.txt" 0.3 25 1280x720
  done
done
[ "$REAL" = 1 ] || exit 0
for clip in M0703 M1303; do
  [ -f "$DATA/$clip/video.mp4" ] || { echo "$clip: $DATA/$clip/video.mp4 missing, skipped"; continue; }
  d="$OUT/$clip"
  mkdir -p "$d"
  [ "$STAGE" = all ] && detect "$d" "$DATA/$clip/video.mp4" --gsd 0.06 --fps 30
  size=$(ffprobe -v error -select_streams v:0 -show_entries stream=width,height -of csv=s=x:p=0 \
    "$DATA/$clip/video.mp4")
  score "$d" "$DATA/$clip/gt_moving.txt" "" 0.06 30 "$size"
done
