#!/usr/bin/env python3
"""Accuracy experiment of the anchors and landmarks layers (issue 4 "Done when").

Runs, with the slowmark CLI:
  1. simulate (when missing) a mapping recording (sim18, random trajectory, anchors on) and two
     test recordings without anchors (sim18 grid: the mapping condition and a second one);
  2. slowmark anchors with and without tracker gap filling;
  3. slowmark landmarks define, mode (a): for each landmark i (next to tag i) boxes drawn in
     --define-boxes frames (default 5) -- the simulator's truth box in the frame where tag i's
     detection is largest, in each of that many consecutive slices of the recording (what a
     user drawing a box in a few clear frames would do; 1 = the paper's single box, drawn where
     the tag is detected largest);
  4. slowmark landmarks label with both anchor files without odometry fill (detector_only,
     tracker), and with the tracker's anchors and odometry fill (fill, the default); compares
     every label with truth.csv;
  5. slowmark landmarks train on the mapping recording with the fill labels (the anchors' boards hidden, placed
     from anchors.csv and the labels), detect on the test recordings, compares
     the accepted detections with truth.csv (recall and precision at IoU 0.5, per landmark);
  6. the detection time per frame on one thread, pinned to one core (taskset) where the machine has it;
and writes docs/results/landmarks.md and docs/results/landmarks.json.

Definitions (docs/landmarks.md):
  visible frames  truth.csv rows of the landmark with visible = 1
  label agreement labels of visible frames with IoU >= 0.5 against the truth box / labels of visible frames
  label coverage  visible frames with a label / visible frames
  counted views   visible frames whose truth box is at least 8 px wide and 8 px high at 1440 px
                  panorama width (scaled in proportion for other widths; the owner's ruling in
                  issue 28): smaller ones are slivers seen edge-on or very far away
  recall          counted views with an accepted detection at IoU >= 0.5 / counted views (the
                  target's definition); the views below 8 px are reported in a column of
                  their own, and the recall over every visible frame beside it
  precision       accepted detections at IoU >= 0.5 against the frame's truth box / accepted detections
"""
import argparse
import csv
import datetime
import json
import os
import platform
import shutil
import subprocess
import sys
import time

from bench_common import replacing


REUSE = False


def run(cmd, log, output=None):
    """Runs a slowmark command; with --reuse, skips it when `output` exists (still logged)."""
    cmd = replacing(cmd)
    print("+", " ".join(cmd), flush=True)
    log.append(" ".join(cmd))
    if REUSE and output and os.path.exists(output):
        print("  (reused existing %s)" % output, flush=True)
        return None
    t0 = time.time()
    subprocess.run(cmd, check=True)
    return time.time() - t0


def iou(a, b, width):
    """IoU of boxes (x, y, w, h) on a panorama of `width` px (x modulo width)."""
    def inter_1d(a0, a1, b0, b1):
        return max(0.0, min(a1, b1) - max(a0, b0))
    ix = 0.0
    ax = a[0] % width
    bx = b[0] % width
    for shift in (-width, 0.0, width):
        ix += inter_1d(ax, ax + min(a[2], width), bx + shift, bx + shift + min(b[2], width))
    iy = inter_1d(a[1], a[1] + a[3], b[1], b[1] + b[3])
    inter = ix * iy
    union = a[2] * a[3] + b[2] * b[3] - inter
    return inter / union if union > 0 else 0.0


def read_truth(rec):
    truth = {}
    with open(os.path.join(rec, "truth.csv")) as f:
        for r in csv.DictReader(f):
            box = tuple(float(r[k]) for k in ("x", "y", "w", "h"))
            truth[(r["kind"], int(r["id"]), int(r["frame"]))] = (box, r["visible"] == "1")
    return truth


def read_rows(path, key):
    out = {}
    with open(path) as f:
        for r in csv.DictReader(f):
            out[(int(r[key]), int(r["frame"]))] = (tuple(float(r[k]) for k in ("x", "y", "w", "h")), r)
    return out


