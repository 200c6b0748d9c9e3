#!/usr/bin/env python3
"""Ground truth from COLMAP on real photos and on the simulator (issue 23 §4).

Cases (--cases, default all):
  kitti          kitti_seq2: `import` (P0 intrinsics, 10 Hz, the GPS/INS poses converted to
                 TUM by bench/kitti_poses_to_tum.py and imported with --truth-frame camera),
                 then `poses colmap --align truth`; then `--align odometry` on the same model
                 (--model) with odometry simulated from the truth with 2 % scale error and a
                 yaw drift (kitti_poses_to_tum.py --odometry-out), judged against the truth.
  strecha        strecha_herz_jesus_p8: `import` (K.txt), `poses colmap --align none`, then
                 `poses compare` of COLMAP's 3D camera centres against the metric ground truth
                 (bench/strecha_to_tum.py) after a similarity alignment.
  small          the simulated `small` garden, a `random` drive with forward pinhole views
                 (`simulate --pinhole`, --small-frames, default 300): `poses colmap --align
                 truth` (exact odometry: a similarity onto the truth equals one onto exact
                 odometry) and `--align odometry` (the simulator's default odometry noise).
Targets (issue 23): kitti >= 49/51 registered, truth-aligned median <= 0.05 m and max <= 0.15 m,
odometry-aligned median <= 0.30 m; strecha 8/8 registered, centres within 0.01 m median;
small >= 90 % registered, median <= 0.05 m (exact) and <= 0.10 m (noisy odometry);
import --link >= 200 frames/s.

Writes docs/results/poses_colmap.md and .json (--out). Real data: ../shared/data/real beside the
repository (--data); see its README. Licences: KITTI CC BY-NC-SA 3.0; Strecha et al. (EPFL),
research use.

  apriltag       bench/apriltag_photos.py: `anchors` on the imported apriltag_photos/ folders, every
                 reference tag found with its corners within 0.5 px.

Example:
  SLOWMARK_BUILD_BENCH=ON ./setup.sh && python3 bench/poses_colmap.py --work /tmp/poses
"""
import argparse
import csv
import datetime
import json
import math
import os
import platform
import shutil
import statistics
import subprocess
import sys
import time

from bench_common import replacing

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
LOG = []
IMPORT = {}


def run(cmd, capture=False):
    cmd = replacing(cmd)
    LOG.append(" ".join(cmd))
    print("+", " ".join(cmd), flush=True)
    t0 = time.time()
    p = subprocess.run(cmd, stdout=subprocess.PIPE if capture else None, text=True)
    if p.returncode != 0:
        sys.exit("command failed (exit %d): %s" % (p.returncode, " ".join(cmd)))
    return time.time() - t0, (p.stdout or "")


def fresh(path):
    if os.path.exists(path):
        shutil.rmtree(path)
    return path


def truth(rec):
    """frame -> (x, y) or None, from frames.csv."""
    out = {}
    with open(os.path.join(rec, "frames.csv")) as f:
        for r in csv.DictReader(f):
            out[int(r["frame"])] = (float(r["x"]), float(r["y"])) if r["x"] else None
    return out


def errors(estimate, reference):
    """2D distances (m) over frames with both poses; the count registered."""
    e = [math.hypot(p[0] - reference[k][0], p[1] - reference[k][1])
         for k, p in estimate.items() if p is not None and reference.get(k) is not None]
    return e, sum(1 for p in estimate.values() if p is not None)


def summary(e):
    if not e:
        return {"median_m": None, "max_m": None, "n": 0}
    return {"median_m": statistics.median(e), "max_m": max(e), "mean_m": statistics.mean(e), "n": len(e)}


def rigid_errors(estimate, reference):
    """2D distances (m) after the best rigid fit (rotation + translation, no scale) of the
    estimate onto the reference: judges a frame of its own (--align tags) by its metric scale."""
    keys = [k for k, p in estimate.items() if p is not None and reference.get(k) is not None]
    if len(keys) < 2:
        return []
    ex = statistics.mean(estimate[k][0] for k in keys)
    ey = statistics.mean(estimate[k][1] for k in keys)
    rx = statistics.mean(reference[k][0] for k in keys)
    ry = statistics.mean(reference[k][1] for k in keys)
    dot = sum((estimate[k][0] - ex) * (reference[k][0] - rx) + (estimate[k][1] - ey) * (reference[k][1] - ry) for k in keys)
    cross = sum((estimate[k][0] - ex) * (reference[k][1] - ry) - (estimate[k][1] - ey) * (reference[k][0] - rx) for k in keys)
    a = math.atan2(cross, dot)
    c, s = math.cos(a), math.sin(a)
    out = []
    for k in keys:
        x, y = estimate[k][0] - ex, estimate[k][1] - ey
        out.append(math.hypot(c * x - s * y + rx - reference[k][0], s * x + c * y + ry - reference[k][1]))
    return out


