#!/usr/bin/python3
"""Label geometry on simulated tag corners (issue 4; docs/landmarks.md, "wall" geometry).

Projects the simulator's tag and landmark rectangles (scene.json, frames.csv truth poses,
recording.json camera) into every frame, adds Gaussian noise to the tag's corners, and compares
three ways of placing a landmark from its tag against the truth boxes (truth.csv): box units
(the paper's fixed 2D offset), a full homography of the tag's corners, and the vertical-wall
model of landmarks/wall_model.h. Each is defined from 1 box (the frame with the largest tag)
and from 5 boxes (the largest tag in each fifth of the run; medians), in frames where the
landmark is in full view. Prints the share of frames with IoU >= 0.5 and the mean IoU.
Needs numpy (Debian's python3-numpy; run with /usr/bin/python3).

  /usr/bin/python3 bench/label_geometry_sim.py RECORDING [MIN_TAG_PX=8] [NOISE_PX=0.3]
"""
import csv, json, math, os, sys, random

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from landmarks_accuracy import iou as panorama_iou  # noqa: E402

rec = sys.argv[1]; min_tag = float(sys.argv[2]) if len(sys.argv) > 2 else 8; noise = float(sys.argv[3]) if len(sys.argv) > 3 else 0.3
J = json.load(open(rec + "/recording.json")); cam = J["camera"]
W, H, vfov, ce = cam["width"], cam["height"], cam["vertical_fov"], cam["center_elevation"]
R = np.array(J["camera_in_robot"]["robot_from_camera"]).reshape(3, 3); ch = J["camera_in_robot"]["height"]
scene = json.load(open(rec + "/scene.json"))
tags = {t["id"]: np.array(t["corners"]) for t in scene["tags"]}
lms = {l["id"]: (np.array(l["corners"]), l["tag_id"]) for l in scene["landmarks"]}
poses = {int(r["frame"]): (float(r["x"]), float(r["y"]), float(r["yaw"])) for r in csv.DictReader(open(rec + "/frames.csv"))}
truth = {}
for r in csv.DictReader(open(rec + "/truth.csv")):
    if r["visible"] == "1": truth[(int(r["frame"]), r["kind"], int(r["id"]))] = [float(r[k]) for k in "xywh"]
def to_cam(P, pose):
    x, y, yaw = pose
    d = P - np.array([x, y, ch]); c, s = math.cos(yaw), math.sin(yaw)
    pr = np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1], d[2]])
    return R.T @ pr
def proj(pc):
    lon = math.atan2(pc[0], pc[2]); lat = math.atan2(-pc[1], math.hypot(pc[0], pc[2]))
    return np.array([(lon / (2 * math.pi) + 0.5) * W - 0.5, (ce + vfov / 2 - lat) / vfov * H - 0.5])
def unproj(px):
    lon = ((px[0] + 0.5) / W - 0.5) * 2 * math.pi; lat = ce + vfov / 2 - (px[1] + 0.5) / H * vfov
    return np.array([math.cos(lat) * math.sin(lon), -math.sin(lat), math.cos(lat) * math.cos(lon)])
def unwrap(us, ref):
    return [u - W * round((u - ref) / W) for u in us]
def bbox(pts, ref):
    us = unwrap([p[0] for p in pts], ref); vs = [p[1] for p in pts]
    return [min(us), min(vs), max(us) - min(us), max(vs) - min(vs)]
def edge_pts(c4, n=8):  # c4: 4 corners in order, sample the boundary
    out = []
    for i in range(4):
        a, b = c4[i], c4[(i + 1) % 4]
        for t in range(n): out.append(a + (b - a) * t / n)
    return out
def iou(a, b):
    return panorama_iou(a, b, W)
def virt(c):
    z = c / np.linalg.norm(c); x = np.cross([0, 1, 0], z); x /= np.linalg.norm(x); y = np.cross(z, x)
    return np.stack([x, y, z])
def gn(V, r):
    q = V @ r
    return None if q[2] <= 1e-6 else q[:2] / q[2]
SQ = np.array([[-.5, -.5], [.5, -.5], [.5, .5], [-.5, .5]])
def homog(src, dst):
    A = []; b = []
    for (x, y), (u, v) in zip(src, dst):
        A.append([x, y, 1, 0, 0, 0, -u * x, -u * y]); b.append(u)
        A.append([0, 0, 0, x, y, 1, -v * x, -v * y]); b.append(v)
    h = np.linalg.solve(np.array(A), np.array(b))
    return np.append(h, 1).reshape(3, 3)
def order(c):  # TL, TR, BR, BL by image position
    c = sorted(c, key=lambda p: p[1]); top = sorted(c[:2], key=lambda p: p[0]); bot = sorted(c[2:], key=lambda p: p[0])
    return [top[0], top[1], bot[1], bot[0]]
