#!/usr/bin/env python3
"""Per-landmark detector figures from a detections file written with `landmarks detect --all`.

Uses the functions of landmarks_accuracy.py (same definitions). Prints, per landmark:
  recall / precision of the detections accepted at the model's thresholds (model.json),
  best-box recall (the frame's best box, accepted or not, at IoU >= 0.5: the ceiling that any
  threshold can reach), recall by truth box height, by relative aspect (truth box w/h over the
  median w/h of the training labels: below 1 = an oblique view) and by truth box width.

  bench/landmarks_breakdown.py --detections det.csv --detector DETECTOR --recording TEST \
      --labels labels.csv [--json out.json]
"""
import argparse
import json
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from landmarks_accuracy import detection_figures, iou, read_rows, read_truth  # noqa: E402

ASPECT_BINS = ((0, 0.33), (0.33, 0.5), (0.5, 0.7), (0.7, 1e9))


def aspect_figures(dets, truth, landmark, width, frontal):
    out = {}
    for (kind, lm, frame), (box, visible) in truth.items():
        if kind != "landmark" or lm != landmark or not visible:
            continue
        rel = box[2] / box[3] / frontal
        for lo, hi in ASPECT_BINS:
            if lo <= rel < hi:
                key = ("%g-%g" % (lo, hi)) if hi < 1e9 else (">=%g" % lo)
                b = out.setdefault(key, [0, 0])
                b[0] += 1
                b[1] += (landmark, frame) in dets and iou(dets[(landmark, frame)][0], box, width) >= 0.5
    return {k: {"visible": v[0], "recall": v[1] / v[0] if v[0] else 0.0} for k, v in out.items()}


WIDTH_BINS = ((0, 4), (4, 10), (10, 1e9))


def width_figures(dets, truth, landmark, width):
    """Recall by the truth box's width in px (under 4 px: a sliver, seen edge-on or far away)."""
    out = {}
    for (kind, lm, frame), (box, visible) in truth.items():
        if kind != "landmark" or lm != landmark or not visible:
            continue
        for lo, hi in WIDTH_BINS:
            if lo <= box[2] < hi:
                key = ("%g-%g px" % (lo, hi)) if hi < 1e9 else (">=%g px" % lo)
                b = out.setdefault(key, [0, 0])
                b[0] += 1
                b[1] += (landmark, frame) in dets and iou(dets[(landmark, frame)][0], box, width) >= 0.5
    return {k: {"visible": v[0], "recall": v[1] / v[0] if v[0] else 0.0} for k, v in out.items()}


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--detections", required=True, help="detections.csv written with --all")
    p.add_argument("--detector", required=True, help="detector folder (thresholds from model.json)")
    p.add_argument("--recording", required=True, help="test recording with truth.csv")
    p.add_argument("--labels", required=True, help="training labels.csv (frontal aspect per landmark)")
    p.add_argument("--json", help="also write the figures here")
    a = p.parse_args()
    model = json.load(open(os.path.join(a.detector, "model.json")))
    width = model["camera"]["width"] if model["camera"]["model"] == "panorama" else 1e12
    thresholds = {m["id"]: m["threshold"] for m in model["landmarks"]}
    truth = read_truth(a.recording)
    best = read_rows(a.detections, "landmark")
    accepted = {k: v for k, v in best.items() if float(v[1]["score"]) >= thresholds.get(k[0], 1e30)}
    labels = read_rows(a.labels, "landmark")
    result = {}
    for lm in sorted(thresholds):
        frontal = statistics.median(b[2] / b[3] for (l, _), (b, _) in labels.items() if l == lm)
        f = detection_figures(accepted, truth, lm, width)
        f["best_box_recall"] = detection_figures(best, truth, lm, width)["recall"]
        f["recall_by_relative_aspect"] = aspect_figures(accepted, truth, lm, width, frontal)
        f["recall_by_truth_width"] = width_figures(accepted, truth, lm, width)
        result[lm] = f
        print("landmark %d: recall %.1f %% of %d counted views (%.1f %% of %d visible), precision %.1f %% "
              "(%d accepted), best box %.1f %%"
              % (lm, 100 * f["recall"], f["counted_frames"], 100 * f["recall_visible"], f["visible_frames"],
                 100 * f["precision"], f["detections"], 100 * f["best_box_recall"]))
        print("  by height: " + "; ".join("%s %.0f %% of %d" % (k, 100 * v["recall"], v["visible"])
                                           for k, v in sorted(f["recall_by_truth_height"].items())))
        print("  by relative aspect: " + "; ".join("%s %.0f %% of %d" % (k, 100 * v["recall"], v["visible"])
                                                    for k, v in sorted(f["recall_by_relative_aspect"].items())))
        print("  by width: " + "; ".join("%s %.1f %% of %d" % (k, 100 * v["recall"], v["visible"])
                                          for k, v in sorted(f["recall_by_truth_width"].items(),
                                                             key=lambda kv: float(kv[0].lstrip(">=").split("-")[0].split()[0]))))
    if a.json:
        with open(a.json, "w") as out:
            json.dump(result, out, indent=1)


if __name__ == "__main__":
    main()