def label_figures(labels, truth, landmark, width, source=None):
    """Label figures of one landmark; with `source`, only its labels of that source."""
    if source is not None:
        labels = {k: v for k, v in labels.items() if v[1]["source"] == source}
    visible = [k[2] for k, v in truth.items() if k[0] == "landmark" and k[1] == landmark and v[1]]
    labelled = [f for f in visible if (landmark, f) in labels]
    agree = [f for f in labelled if iou(labels[(landmark, f)][0], truth[("landmark", landmark, f)][0], width) >= 0.5]
    all_labels = [k[1] for k in labels if k[0] == landmark]
    return {"visible_frames": len(visible), "labels": len(all_labels), "labels_in_visible_frames": len(labelled),
            "agreeing": len(agree),
            "agreement": len(agree) / len(labelled) if labelled else 0.0,
            "coverage": len(labelled) / len(visible) if visible else 0.0,
            "agreeing_over_visible": len(agree) / len(visible) if visible else 0.0}


COUNTED_MIN_PX = 8.0  # at 1440 px panorama width (issue 28, ruling 1)


def counted_view(box, width):
    """True when a truth box (x, y, w, h in px) of an image `width` px wide is a counted view:
    at least 8 px wide and 8 px high at 1440 px, in proportion for other widths."""
    floor = COUNTED_MIN_PX * width / 1440.0
    return box[2] >= floor and box[3] >= floor


def detection_figures(dets, truth, landmark, width, bins=(0, 16, 24, 32, 48, 1e9)):
    visible = [k[2] for k, v in truth.items() if k[0] == "landmark" and k[1] == landmark and v[1]]
    found = 0
    counted = [0, 0]  # counted views, of them found
    per_bin = {}
    for f in visible:
        tbox = truth[("landmark", landmark, f)][0]
        ok = (landmark, f) in dets and iou(dets[(landmark, f)][0], tbox, width) >= 0.5
        found += ok
        if counted_view(tbox, width):
            counted[0] += 1
            counted[1] += ok
        h = tbox[3]
        for lo, hi in zip(bins[:-1], bins[1:]):
            if lo <= h < hi:
                b = per_bin.setdefault("%g-%g px" % (lo, hi) if hi < 1e9 else ">=%g px" % lo, [0, 0])
                b[0] += 1
                b[1] += ok
    accepted = [k for k in dets if k[0] == landmark]
    correct = 0
    for k in accepted:
        t = truth.get(("landmark", landmark, k[1]))
        correct += t is not None and iou(dets[k][0], t[0], width) >= 0.5
    small = len(visible) - counted[0]
    return {"visible_frames": len(visible), "detections": len(accepted), "correct": correct,
            "counted_min_px": COUNTED_MIN_PX * width / 1440.0,
            "counted_frames": counted[0],
            "recall": counted[1] / counted[0] if counted[0] else 0.0,
            "uncounted_frames": small,
            "recall_uncounted": (found - counted[1]) / small if small else 0.0,
            "recall_visible": found / len(visible) if visible else 0.0,
            "precision": correct / len(accepted) if accepted else 0.0,
            "recall_by_truth_height": {k: {"visible": v[0], "recall": v[1] / v[0] if v[0] else 0.0}
                                       for k, v in per_bin.items()}}