def tag_h(corners_px, ref):
    cu = unwrap([p[0] for p in corners_px], ref)
    pts = [np.array([u, p[1]]) for u, p in zip(cu, corners_px)]
    oc = order(pts); cen = sum(oc) / 4
    rays = [unproj(p) for p in oc]; V = virt(unproj(cen))
    g = [gn(V, r) for r in rays]
    if any(x is None for x in g): return None
    Hm = homog(SQ, np.array(g))
    return Hm, V, cen
def spec_plane(Hm, V, cen, box):
    # box edge midpoints -> tag coords
    x, y, w, h = box
    mids = [np.array([x, y + h / 2]), np.array([x + w, y + h / 2]), np.array([x + w / 2, y]), np.array([x + w / 2, y + h])]
    Hi = np.linalg.inv(Hm); t = []
    for m in mids:
        g = gn(V, unproj(m)); q = Hi @ np.array([g[0], g[1], 1]); t.append(q[:2] / q[2])
    return ((t[0][0] + t[1][0]) / 2, (t[2][1] + t[3][1]) / 2, t[1][0] - t[0][0], t[3][1] - t[2][1])
def apply_plane(Hm, V, cen, s):
    ox, oy, w, h = s
    rect = [np.array([ox - w / 2, oy - h / 2]), np.array([ox + w / 2, oy - h / 2]), np.array([ox + w / 2, oy + h / 2]), np.array([ox - w / 2, oy + h / 2])]
    pts = []
    Vi = V.T
    for p in edge_pts(rect):
        q = Hm @ np.array([p[0], p[1], 1])
        if q[2] <= 0: return None
        g = q[:2] / q[2]; r = Vi @ np.array([g[0], g[1], 1]); pts.append(proj(r))
    return bbox(pts, cen[0])
def spec_box(a, b):
    dx = (b[0] + b[2] / 2) - (a[0] + a[2] / 2); dx -= W * round(dx / W)
    return (dx / a[2], ((b[1] + b[3] / 2) - (a[1] + a[3] / 2)) / a[3], b[2] / a[2], b[3] / a[3])
def apply_box(s, a):
    w, h = s[2] * a[2], s[3] * a[3]
    return [a[0] + a[2] / 2 + s[0] * a[2] - w / 2, a[1] + a[3] / 2 + s[1] * a[3] - h / 2, w, h]
def fitted_rows(lid, tid, fit):
    """(frame, truth tag box, truth landmark box, fit(noisy tag corners)) for every frame where
    both are visible and the tag is at least min_tag px high (frames where fit fails skipped)."""
    rows = []
    for f, pose in poses.items():
        tb = truth.get((f, "tag", tid)); lb = truth.get((f, "landmark", lid))
        if tb is None or lb is None or tb[3] < min_tag: continue
        pc = [to_cam(P, pose) for P in tags[tid]]
        if any(p[2] ** 2 + p[0] ** 2 < 1e-6 for p in pc): continue
        cpx = [proj(p) + np.array([random.gauss(0, noise), random.gauss(0, noise)]) for p in pc]
        fitted = fit(cpx, tb[0] + tb[2] / 2)
        if fitted is not None: rows.append((f, tb, lb, fitted))
    return rows
