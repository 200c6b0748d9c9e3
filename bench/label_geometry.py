#!/usr/bin/env python3
"""How well labels.csv matches the simulator's truth boxes, per landmark: labels, agreement at
IoU >= 0.5, mean IoU, and the median log ratios (natural log) of truth to label width and
height (0 = no size bias; -0.1 = labels 10 % too large).

  bench/label_geometry.py --recording MAPPING --labels labels.csv
"""
import argparse
import json
import math
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from landmarks_accuracy import iou, read_rows, read_truth  # noqa: E402


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--recording", required=True, help="the recording the labels belong to (with truth.csv)")
    p.add_argument("--labels", required=True, help="labels.csv")
    a = p.parse_args()
    info = json.load(open(os.path.join(a.recording, "recording.json")))
    width = info["camera"]["width"] if info["camera"]["model"] == "panorama" else 1e12
    truth = read_truth(a.recording)
    labels = read_rows(a.labels, "landmark")
    for lm in sorted({k[0] for k in labels}):
        rows = []
        for (l, frame), (box, _) in labels.items():
            t = truth.get(("landmark", l, frame))
            if l != lm or t is None or t[0][2] <= 0 or t[0][3] <= 0:
                continue
            rows.append((iou(box, t[0], width), math.log(t[0][2] / box[2]), math.log(t[0][3] / box[3])))
        if not rows:
            print("landmark %d: no label with a truth box" % lm)
            continue
        print("landmark %d: %d labels, agreement %.1f %%, mean IoU %.3f, median log(truth/label) width %.3f height %.3f"
              % (lm, len(rows), 100.0 * sum(r[0] >= 0.5 for r in rows) / len(rows), statistics.mean(r[0] for r in rows),
                 statistics.median(r[1] for r in rows), statistics.median(r[2] for r in rows)))


if __name__ == "__main__":
    main()
