#!/usr/bin/python3
"""slowmark's AprilTag anchors on real photos against published reference corners (issue 23 §4).

The data: <data>/apriltag_photos/ (../shared/data/real/README.md, section apriltag_photos):
  visp/AprilTag.png + ground_truth_detection.txt   640x480 grey, tag36h11 ids 8..19;
      from lagadic/visp-images (apriltag/); GPL-2.0+. ViSP's own detections, not a survey.
  umich/*.jpg + *.txt   3 photos 799x533, every tag id 0 (12, 25, 10 tags); from
      AprilRobotics/apriltag test/data; photos CC BY-SA 2.0. libapriltag's reference corners,
      made with quad_decimate 1 and refine_edges off (its own test holds them to 0.1 px).

What runs, per folder, as a user would:
  slowmark import --images DIR --camera pinhole:... --fps 1 --link --out R
  slowmark anchors --recording R --out anchors.csv --no-track ...
anchors.csv keeps one row per (frame, id) (anchors/anchors_csv.h: the best decision margin), so
on the umich photos (all id 0) it can hold one tag per photo. For those, every detection comes
from bench/apriltag_photos_detect (built with -DSLOWMARK_BUILD_BENCH=ON), which calls the same
detector (anchors/apriltag_detector.h) on the same imported images. The visp figures come from
anchors.csv itself; the helper's figures for visp are checked to be the same rows.

Two detector settings are run:
  reference  the settings each reference was made with: --decimation 1 --upsample 1
             --min-margin 0 --max-hamming 2 (libapriltag's apriltag_detector_add_family default),
             and for umich --no-refine-edges (libapriltag's test/test_detection.c turns
             refine_edges off; ViSP's references were made with it on, ViSP's default);
  default    slowmark anchors' defaults (decimation 1, upsample 2, min-margin 25, refine edges,
             max-hamming as AprilTagOptions has it).

Checks, per photo: (a) every reference tag is found with its id; (b) each of its 4 corners, in
the reference's order, is within 0.5 px of the reference.

Pixel conventions (the comparison is made in slowmark's):
  slowmark (core/camera.h): pixel centres at integers, pixel (0,0) covers [-0.5,0.5)^2.
  libapriltag 3 (apriltag_quad_thresh.c, "adjust for pixel center bias"): pixel (0,0) covers
      [0,1)^2, its centre is (0.5,0.5). Its corners p[k] are (x, y). The umich references are
      libapriltag's p[k] as printed by test/test_detection.c.
  ViSP (vpDetectorAprilTag): libapriltag's p[k] unchanged, written as (row, column) = (y, x).
  So a reference corner (x, y) in libapriltag's convention is (x - 0.5, y - 0.5) in slowmark's.
  The figures in libapriltag's convention (no shift) are kept as a diagnostic ("raw").
Corner order: libapriltag's p[0..3] ("always wrap counter-clockwise around the tag",
apriltag.h); ViSP keeps that order; slowmark's AnchorDetection::corners is p[0..3] unchanged. Corners are compared index for index; the best cyclic shift or reversal is
reported as a diagnostic and must be 0.

Matching (umich, many tags of one id): each reference tag takes the nearest unused detection by
centre (mean of the corners), if that centre is within a quarter of the tag's size; otherwise it
is missed. visp: by id.

Findings (the figures and the experiment behind them: the commit messages of 504b18a and of
the detector fix that followed it):
  * slowmark's corners were +0.5 px (upsample 1) or +0.25 px (upsample 2) off its own
    convention: anchors/apriltag_detector.cpp mapped p[k] as if libapriltag had centres at
    integers ((p + 0.5) * scale - 0.5; p * scale - 0.5 is right). Fixed; the comparison does
    not hide it.
  * Detect() merged same-id detections whose centres were close in x even on a pinhole image
    (the panorama seam merge), so stacked id-0 tags on the umich cubes were dropped. Fixed:
    panoramas only, and the copies must coincide in y too.
  * refine_edges was always on and max_hamming 1 (libapriltag's default 2) with no option:
    now --no-refine-edges and --max-hamming (default 2), so the reference settings are matched.
  * The "default" rows on umich compare corners found at upsample 2 with refine_edges on against
    references made at upsample 1 with it off: a diagnostic, not the issue's criterion (which
    the "reference" rows test).

Usage: bench/apriltag_photos.py [--data DIR] [--slowmark BIN] [--detect BIN] [--json OUT]
"""