def drawing_frames(anchors, truth, landmark, boxes, height):
    """The frames where a user draws the landmark's box: the recording's frames where the tag is
    detected while the landmark is in full view (visible, its box inside the image's `height`
    rows: a user does not draw a box the image cuts), cut into `boxes` consecutive slices, and in
    each the frame of the largest detection (one box: the largest over the whole recording)."""
    def in_view(f):  # visible and not cut by the image's top or bottom edge
        box, visible = truth.get(("landmark", landmark, f), ((0, 0, 0, 0), False))
        return visible and box[1] >= 1 and box[1] + box[3] <= height - 1
    frames = sorted(f for (aid, f), (box, row) in anchors.items()
                    if aid == landmark and row["source"] == "detector" and in_view(f))
    area = {f: anchors[(landmark, f)][0][2] * anchors[(landmark, f)][0][3] for f in frames}
    picks = []
    for k in range(boxes):
        part = frames[k * len(frames) // boxes:(k + 1) * len(frames) // boxes]
        if part:
            picks.append(max(part, key=lambda f: area[f]))
    return picks


def define_command(sm, mapping, anchors_csv, anchors, truth, landmark, boxes, out):
    """The `slowmark landmarks define` command, mode (a), with the truth boxes in the drawing
    frames, and {"frames": [...], "boxes": [...]}; (None, None) when the tag is never detected
    next to the visible landmark."""
    height = json.load(open(os.path.join(mapping, "recording.json")))["camera"]["height"]
    picks = drawing_frames(anchors, truth, landmark, boxes, height)
    if not picks:
        return None, None
    cmd = [sm, "-q", "landmarks", "define", "--recording", mapping, "--anchors", anchors_csv, "--anchor", str(landmark),
           "--id", str(landmark), "--out", out, "--append"]
    drawn = []
    for f in picks:
        tb = truth[("landmark", landmark, f)][0]
        drawn.append(tb)
        cmd += ["--frame", str(f), "--box", ",".join("%.2f" % v for v in tb)]
    return cmd, {"frames": picks, "boxes": drawn}


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--slowmark", default="build/bin/slowmark")
    p.add_argument("--work", default="/tmp/slowmark_landmarks_bench", help="folder for recordings and outputs")
    p.add_argument("--map-frames", type=int, default=1200)
    p.add_argument("--samples", type=int, default=1)
    p.add_argument("--condition", default="sunny")
    p.add_argument("--other-condition", default="overcast")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--timing-frames", type=int, default=100)
    p.add_argument("--define-boxes", type=int, default=5,
                   help="boxes drawn per landmark (one per slice of the recording; 1: the paper's single box)")
    p.add_argument("--out", default="docs/results")
    p.add_argument("--reuse", action="store_true", help="skip steps whose output exists (anchors, detector, detections)")
    a = p.parse_args()
    global REUSE
    REUSE = a.reuse
    sm = a.slowmark
    w = a.work
    os.makedirs(w, exist_ok=True)
    log = []
    recs = {
        "map": ["--trajectory", "random", "--frames", str(a.map_frames), "--anchors", "on", "--condition", a.condition,
                "--seed", "11"],
        "test": ["--trajectory", "grid", "--anchors", "off", "--condition", a.condition, "--seed", "12"],
        "test_other": ["--trajectory", "grid", "--anchors", "off", "--condition", a.other_condition, "--seed", "13"],
    }
    paths = {k: os.path.join(w, k + "_" + (a.condition if k != "test_other" else a.other_condition)) for k in recs}
    for k, opts in recs.items():
        if not os.path.exists(os.path.join(paths[k], "frames.csv")):
            run([sm, "-q", "simulate", "--scene", "sim18", "--samples", str(a.samples), "--out", paths[k]] + opts, log)
    m = paths["map"]
    th = ["--threads", str(a.threads)]
    run([sm, "-q", "anchors", "--recording", m, "--out", os.path.join(w, "anchors.csv")] + th, log,
        os.path.join(w, "anchors.csv"))
    run([sm, "-q", "anchors", "--no-track", "--recording", m, "--out", os.path.join(w, "anchors_detector.csv")] + th, log,
        os.path.join(w, "anchors_detector.csv"))
    truth = read_truth(m)
    width = json.load(open(os.path.join(m, "recording.json")))["camera"]["width"]
    anchors = read_rows(os.path.join(w, "anchors.csv"), "id")
    lm_json = os.path.join(w, "landmarks.json")
    if os.path.exists(lm_json):
        os.remove(lm_json)
    defined = {}
    for i in (0, 1, 2):
        cmd, defined[i] = define_command(sm, m, os.path.join(w, "anchors.csv"), anchors, truth, i, a.define_boxes, lm_json)
        run(cmd, log)
    results = {"labels": {}, "detection": {}}
    for name, anchors_file, fill in (("fill", "anchors.csv", []), ("tracker", "anchors.csv", ["--no-odometry-fill"]),
                                     ("detector_only", "anchors_detector.csv", ["--no-odometry-fill"])):
        out = os.path.join(w, "labels_%s.csv" % name)
        extra = ["--yolo", os.path.join(w, "yolo"), "--coco", os.path.join(w, "coco.json")] if name == "fill" else []
        run([sm, "-q", "landmarks", "label", "--recording", m, "--anchors", os.path.join(w, anchors_file), "--landmarks",
             lm_json, "--out", out] + fill + th + extra, log)
        labels = read_rows(out, "landmark")
        results["labels"][name] = {i: label_figures(labels, truth, i, width) for i in (0, 1, 2)}
        if name == "fill":
            results["labels"]["odometry_only"] = {i: label_figures(labels, truth, i, width, "odometry")
                                                  for i in (0, 1, 2)}
    det = os.path.join(w, "detector")
    train_s = run([sm, "-q", "landmarks", "train", "--recording", m, "--labels", os.path.join(w, "labels_fill.csv"),
                   "--landmarks", lm_json, "--anchors", os.path.join(w, "anchors.csv"), "--out", det, "--force"] + th, log,
                  os.path.join(det, "model.json"))
    for k in ("test", "test_other"):
        out = os.path.join(w, "detections_%s.csv" % k)
        run([sm, "-q", "landmarks", "detect", "--recording", paths[k], "--detector", det, "--out", out, "--all"] + th, log,
            out)
        thresholds = {m["id"]: m["threshold"] for m in json.load(open(os.path.join(det, "model.json")))["landmarks"]}
        dets = {k: v for k, v in read_rows(out, "landmark").items() if float(v[1]["score"]) >= thresholds[k[0]]}
        t = read_truth(paths[k])
        results["detection"][k] = {i: detection_figures(dets, t, i, width) for i in (0, 1, 2)}
    # Timing: one thread, the first timing_frames frames of the test recording (JPEG decoding included).
    tdir = os.path.join(w, "timing_rec")
    if not os.path.exists(os.path.join(tdir, "frames.csv")):
        run([sm, "-q", "simulate", "--scene", "sim18", "--samples", str(a.samples), "--trajectory", "grid", "--anchors",
             "off", "--frames", str(a.timing_frames), "--seed", "12", "--out", tdir], log)
    # Pinned to one core: with --threads 1 OpenCV's own parallel loops (inside resize and the
    # like) still use a second core, so unpinned wall time on 2 cores undercounts one core's
    # time (2026-12-18: 35 against 43 ms per frame).
    pin = ["taskset", "-c", str(os.cpu_count() - 1)] if shutil.which("taskset") else []
    secs = run(pin + [sm, "-q", "landmarks", "detect", "--recording", tdir, "--detector", det, "--out",
                      os.path.join(w, "timing.csv"), "--threads", "1"], log)
    results["timing_ms_per_frame"] = 1000 * secs / a.timing_frames
    results["train_seconds"] = train_s
    results["defined"] = defined
    model = json.load(open(os.path.join(det, "model.json")))
    results["model"] = model["landmarks"]
    write_report(a, results, log, paths)


def cpu_model():
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
        for line in out.splitlines():
            if line.startswith("Model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor()


def write_report(a, r, log, paths):
    os.makedirs(a.out, exist_ok=True)
    r["date"] = datetime.date.today().isoformat()
    r["machine"] = {"cpu": cpu_model(), "nproc": os.cpu_count()}
    r["commands"] = log
    with open(os.path.join(a.out, "landmarks.json"), "w") as f:
        json.dump(r, f, indent=1)
    names = {0: "shed window", 1: "house door", 2: "garden gate"}
    L = []
    L.append("# Landmarks: label and detector accuracy (issue 4)\n")
    L.append("Run on %s, machine: %s, nproc %d. Script: `bench/landmarks_accuracy.py` (all commands below).\n"
             % (r["date"], r["machine"]["cpu"], r["machine"]["nproc"]))
    L.append("Recordings: sim18, `--samples %d`; mapping: random trajectory, %d frames, anchors on, %s; tests: grid "
             "(every 0.5 m), anchors off, %s and %s.\n" % (a.samples, a.map_frames, a.condition, a.condition,
                                                         a.other_condition))
    L.append("## Labels (mode (a): %s)\n" % ("one box per landmark, drawn once" if a.define_boxes == 1 else
                                         "boxes drawn in %d frames per landmark, medians" % a.define_boxes))
    L.append("Agreement: labels at IoU >= 0.5 against the truth / labels in visible frames. Coverage: visible "
             "frames with a label / visible frames.\n")
    L.append("| landmark | visible frames | labels: detector only / + tracker / + odometry fill | agreement: "
             "detector only / + tracker / + fill (filled labels alone) | coverage: detector only / + tracker / + fill | "
             "agreeing / visible (with fill) |")
    L.append("|---|---|---|---|---|---|")
    for i in (0, 1, 2):
        d, t, f, o = (r["labels"][k][i] for k in ("detector_only", "tracker", "fill", "odometry_only"))
        L.append("| %d %s | %d | %d / %d / %d | %.1f / %.1f / %.1f %% (%.1f %% of %d) | %.1f / %.1f / %.1f %% | %.1f %% |"
                 % (i, names[i], t["visible_frames"], d["labels"], t["labels"], f["labels"], 100 * d["agreement"],
                    100 * t["agreement"], 100 * f["agreement"], 100 * o["agreement"], o["labels"], 100 * d["coverage"],
                    100 * t["coverage"], 100 * f["coverage"], 100 * f["agreeing_over_visible"]))
    L.append("")
    for k, title in (("test", a.condition + " (same condition, target >= 95 %)"),
                     ("test_other", a.other_condition + " (no target)")):
        L.append("## Detector on the grid test recording without anchors: %s\n" % title)
        L.append("Recall counts the views at least %g px wide and high (the target's definition, issue 28); "
                 "the views below that are in their own column.\n" % r["detection"][k][0]["counted_min_px"])
        L.append("| landmark | visible frames | counted views | accepted detections | recall (counted views) | "
                 "precision | views below the floor: recall | recall over every visible frame | "
                 "recall by truth box height |")
        L.append("|---|---|---|---|---|---|---|---|---|")
        for i in (0, 1, 2):
            d = r["detection"][k][i]
            bins = "; ".join("%s: %.0f %% of %d" % (b, 100 * v["recall"], v["visible"])
                             for b, v in d["recall_by_truth_height"].items())
            L.append("| %d %s | %d | %d | %d | %.1f %% | %.1f %% | %.1f %% of %d | %.1f %% | %s |"
                     % (i, names[i], d["visible_frames"], d["counted_frames"], d["detections"], 100 * d["recall"],
                        100 * d["precision"], 100 * d["recall_uncounted"], d["uncounted_frames"],
                        100 * d["recall_visible"], bins))
        L.append("")
    L.append("## Speed\n")
    train = "%.0f s" % r["train_seconds"] if r["train_seconds"] is not None else "not re-measured (--reuse)"
    L.append("Detection time: %.1f ms per 1440x240 frame for 3 landmarks on one thread and one core (JPEG decoding included; "
             "target <= 50 ms). Training: %s on %d threads.\n" % (r["timing_ms_per_frame"], train, a.threads))
    L.append("## Detector models\n")
    L.append("| landmark | template (cells) | box heights in training (px) | threshold | validation recall | "
             "validation precision |")
    L.append("|---|---|---|---|---|---|")
    for m in r["model"]:
        L.append("| %d | %dx%d | %.0f-%.0f | %.3f | %.1f %% | %.1f %% |" % (
            m["id"], m["cells"][0], m["cells"][1], m["box_height_range"][0], m["box_height_range"][1], m["threshold"],
            100 * m["validation"]["recall"], 100 * m["validation"]["precision"]))
    L.append("\n## Commands\n")
    L.append("```")
    L.extend(log)
    L.append("```")
    with open(os.path.join(a.out, "landmarks.md"), "w") as f:
        f.write("\n".join(L) + "\n")
    print("wrote", os.path.join(a.out, "landmarks.md"))


if __name__ == "__main__":
    sys.exit(main())
