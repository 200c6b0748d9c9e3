#!/usr/bin/env python3
"""How far detection alone can take the detection rate on a test recording (issue 5's target:
>= 97 % per landmark), and where in the garden each landmark is seen.

A landmark's detection rate (`slowmark evaluate`, localize/evaluation.h) is the share of the
recording's frames with a `landmark/<id>` row. A detection the truth would call correct needs
the landmark in view, so the share of frames in which truth.csv marks it visible (facing the
camera, in the image, at least half of its sample points unoccluded) bounds the rate, up to
detections of partly hidden landmarks. Prints, per landmark: frames visible, frames in which
its box projects into the image at all, and with --estimates the detection rate and how many
of those frames had it visible. With --png, draws one panel per landmark over the test
positions (x to the right, y up): green = visible and detected, orange = visible and missed,
grey = not visible and not detected, blue = not visible but detected; a black square marks
the landmark (scene.json), on the panel's edge when it lies outside the test positions.

  bench/visibility_bound.py --recording TEST [--estimates estimates.csv] [--png map.png]
"""
import argparse
import csv
import json
import os
import struct
import sys
import zlib

COLOURS = {(True, True): (40, 170, 60), (True, False): (240, 150, 30), (False, False): (190, 190, 190),
           (False, True): (40, 90, 220)}


def read_csv(path):
    if not os.path.exists(path):
        sys.exit("%s: no such file" % path)
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def write_png(path, width, height, pixels):
    """pixels: rows of (r, g, b) tuples; 8-bit RGB, no filter."""
    raw = b"".join(b"\x00" + bytes(c for px in row for c in px) for row in pixels)

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
    tmp = path + ".tmp"
    with open(tmp, "wb") as f:
        f.write(png)
    os.replace(tmp, path)


def fill(pixels, x, y, side, colour):
    for yy in range(max(0, y), min(len(pixels), y + side)):
        row = pixels[yy]
        for xx in range(max(0, x), min(len(row), x + side)):
            row[xx] = colour


def draw_panels(path, poses, landmarks, visible, detected, where, cell=14, gap=20):
    xs = [p[0] for p in poses.values()]
    ys = [p[1] for p in poses.values()]
    step = min((b - a for a, b in zip(sorted(set(xs)), sorted(set(xs))[1:]) if b - a > 1e-6), default=0.5)
    scale = cell / step  # px per metre
    pw = int((max(xs) - min(xs)) * scale) + cell
    ph = int((max(ys) - min(ys)) * scale) + cell
    width = len(landmarks) * pw + (len(landmarks) - 1) * gap
    pixels = [[(255, 255, 255)] * width for _ in range(ph)]
    for k, lm in enumerate(landmarks):
        x0 = k * (pw + gap)
        for frame, (x, y) in poses.items():
            colour = COLOURS[(frame in visible[lm], frame in detected.get(lm, ()))]
            cx = x0 + int((x - min(xs)) * scale)
            cy = ph - cell - int((y - min(ys)) * scale)
            fill(pixels, cx + 1, cy + 1, cell - 2, colour)
        if lm in where:  # the landmark, clamped to the panel
            x, y = where[lm]
            cx = x0 + int((min(max(x, min(xs)), max(xs)) - min(xs)) * scale)
            cy = ph - cell - int((min(max(y, min(ys)), max(ys)) - min(ys)) * scale)
            fill(pixels, cx - 2, cy - 2, cell + 4, (0, 0, 0))
    write_png(path, width, ph, pixels)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--recording", required=True, help="test recording with truth.csv and frames.csv")
    p.add_argument("--estimates", help="estimates.csv of slowmark localize (for the detection rates)")
    p.add_argument("--png", help="write the map of visible / detected frames per landmark here")
    a = p.parse_args()
    frames = read_csv(os.path.join(a.recording, "frames.csv"))
    poses = {int(r["frame"]): (float(r["x"]), float(r["y"])) for r in frames}
    visible, projected = {}, {}
    for r in read_csv(os.path.join(a.recording, "truth.csv")):
        if r["kind"] != "landmark":
            continue
        lm = int(r["id"])
        projected.setdefault(lm, set()).add(int(r["frame"]))
        visible.setdefault(lm, set())
        if r["visible"] == "1":
            visible[lm].add(int(r["frame"]))
    detected = {}
    if a.estimates:
        for r in read_csv(a.estimates):
            if r["estimator"].startswith("landmark/"):
                detected.setdefault(int(r["estimator"].split("/")[1]), set()).add(int(r["frame"]))
    n = len(poses)
    print("%s: %d frames" % (a.recording, n))
    for lm in sorted(visible):
        line = "landmark %d: visible in %d (%.1f %%), in the image in %d (%.1f %%)" % (
            lm, len(visible[lm]), 100.0 * len(visible[lm]) / n, len(projected[lm]), 100.0 * len(projected[lm]) / n)
        if a.estimates:
            d = detected.get(lm, set())
            line += "; detection rate %.1f %% (%d frames, %d of them with it visible)" % (
                100.0 * len(d) / n, len(d), len(d & visible[lm]))
        print(line)
    if a.png:
        where = {}
        scene = os.path.join(a.recording, "scene.json")
        if os.path.exists(scene):
            for l in json.load(open(scene)).get("landmarks", []):
                c = l["corners"]
                where[int(l["id"])] = (sum(p[0] for p in c) / len(c), sum(p[1] for p in c) / len(c))
        draw_panels(a.png, poses, sorted(visible), visible, detected, where)
        print("wrote", a.png)


if __name__ == "__main__":
    main()