import argparse
import csv
import io
import json
import math
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile

from bench_common import replacing

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TARGET_PX = 0.5
LIBAPRILTAG_TO_SLOWMARK = -0.5  # px, added to x and y of every reference corner
VISP_CAMERA = "pinhole:615.1675,615.1675,312.1890,243.4374"  # README: no distortion
# The umich photos' intrinsics are unknown; the detector does not use them (a nominal pinhole,
# principal point at the image centre, about 67 deg wide).
UMICH_CAMERA = "pinhole:600,600,399,266"
IMAGE_EXT = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff")
LICENCES = {
    "visp": "visp/AprilTag.png and its references: lagadic/visp-images, GPL-2.0+",
    "umich": "umich/*.jpg: AprilRobotics/apriltag test/data, photos CC BY-SA 2.0",
}
_REFERENCE = ["--decimation", "1", "--upsample", "1", "--min-margin", "0", "--max-hamming", "2"]
SETTINGS = {  # setting -> folder -> flags of `slowmark anchors` and apriltag_photos_detect
    "reference": {"visp": _REFERENCE, "umich": _REFERENCE + ["--no-refine-edges"]},
    "default": {"visp": [], "umich": []},
}

DATA_HELP = """apriltag_photos not found under {data}.
Put the photos there (see ../shared/data/real/README.md, section apriltag_photos):
  {data}/apriltag_photos/visp/AprilTag.png, ground_truth_detection.txt
      from https://github.com/lagadic/visp-images (folder apriltag/), GPL-2.0+
  {data}/apriltag_photos/umich/<name>.jpg and <name>.txt (3 photos)
      from https://github.com/AprilRobotics/apriltag (folder test/data/), photos CC BY-SA 2.0
or pass --data DIR."""


def fail(msg):
    sys.exit("apriltag_photos.py: " + msg)


def run(cmd):
    cmd = replacing(cmd)
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        fail("command failed (%d): %s\n%s" % (p.returncode, " ".join(cmd), p.stderr.strip()))
    return p.stdout


# ---- references (libapriltag's convention) -----------------------------------------------
def read_visp(path):
    """ground_truth_detection.txt: '36h11_id:_N' then 4 lines 'row column'. -> [(id, [(x, y)]*4)]"""
    tags, cur = [], None
    with open(path) as f:
        for n, line in enumerate(f, 1):
            line = line.strip()
            if not line:
                continue
            m = re.match(r"36h11_id:_(\d+)$", line)
            if m:
                cur = (int(m.group(1)), [])
                tags.append(cur)
                continue
            v = line.split()
            if cur is None or len(v) != 2 or len(cur[1]) == 4:
                fail("%s:%d: expected '36h11_id:_N' or 'row column'" % (path, n))
            row, col = float(v[0]), float(v[1])
            cur[1].append((col, row))
    for tag_id, c in tags:
        if len(c) != 4:
            fail("%s: tag %d has %d corners, not 4" % (path, tag_id, len(c)))
    return tags


def read_umich(path):
    """libapriltag test/data: 'id, (x y), (x y), (x y), (x y)' per line."""
    tags = []
    with open(path) as f:
        for n, line in enumerate(f, 1):
            if not line.strip():
                continue
            v = re.findall(r"-?\d+(?:\.\d*)?", line)
            if len(v) != 9:
                fail("%s:%d: expected 'id, (x y) x 4'" % (path, n))
            v = [float(x) for x in v]
            tags.append((int(v[0]), [(v[1 + 2 * k], v[2 + 2 * k]) for k in range(4)]))
    return tags


# ---- slowmark's detections (slowmark's convention) -----------------------------------------
def parse_corners(text, where):
    v = text.split()
    if len(v) != 8:
        fail("%s: corners '%s' are not 8 numbers" % (where, text))
    v = [float(x) for x in v]
    return [(v[2 * k], v[2 * k + 1]) for k in range(4)]