def poses_json(rec):
    return json.load(open(os.path.join(rec, "colmap", "poses.json")))


def colmap_case(a, name, rec, align, model=None, extra=()):
    """Runs `poses colmap`. A case that runs COLMAP keeps its model in <work>/<name>_model;
    with --reuse-models a later run takes it (--model) and redoes everything after COLMAP,
    reporting the COLMAP time of the run that made it."""
    out = fresh(os.path.join(a.work, name))
    kept = os.path.join(a.work, name + "_model")
    reused = model is None and a.reuse_models and os.path.exists(os.path.join(kept, "poses.json"))
    cmd = [a.slowmark, "-q", "poses", "colmap", "--recording", rec, "--align", align, "--out", out] + list(extra)
    if model or reused:
        cmd += ["--model", model or os.path.join(kept, "sparse_text")]
    wall, _ = run(cmd)
    info = poses_json(out)
    if reused:
        made = json.load(open(os.path.join(kept, "poses.json")))
        info["colmap_seconds"], info["mapper_init"] = made["colmap_seconds"], made["mapper_init"]
    elif model is None:
        fresh(kept)
        shutil.copytree(os.path.join(out, "colmap", "sparse_text"), os.path.join(kept, "sparse_text"))
        shutil.copy(os.path.join(out, "colmap", "poses.json"), kept)
    return out, wall, info


