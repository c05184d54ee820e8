"""Finds moving vehicles in a video and writes them as MOTChallenge CSV.

    python3 detect_video.py video.mp4 detections.csv
"""
import sys

import cv2

import aerostack

video, out = sys.argv[1], sys.argv[2]
capture = cv2.VideoCapture(video)
if not capture.isOpened():
    sys.exit(f"error: {video}: cannot open")
pipeline = aerostack.Pipeline(method="detector", gsd=0.3, fps=capture.get(cv2.CAP_PROP_FPS) or 25)
with open(out, "w") as csv:
    frame_index = 0
    while True:
        ok, frame = capture.read()  # BGR numpy array
        if not ok:
            break
        for d in pipeline.process(frame):
            x, y, w, h = d.box
            csv.write(f"{frame_index},{d.track_id},{x:.2f},{y:.2f},{w:.2f},{h:.2f},{d.score:.4f},-1,-1,-1\n")
        frame_index += 1
print(f"{frame_index} frames; ms per stage: {pipeline.stage_times}")