def read_detections(text, where):
    """anchors.csv (detector rows) or apriltag_photos_detect's CSV -> {frame: [(id, corners)]}"""
    out = {}
    for n, r in enumerate(csv.DictReader(io.StringIO(text)), 2):
        if r.get("source", "detector") != "detector":
            continue
        if not r.get("corners"):
            fail("%s:%d: no corners column (an anchors.csv older than 2026-12-15?)" % (where, n))
        out.setdefault(int(r["frame"]), []).append(
            (int(r["id"]), parse_corners(r["corners"], "%s:%d" % (where, n))))
    return out


# ---- comparison -----------------------------------------------------------------------------
def centre(c):
    return (sum(p[0] for p in c) / 4, sum(p[1] for p in c) / 4)


def size(c):
    return statistics.mean(math.dist(c[k], c[(k + 1) % 4]) for k in range(4))


def shifted(c, s):
    return [(x + s, y + s) for x, y in c]


def corner_errors(det, ref):
    return [math.dist(det[k], ref[k]) for k in range(4)]


def best_order(det, ref):
    """Diagnostic: the cyclic shift / reversal of det that fits ref best."""
    best = None
    for rev in (False, True):
        d = det[::-1] if rev else det
        for s in range(4):
            e = max(corner_errors(d[s:] + d[:s], ref))
            if best is None or e < best[0] - 1e-9:
                best = (e, s, rev)
    return {"shift": best[1], "reversed": best[2]}


def match(refs, dets, by_id):
    """-> list of (ref_index, det or None)"""
    used, pairs = set(), []
    for i, (rid, rc) in enumerate(refs):
        cands = [j for j, (did, _) in enumerate(dets) if j not in used and (not by_id or did == rid)]
        j = min(cands, key=lambda j: math.dist(centre(dets[j][1]), centre(rc)), default=None)
        if j is not None and math.dist(centre(dets[j][1]), centre(rc)) > 0.25 * size(rc):
            j = None
        if j is not None:
            used.add(j)
        pairs.append((i, dets[j] if j is not None else None))
    return pairs, len(dets) - len(used)


def compare(name, refs, dets, by_id):
    pairs, extra = match(refs, dets, by_id)
    errs, raw, dx, dy, missed, wrong_id, order_bad = [], [], [], [], [], [], 0
    for i, d in pairs:
        rid, rc = refs[i]
        if d is None:
            missed.append({"index": i, "id": rid, "centre": [round(v, 1) for v in centre(rc)],
                           "size_px": round(size(rc), 1)})
            continue
        did, dc = d
        if did != rid:
            wrong_id.append({"index": i, "id": rid, "found": did})
            continue
        ref_s = shifted(rc, LIBAPRILTAG_TO_SLOWMARK)
        errs += corner_errors(dc, ref_s)
        raw += corner_errors(dc, rc)
        dx += [dc[k][0] - ref_s[k][0] for k in range(4)]
        dy += [dc[k][1] - ref_s[k][1] for k in range(4)]
        o = best_order(dc, rc)
        order_bad += o["shift"] != 0 or o["reversed"]
    n = len(refs)
    found = n - len(missed)
    ok_id = found - len(wrong_id)
    r = {
        "photo": name, "tags_in_reference": n, "found": found, "id_correct": ok_id,
        "extra_detections": extra, "corners_compared": len(errs),
        "corner_error_median_px": round(statistics.median(errs), 3) if errs else None,
        "corner_error_max_px": round(max(errs), 3) if errs else None,
        "mean_offset_px": [round(statistics.mean(dx), 3), round(statistics.mean(dy), 3)] if errs else None,
        "raw_corner_error_median_px": round(statistics.median(raw), 3) if raw else None,
        "raw_corner_error_max_px": round(max(raw), 3) if raw else None,
        "tags_with_other_corner_order": order_bad,
        "missed": missed, "wrong_id": wrong_id,
    }
    r["within_0.5px"] = sum(e <= TARGET_PX for e in errs)
    r["pass"] = bool(ok_id == n and errs and max(errs) <= TARGET_PX)
    return r