random.seed(1)
for lid, (lc, tid) in lms.items():
    rows = fitted_rows(lid, tid, tag_h)
    if not rows: continue
    # check projection vs truth tag boxes
    # define from 5 frames: largest tag per slice, full view
    full = [r for r in rows if r[2][1] >= 1 and r[2][1] + r[2][3] <= H - 1]
    full.sort(key=lambda r: r[0])
    picks = [max(full[k * len(full) // 5:(k + 1) * len(full) // 5], key=lambda r: r[1][2] * r[1][3]) for k in range(5)]
    one = max(full, key=lambda r: r[1][2] * r[1][3])
    for name, pk in (("1 box", [one]), ("5 boxes", picks)):
        sb = np.median([spec_box(r[1], r[2]) for r in pk], axis=0)
        sp = np.median([spec_plane(*r[3], r[2]) for r in pk], axis=0)
        ib, ip = [], []
        for f, tb, lb, hv in rows:
            ib.append(iou(apply_box(sb, tb), lb))
            b = apply_plane(*hv, sp); ip.append(iou(b, lb) if b else 0)
        n = len(rows)
        print("landmark %d %s, %d frames (tag >= %g px, noise %.1f px): box model agree %.1f%% meanIoU %.3f | plane model agree %.1f%% meanIoU %.3f" % (
            lid, name, n, min_tag, noise, 100 * sum(x >= .5 for x in ib) / n, sum(ib) / n, 100 * sum(x >= .5 for x in ip) / n, sum(ip) / n))

# ---- vertical-wall model: tag centre T on its centre ray (unit distance), wall direction w = (cos b, 0, sin b), side s
def wall_fit(corners_px, ref):
    cu = unwrap([p[0] for p in corners_px], ref)
    pts = order([np.array([u, p[1]]) for u, p in zip(cu, corners_px)])
    cen = sum(pts) / 4
    T = unproj(cen)
    obs = np.array(pts)
    ys = np.array([0, 1, 0.])
    def corners_for(b, s):
        w = np.array([math.cos(b), 0, math.sin(b)])
        # TL, TR, BR, BL: -w/2 - y/2 ... ; image right is +x; choose w pointing to image right
        return [proj(T + s * (du * w + dv * ys)) for du, dv in ((-.5, -.5), (.5, -.5), (.5, .5), (-.5, .5))]
    def err(b, s):
        c = corners_for(b, s); e = 0
        for p, o in zip(c, obs):
            du = p[0] - o[0]; du -= W * round(du / W); e += du * du + (p[1] - o[1]) ** 2
        return e
    # s from the apparent height: vertical angular size ~ s (unit distance)
    best = None
    hpx = ((obs[3][1] - obs[0][1]) + (obs[2][1] - obs[1][1])) / 2
    s0 = hpx / H * vfov
    # w must be roughly perpendicular to T: b around atan2 of (T's perpendicular)
    b0 = math.atan2(-T[0], T[2])  # direction perpendicular to T in x-z plane: (T.z, -T.x) -> angle atan2(-T.x, T.z)
    for db in np.linspace(-1.45, 1.45, 59):
        for fs in (0.8, 0.9, 1.0, 1.1, 1.25):
            e = err(b0 + db, s0 * fs)
            if best is None or e < best[0]: best = (e, b0 + db, s0 * fs)
    e, b, s = best
    step_b, step_s = 0.05, 0.05 * s
    for it in range(40):
        improved = False
        for nb, ns in ((b + step_b, s), (b - step_b, s), (b, s + step_s), (b, s - step_s)):
            ne = err(nb, ns)
            if ne < e: e, b, s, improved = ne, nb, ns, True
        if not improved: step_b /= 2; step_s /= 2
    w = np.array([math.cos(b), 0, math.sin(b)])
    return T, w, s, cen
def spec_wall(fit, box):
    T, w, s, cen = fit
    n = np.cross(w, [0, 1, 0.])
    x, y, bw, bh = box
    mids = [np.array([x, y + bh / 2]), np.array([x + bw, y + bh / 2]), np.array([x + bw / 2, y]), np.array([x + bw / 2, y + bh])]
    t = []
    for m in mids:
        r = unproj(m); den = r @ n
        if abs(den) < 1e-9: return None
        lam = (T @ n) / den; P = lam * r
        t.append(((P - T) @ w / s, (P - T)[1] / s))
    return ((t[0][0] + t[1][0]) / 2, (t[2][1] + t[3][1]) / 2, t[1][0] - t[0][0], t[3][1] - t[2][1])
def apply_wall(fit, sp):
    T, w, s, cen = fit
    ox, oy, bw, bh = sp
    rect = [np.array([ox - bw / 2, oy - bh / 2]), np.array([ox + bw / 2, oy - bh / 2]), np.array([ox + bw / 2, oy + bh / 2]), np.array([ox - bw / 2, oy + bh / 2])]
    pts = []
    for p in edge_pts(rect):
        P = T + s * (p[0] * w + p[1] * np.array([0, 1, 0.]))
        if P[2] ** 2 + P[0] ** 2 < 1e-9: return None
        pts.append(proj(P))
    return bbox(pts, cen[0])
print("wall model:")
random.seed(2)
for lid, (lc, tid) in lms.items():
    rows = fitted_rows(lid, tid, wall_fit)
    if len(rows) > 600: rows = random.sample(rows, 600)
    full = sorted([r for r in rows if r[2][1] >= 1 and r[2][1] + r[2][3] <= H - 1], key=lambda r: r[0])
    picks = [max(full[k * len(full) // 5:(k + 1) * len(full) // 5], key=lambda r: r[1][2] * r[1][3]) for k in range(5)]
    one = max(full, key=lambda r: r[1][2] * r[1][3])
    for name, pk in (("1 box", [one]), ("5 boxes", picks)):
        sp = np.median([spec_wall(r[3], r[2]) for r in pk], axis=0)
        ip = []
        for f, tb, lb, fit in rows:
            b = apply_wall(fit, sp); ip.append(iou(b, lb) if b else 0)
        n = len(rows)
        print("landmark %d %s, %d frames: wall model agree %.1f%% meanIoU %.3f" % (lid, name, n, 100 * sum(x >= .5 for x in ip) / n, sum(ip) / n))