def case_kitti(a):
    data = os.path.join(a.data, "kitti_seq2")
    work = a.work
    tum, odo = os.path.join(work, "kitti_truth.tum"), os.path.join(work, "kitti_odometry.csv")
    run([sys.executable, os.path.join(HERE, "kitti_poses_to_tum.py"), os.path.join(data, "poses.txt"),
         "--out", tum, "--odometry-out", odo, "--scale-error", "0.02", "--yaw-drift", "0.25", "--seed", str(a.seed)])
    rec = fresh(os.path.join(work, "kitti"))
    t_import, _ = run([a.slowmark, "-q", "import", "--images", os.path.join(data, "image_l"), "--fps", "10", "--link",
                       "--height", "1.65", "--camera", "pinhole:718.856,718.856,607.1928,185.2157",
                       "--truth", tum, "--truth-frame", "camera", "--odometry", odo, "--out", rec])
    ref = truth(rec)
    out, wall, info = colmap_case(a, "kitti_truth", rec, "truth")
    e, registered = errors(truth(out), ref)
    row_truth = {"case": "kitti_seq2, --align truth", "frames": len(ref), "registered": registered,
                 **summary(e), "wall_s": wall, "colmap_s": info["colmap_seconds"], "own_s": info["own_seconds"],
                 "mapper_init": info["mapper_init"], "reprojection_px": info["median_reprojection_error_px"]}
    out2, wall2, info2 = colmap_case(a, "kitti_odometry", rec, "odometry", os.path.join(out, "colmap", "sparse_text"))
    e2, registered2 = errors(truth(out2), ref)
    # The odometry's scale error is not observable from odometry: whatever the reconstruction, a
    # frame d m from the start stays off by scale_error * d (poses/odometry_alignment.h).
    start = ref[min(f for f in ref if ref[f])]
    reach = sorted(math.hypot(p[0] - start[0], p[1] - start[1]) for p in ref.values() if p)
    scale_bound = 0.02 * reach[len(reach) // 2]
    row_odo = {"case": "kitti_seq2, --align odometry (2 % scale, 0.25 deg/m drift)", "frames": len(ref),
               "scale_bound_m": scale_bound, "median_reach_m": reach[len(reach) // 2],
               "registered": registered2, **summary(e2), "wall_s": wall2, "colmap_s": 0.0,
               "own_s": info2["own_seconds"], "mapper_init": "imported (--model)",
               "reprojection_px": info2["median_reprojection_error_px"]}
    return [row_truth, row_odo], {"import_s": t_import, "import_frames": len(ref)}


def case_strecha(a):
    data = os.path.join(a.data, "strecha_herz_jesus_p8")
    gt = os.path.join(a.work, "strecha_gt.tum")
    run([sys.executable, os.path.join(HERE, "strecha_to_tum.py"), os.path.join(data, "gt_dense_cameras"), "--out", gt])
    k = [[float(v) for v in line.split()] for line in open(os.path.join(data, "images", "K.txt")) if line.strip()]
    camera = "pinhole:%r,%r,%r,%r" % (k[0][0], k[1][1], k[0][2], k[1][2])
    rec = fresh(os.path.join(a.work, "strecha"))
    images = fresh(os.path.join(a.work, "strecha_images"))
    os.makedirs(images)
    for n in sorted(os.listdir(os.path.join(data, "images"))):
        if n.endswith(".jpg"):
            os.symlink(os.path.join(data, "images", n), os.path.join(images, n))
    run([a.slowmark, "-q", "import", "--images", images, "--fps", "1", "--camera", camera, "--height", "1.6",
         "--link", "--out", rec])
    out, wall, info = colmap_case(a, "strecha_colmap", rec, "none")
    _, text = run([a.slowmark, "poses", "compare", "--estimate", os.path.join(out, "colmap", "camera_poses.tum"),
                   "--reference", gt], capture=True)
    print(text)
    median = float(text.split("median ")[1].split(",")[0])
    maximum = float(text.split("max ")[1].split(" ")[0])
    associated = int(text.split(" of ")[0])
    return [{"case": "strecha_herz_jesus_p8, camera centres (3D, similarity)", "frames": 8,
             "registered": info["registered_frames"], "median_m": median, "max_m": maximum, "n": associated,
             "wall_s": wall, "colmap_s": info["colmap_seconds"], "own_s": info["own_seconds"],
             "mapper_init": info["mapper_init"], "reprojection_px": info["median_reprojection_error_px"]}]


def case_small(a):
    sim = os.path.join(a.work, "sim_small_%d_%d" % (a.small_frames, a.seed + 2000))
    if not (a.reuse_sim and os.path.exists(os.path.join(sim, "pinhole", "frames.csv"))):
        run([a.slowmark, "-q", "simulate", "--scene", "small", "--frames", str(a.small_frames), "--pinhole",
             "--seed", str(a.seed + 2000), "--out", fresh(sim)])
    rec = os.path.join(sim, "pinhole")
    ref = truth(rec)
    rows = []
    # import --link speed on a larger folder: the simulated pinhole images
    images = os.path.join(rec, "images")
    count = len([n for n in os.listdir(images) if n.endswith((".jpg", ".png"))])
    t_import, text = run([a.slowmark, "-q", "import", "--images", images, "--fps", "5", "--camera",
                          "pinhole:320,320,319.5,239.5", "--link", "--out", fresh(os.path.join(a.work, "small_import"))],
                         capture=True)
    IMPORT.update({"frames": count, "command_s": t_import,
                   "reported": text.strip().splitlines()[-1] if text.strip() else ""})
    out, wall, info = colmap_case(a, "small_truth", rec, "truth")
    e, registered = errors(truth(out), ref)
    rows.append({"case": "small (simulated, pinhole), --align truth (= exact odometry)", "frames": len(ref),
                 "registered": registered, **summary(e), "wall_s": wall, "colmap_s": info["colmap_seconds"],
                 "own_s": info["own_seconds"], "mapper_init": info["mapper_init"],
                 "reprojection_px": info["median_reprojection_error_px"]})
    out2, wall2, info2 = colmap_case(a, "small_odometry", rec, "odometry", os.path.join(out, "colmap", "sparse_text"))
    e2, registered2 = errors(truth(out2), ref)
    rows.append({"case": "small (simulated, pinhole), --align odometry (default noise)", "frames": len(ref),
                 "registered": registered2, **summary(e2), "wall_s": wall2, "colmap_s": 0.0,
                 "own_s": info2["own_seconds"], "mapper_init": "imported (--model)",
                 "reprojection_px": info2["median_reprojection_error_px"]})
    tag_size = json.load(open(os.path.join(sim, "scene.json")))["tags"][0]["tag_size_m"]
    out3, wall3, info3 = colmap_case(a, "small_tags", rec, "tags", os.path.join(out, "colmap", "sparse_text"),
                                     ["--tag-size", repr(tag_size)])
    e3 = rigid_errors(truth(out3), ref)
    rows.append({"case": "small (simulated, pinhole), --align tags (%d tags of %.4f m; error after a rigid fit, "
                         "no scale)" % (len(info3.get("tags", [])), tag_size), "frames": len(ref),
                 "registered": info3["registered_frames"], **summary(e3), "wall_s": wall3, "colmap_s": 0.0,
                 "own_s": info3["own_seconds"], "mapper_init": "imported (--model)",
                 "reprojection_px": info3["median_reprojection_error_px"]})
    return rows


def case_apriltag(a):
    """bench/apriltag_photos.py: slowmark's anchors on the imported apriltag_photos/ folders."""
    out = os.path.join(a.work, "apriltag_photos.json")
    cmd = [sys.executable, os.path.join(HERE, "apriltag_photos.py"), "--slowmark", a.slowmark,
           "--detect", a.detect, "--data", a.data, "--work", fresh(os.path.join(a.work, "apriltag")), "--json", out]
    LOG.append(" ".join(cmd))
    print("+", " ".join(cmd), flush=True)
    subprocess.run(cmd)  # exits 1 while a photo fails: the figures say which
    return json.load(open(out))["photos"]


def cpu_model():
    try:
        for line in subprocess.run(["lscpu"], capture_output=True, text=True).stdout.splitlines():
            if line.startswith("Model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor()


def fmt(v, digits=3):
    return "–" if v is None else ("%.*f" % (digits, v))


def apriltag_lines(photos):
    lines = ["", "AprilTag anchors on imported photos (`import --images`, then `slowmark anchors`; umich: "
             "every detection, as anchors.csv keeps one row per frame and id). `reference`: the settings "
             "each reference was made with (the target: every reference tag found, corners within 0.5 px); "
             "`default`: slowmark's defaults (upsample 2, edge refinement on), a diagnostic only, as the umich "
             "references were made at upsample 1 without refinement.", "",
             "| setting | photo | tags | found | id correct | corner error median / max (px) | result |",
             "|---|---|---|---|---|---|---|"]
    for r in photos:
        lines.append("| %s | %s | %d | %d | %d | %s / %s | %s |" % (
            r["setting"], r["photo"], r["tags_in_reference"], r["found"], r["id_correct"],
            fmt(r["corner_error_median_px"]), fmt(r["corner_error_max_px"]), "pass" if r["pass"] else "fail"))
    lines += ["", "Photos: visp/AprilTag.png (lagadic/visp-images, GPL-2.0+); umich/*.jpg (AprilRobotics/apriltag "
              "test/data, CC BY-SA 2.0)."]
    return lines


def write(a, rows, extra):
    commit = subprocess.run(["git", "-C", REPO, "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True).stdout.strip()
    meta = {"date": datetime.date.today().isoformat(), "commit": commit, "machine": cpu_model(),
            "cores": os.cpu_count(), "colmap": subprocess.run(["colmap", "help"], capture_output=True,
                                                                text=True).stdout.splitlines()[0].strip()}
    os.makedirs(a.out, exist_ok=True)
    def portable(text):  # no machine folders in the results: the work, data and repository folders named
        for path, name in ((os.path.abspath(a.slowmark), "slowmark"), (os.path.abspath(a.detect), "apriltag_photos_detect"),
                           (sys.executable, "python3"), (os.path.abspath(a.work), "$WORK"),
                           (os.path.abspath(a.data), "$DATA"), (REPO, ".")):
            text = text.replace(path, name)
        return text
    commands = [portable(c) for c in LOG]
    if "apriltag" in extra:
        extra = dict(extra, apriltag=json.loads(portable(json.dumps(extra["apriltag"]))))
    json.dump({"meta": meta, "rows": rows, **extra, "import": json.loads(portable(json.dumps(IMPORT))),
               "commands": commands},
              open(os.path.join(a.out, "poses_colmap.json"), "w"), indent=2)
    lines = ["# Ground truth from COLMAP (`slowmark poses colmap`)", "",
             "Measured %s at commit %s on %s (%d cores), %s." % (meta["date"], meta["commit"], meta["machine"],
                                                                  meta["cores"], meta["colmap"]), "",
             "| case | registered | median error (m) | max error (m) | reprojection (px) | mapper init | COLMAP (s) | slowmark (s) |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append("| %s | %d / %d | %s | %s | %s | %s | %.0f | %.1f |" % (
            r["case"], r["registered"], r["frames"], fmt(r["median_m"]), fmt(r["max_m"]),
            fmt(r.get("reprojection_px"), 2), r["mapper_init"], r["colmap_s"], r["own_s"]))
    for r in rows:
        if "scale_bound_m" in r:
            lines += ["", "%s: the odometry's 2 %% scale error cannot be seen from the odometry and stays in any "
                      "alignment to it, a frame d m from the start off by 0.02 d: %.2f m at the median frame, %.1f m "
                      "from the start (poses/odometry_alignment.h)." % (r["case"], r["scale_bound_m"], r["median_reach_m"])]
    if "import_s" in extra:
        lines += ["", "`import --link` of kitti_seq2 (51 frames, with truth and odometry): %.2f s for the whole "
                  "command, process start included." % extra["import_s"]]
    if IMPORT:
        lines += ["", "`import --link` of a folder of %d images (the simulated run's pinhole views): %.2f s for the "
                  "whole command, %.0f frames/s; import's own report: `%s`." % (
                      IMPORT["frames"], IMPORT["command_s"], IMPORT["frames"] / IMPORT["command_s"], IMPORT["reported"])]
    if extra.get("apriltag"):
        lines += apriltag_lines(extra["apriltag"])
    lines += ["", "COLMAP (s) is COLMAP's share of the time, slowmark (s) its own; with `--reuse-models` the "
              "alignment is redone on the kept models and COLMAP's time is that of the run that made them. "
              "Those runs shared the 2 cores with other work.", "", "Errors are 2D positions against the reference (GPS/INS for KITTI, the simulator's truth), over "
              "registered frames; for Strecha, 3D camera centres after a similarity alignment. Targets: "
              "kitti ≥ 49/51 registered, ≤ 0.05 m median and ≤ 0.15 m max aligned to truth, ≤ 0.30 m aligned "
              "to odometry; strecha 8/8 and ≤ 0.01 m median; small ≥ 90 % registered, ≤ 0.05 m (exact) and "
              "≤ 0.10 m (noisy odometry).", "",
              "Data: KITTI odometry (Geiger et al., CVPR 2012), CC BY-NC-SA 3.0; Strecha et al., CVPR 2008 "
              "(EPFL), research use.", "", "Reproduce:", "", "```",
              "SLOWMARK_BUILD_BENCH=ON ./setup.sh && python3 bench/poses_colmap.py --work /tmp/poses", "```", ""]
    open(os.path.join(a.out, "poses_colmap.md"), "w").write("\n".join(lines))
    print("\n".join(lines))


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--slowmark", default=os.path.join(REPO, "build", "bin", "slowmark"))
    p.add_argument("--data", default=os.path.join(REPO, "..", "shared", "data", "real"),
                   help="the real photos (kitti_seq2/, strecha_herz_jesus_p8/)")
    p.add_argument("--work", required=True, help="scratch folder for recordings and models")
    p.add_argument("--out", default=os.path.join(REPO, "docs", "results"))
    p.add_argument("--cases", default="kitti,strecha,small,apriltag")
    p.add_argument("--detect", default=os.path.join(REPO, "build", "bin", "apriltag_photos_detect"),
                   help="bench/apriltag_photos_detect (SLOWMARK_BUILD_BENCH=ON ./setup.sh builds it)")
    p.add_argument("--small-frames", type=int, default=300)
    p.add_argument("--seed", type=int, default=300)
    p.add_argument("--reuse-models", action="store_true",
                   help="take the COLMAP models a previous run kept in --work instead of running COLMAP")
    p.add_argument("--reuse-sim", action="store_true",
                   help="keep a simulated recording already in --work (same scene, frames and seed)")
    a = p.parse_args()
    if not os.path.isdir(a.data):
        sys.exit("%s: no real data; put kitti_seq2/ and strecha_herz_jesus_p8/ there (see its README)" % a.data)
    os.makedirs(a.work, exist_ok=True)
    rows, extra = [], {}
    cases = a.cases.split(",")
    if "kitti" in cases:
        r, extra = case_kitti(a)
        rows += r
    if "strecha" in cases:
        rows += case_strecha(a)
    if "small" in cases:
        rows += case_small(a)
    if "apriltag" in cases:
        extra["apriltag"] = case_apriltag(a)
    write(a, rows, extra)


if __name__ == "__main__":
    main()