def same_rows(a, b):
    """The same detections, corners within anchors.csv's 2-decimal rounding."""
    a, b = sorted(a), sorted(b)
    return len(a) == len(b) and all(
        da == db and max(math.dist(p, q) for p, q in zip(ca, cb)) < 0.01
        for (da, ca), (db, cb) in zip(a, b))


# ---- driver ---------------------------------------------------------------------------------
def images_in(folder):
    return sorted(f for f in os.listdir(folder) if f.lower().endswith(IMAGE_EXT))


def import_folder(slowmark, folder, camera, out):
    run([slowmark, "import", "--images", folder, "--camera", camera, "--fps", "1", "--link",
         "--out", out])
    # frames.csv -> imported image per frame; import takes the folder in name order: check.
    with open(os.path.join(out, "frames.csv")) as f:
        frames = [(int(r["frame"]), r["image"]) for r in csv.DictReader(f)]
    names = images_in(folder)
    if len(frames) != len(names):
        fail("%s: imported %d frames from %d images" % (out, len(frames), len(names)))
    for (frame, image), name in zip(frames, names):
        a, b = os.path.join(out, image), os.path.join(folder, name)
        if not os.path.samefile(a, b):
            with open(a, "rb") as fa, open(b, "rb") as fb:
                if fa.read() != fb.read():
                    fail("%s is not %s: import's image order is not name order" % (a, b))
    return [(frame, name) for (frame, _), name in zip(frames, names)]


