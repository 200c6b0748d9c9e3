#!/usr/bin/env python3
"""Strecha's metric ground-truth cameras -> a TUM trajectory (issue 23 §4).

Reads gt_dense_cameras/NNNN.jpg.camera files (Strecha et al., CVPR 2008): K (3 rows), the
distortion (1 row), R (3 rows; its columns are the camera's axes in the world, so R is
world_from_camera), C (the camera centre, m) and the image size. Writes one TUM row per
camera, `t x y z qx qy qz qw`, with t = the image's index in name order (as
`slowmark import --images ... --fps 1` numbers them), so `slowmark poses compare` can
associate them with COLMAP's camera_poses.tum.

    python3 bench/strecha_to_tum.py ../shared/data/real/strecha_herz_jesus_p8/gt_dense_cameras \
        --out strecha_gt.tum
"""
import argparse
import math
import os
import sys


def quaternion(r):
    """Unit quaternion (x, y, z, w) of a 3x3 rotation (rows)."""
    trace = r[0][0] + r[1][1] + r[2][2]
    if trace > 0:
        s = 2 * math.sqrt(trace + 1)
        return ((r[2][1] - r[1][2]) / s, (r[0][2] - r[2][0]) / s, (r[1][0] - r[0][1]) / s, s / 4)
    i = max(range(3), key=lambda k: r[k][k])
    j, k = (i + 1) % 3, (i + 2) % 3
    s = 2 * math.sqrt(1 + r[i][i] - r[j][j] - r[k][k])
    q = [0.0, 0.0, 0.0, 0.0]
    q[i] = s / 4
    q[j] = (r[j][i] + r[i][j]) / s
    q[k] = (r[k][i] + r[i][k]) / s
    q[3] = (r[k][j] - r[j][k]) / s
    return tuple(q)


def read_camera(path):
    rows = []
    with open(path) as f:
        for n, line in enumerate(f, 1):
            if line.strip():
                try:
                    rows.append([float(v) for v in line.split()])
                except ValueError:
                    sys.exit(f"{path}:{n}: not a number")
    if len(rows) < 8 or any(len(rows[i]) != 3 for i in range(3, 8)):
        sys.exit(f"{path}: expected K (3 rows), distortion, R (3 rows), C and the size")
    return rows[4:7], rows[7]


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("cameras", help="the gt_dense_cameras folder")
    parser.add_argument("--out", required=True, help="TUM file to write")
    args = parser.parse_args()
    names = sorted(n for n in os.listdir(args.cameras) if n.endswith(".camera"))
    if not names:
        sys.exit(f"{args.cameras}: no .camera files")
    lines = ["# t x y z qx qy qz qw", f"# Strecha ground truth from {args.cameras}: world_from_camera"]
    for t, name in enumerate(names):
        r, c = read_camera(os.path.join(args.cameras, name))
        q = quaternion(r)
        lines.append(" ".join(repr(v) for v in [float(t)] + c + list(q)))
    with open(args.out + ".tmp", "w") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(args.out + ".tmp", args.out)
    print(f"{len(names)} cameras -> {args.out}")


if __name__ == "__main__":
    main()