def default_bin(name):
    for p in (os.path.join(REPO, "build", "bin", name), shutil.which(name)):
        if p and os.access(p, os.X_OK):
            return p
    return None


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                 epilog="Licences: " + "; ".join(LICENCES.values()))
    ap.add_argument("--data", default=os.path.join(REPO, "..", "shared", "data", "real"),
                    help="folder holding apriltag_photos/ (default: ../shared/data/real next to the repo)")
    ap.add_argument("--slowmark", default=default_bin("slowmark"), help="slowmark binary")
    ap.add_argument("--detect", default=default_bin("apriltag_photos_detect"),
                    help="bench/apriltag_photos_detect binary (SLOWMARK_BUILD_BENCH=ON); needed "
                         "for the umich photos")
    ap.add_argument("--work", help="keep the imported recordings here (default: a temporary folder)")
    ap.add_argument("--json", help="write the per-photo figures here")
    a = ap.parse_args()

    root = os.path.join(a.data, "apriltag_photos")
    visp_dir, umich_dir = os.path.join(root, "visp"), os.path.join(root, "umich")
    if not (os.path.isfile(os.path.join(visp_dir, "ground_truth_detection.txt"))
            and os.path.isdir(umich_dir) and images_in(umich_dir)):
        fail(DATA_HELP.format(data=os.path.abspath(a.data)))
    if not a.slowmark:
        fail("no slowmark binary: pass --slowmark BIN (e.g. build/bin/slowmark)")
    if not a.detect:
        fail("no apriltag_photos_detect binary: configure with -DSLOWMARK_BUILD_BENCH=ON, build the "
             "target apriltag_photos_detect, pass --detect BIN")

    work = a.work or tempfile.mkdtemp(prefix="apriltag_photos.")
    os.makedirs(work, exist_ok=True)
    results = {"target_px": TARGET_PX, "licences": LICENCES,
               "conventions": {
                   "compared_in": "slowmark: pixel centres at integers (core/camera.h)",
                   "reference_shift_px": LIBAPRILTAG_TO_SLOWMARK,
                   "note": "libapriltag and ViSP corners have pixel (0,0) covering [0,1)^2; ViSP's "
                           "(row, column) is read as (y, x); raw_* figures compare unshifted"},
               "settings": {k: {folder: " ".join(flags) or "(slowmark anchors defaults)"
                                for folder, flags in v.items()} for k, v in SETTINGS.items()},
               "photos": []}

    visp_rec = os.path.join(work, "visp")
    umich_rec = os.path.join(work, "umich")
    for rec in (visp_rec, umich_rec):
        if os.path.exists(rec):
            shutil.rmtree(rec)
    visp_frames = import_folder(a.slowmark, visp_dir, VISP_CAMERA, visp_rec)
    umich_frames = import_folder(a.slowmark, umich_dir, UMICH_CAMERA, umich_rec)
    visp_ref = read_visp(os.path.join(visp_dir, "ground_truth_detection.txt"))

    for setting, folder_flags in SETTINGS.items():
        # visp: through the CLI, as a user would.
        flags = folder_flags["visp"]
        out = os.path.join(work, "visp_anchors_%s.csv" % setting)
        run([a.slowmark, "anchors", "--recording", visp_rec, "--out", out, "--no-track",
             "--threads", "1"] + flags)
        with open(out) as f:
            cli = read_detections(f.read(), out)
        helper = read_detections(run([a.detect, visp_rec] + flags), "apriltag_photos_detect visp")
        for frame, name in visp_frames:
            r = compare("visp/" + name, visp_ref, cli.get(frame, []), by_id=True)
            same = same_rows(cli.get(frame, []), helper.get(frame, []))
            r.update(setting=setting, path="slowmark anchors (anchors.csv)",
                     helper_gives_same_rows=same, licence=LICENCES["visp"])
            results["photos"].append(r)
        # umich: every detection from the helper; anchors.csv's one-per-id rows for the record.
        flags = folder_flags["umich"]
        out = os.path.join(work, "umich_anchors_%s.csv" % setting)
        run([a.slowmark, "anchors", "--recording", umich_rec, "--out", out, "--no-track",
             "--threads", "1"] + flags)
        with open(out) as f:
            cli = read_detections(f.read(), out)
        helper = read_detections(run([a.detect, umich_rec] + flags), "apriltag_photos_detect umich")
        for frame, name in umich_frames:
            ref = read_umich(os.path.join(umich_dir, os.path.splitext(name)[0] + ".txt"))
            r = compare("umich/" + name, ref, helper.get(frame, []), by_id=False)
            r.update(setting=setting, path="apriltag_photos_detect (anchors layer)",
                     anchors_csv_rows=len(cli.get(frame, [])), licence=LICENCES["umich"])
            results["photos"].append(r)

    def f(v):
        return "-" if v is None else "%.3f" % v

    print("| setting | photo | tags | found | id ok | corner err median / max px | <= 0.5 px "
          "| mean offset x, y px | raw median / max px | pass |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in results["photos"]:
        off = r["mean_offset_px"]
        print("| %s | %s | %d | %d | %d | %s / %s | %d/%d | %s | %s / %s | %s |" % (
            r["setting"], r["photo"], r["tags_in_reference"], r["found"], r["id_correct"],
            f(r["corner_error_median_px"]), f(r["corner_error_max_px"]), r["within_0.5px"],
            r["corners_compared"], "-" if off is None else "%+.2f, %+.2f" % tuple(off),
            f(r["raw_corner_error_median_px"]), f(r["raw_corner_error_max_px"]),
            "pass" if r["pass"] else "FAIL"))
    for r in results["photos"]:
        if r["missed"] or r["wrong_id"] or r["tags_with_other_corner_order"]:
            print("%s %s: missed %s; wrong id %s; other corner order on %d tags" % (
                r["setting"], r["photo"],
                ", ".join("#%d at (%.0f, %.0f) %.0f px" % (m["index"], *m["centre"], m["size_px"])
                          for m in r["missed"]) or "none",
                r["wrong_id"] or "none", r["tags_with_other_corner_order"]))
    um = [r for r in results["photos"] if "anchors_csv_rows" in r and r["setting"] == "reference"]
    print("anchors.csv keeps one row per (frame, id): its umich rows per photo %s, reference tags %s."
          % ([r["anchors_csv_rows"] for r in um], [r["tags_in_reference"] for r in um]))
    print("Licences: " + "; ".join(LICENCES.values()))
    if a.json:
        with open(a.json, "w") as fo:
            json.dump(results, fo, indent=1)
            fo.write("\n")
        print("wrote", a.json)
    if not a.work:
        shutil.rmtree(work)
    return 0 if all(r["pass"] for r in results["photos"]) else 1


if __name__ == "__main__":
    sys.exit(main())
