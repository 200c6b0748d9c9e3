#!/usr/bin/env python3
"""KITTI odometry poses -> a TUM trajectory of the camera in a z-up world, and optionally a
simulated wheel odometry CSV, for `slowmark import --truth FILE --truth-frame camera`
(and `--odometry FILE`) on a KITTI sequence.

Input (KITTI odometry benchmark, poses/NN.txt or poses.txt): one row per frame, the 12 values
of the 3 x 4 camera-to-world matrix [R | t] in row-major order, metres. KITTI's world is the
first camera's frame: x right, y down, z forward, so the ground plane is x-z.

Output (TUM RGB-D format): `t x y z qx qy qz qw`, the camera's pose world_from_camera
(OpenCV camera axes, as KITTI's) in a z-up world (TUM's and slowmark's convention):

    world_from_camera = W * kitti_world_from_camera,  position = W * t

    W = | 0  0  1 |     TUM x (forward) = KITTI  z (forward)
        |-1  0  0 |     TUM y (left)    = KITTI -x (KITTI x is right)
        | 0 -1  0 |     TUM z (up)      = KITTI -y (KITTI y is down)

W is a proper rotation (det +1); it equals robot_from_camera of a level, forward-looking
camera, so frame 0 (identity in KITTI) is a robot at (0, 0) heading along +x (yaw 0), and the
world's x, y span the ground. The world origin is the first camera centre; `--camera-height`
moves it down to the ground (KITTI's cameras are about 1.65 m up), which only changes z.

Times: frame i is at t0 + i / rate (KITTI odometry sequences are 10 Hz), or, with `--times`,
KITTI's times.txt (one time in seconds per line, as many lines as poses).

Simulated odometry (`--odometry-out`): a CSV `t,x,y,yaw` (m, m, rad) of the robot's
ground-plane path, integrated from the truth's per-frame increments in the robot frame, with
  * a systematic scale error: distances times (1 + scale_error);
  * a yaw drift that grows with the distance driven: yaw_drift deg per metre added to each
    step's heading change;
  * random errors from `--seed`: distance_noise m per sqrt(m) along the step, yaw_noise deg
    per step (the same model as slowmark simulate's odometry, tools/simgarden/trajectory.h).
The ground path is the camera centre's x, y and the heading of its forward (z) axis projected
on the ground; the odometry starts at the first truth pose.

Examples:
  bench/kitti_poses_to_tum.py ../shared/data/real/kitti_seq2/poses.txt --out /tmp/kitti.tum \\
      --odometry-out /tmp/kitti_odom.csv --scale-error 0.02 --yaw-drift 0.3 --seed 1
  bench/kitti_poses_to_tum.py poses/02.txt --times sequences/02/times.txt --out 02.tum

KITTI data: Geiger et al., CVPR 2012, CC BY-NC-SA 3.0. Plain python3, no numpy.
"""
import argparse
import math
import random
import sys

# world (z up) from KITTI's world (y down), see the docstring.
W = ((0.0, 0.0, 1.0),
     (-1.0, 0.0, 0.0),
     (0.0, -1.0, 0.0))


class InputError(Exception):
    pass


def matmul(a, b):
    return tuple(tuple(sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)) for i in range(3))


def matvec(a, v):
    return tuple(sum(a[i][k] * v[k] for k in range(3)) for i in range(3))


def quaternion(r):
    """Unit quaternion (qx, qy, qz, qw) of a rotation matrix (Shepperd's method), qw >= 0."""
    trace = r[0][0] + r[1][1] + r[2][2]
    if trace > 0:
        s = 2.0 * math.sqrt(1.0 + trace)
        q = ((r[2][1] - r[1][2]) / s, (r[0][2] - r[2][0]) / s, (r[1][0] - r[0][1]) / s, 0.25 * s)
    elif r[0][0] > r[1][1] and r[0][0] > r[2][2]:
        s = 2.0 * math.sqrt(1.0 + r[0][0] - r[1][1] - r[2][2])
        q = (0.25 * s, (r[0][1] + r[1][0]) / s, (r[0][2] + r[2][0]) / s, (r[2][1] - r[1][2]) / s)
    elif r[1][1] > r[2][2]:
        s = 2.0 * math.sqrt(1.0 + r[1][1] - r[0][0] - r[2][2])
        q = ((r[0][1] + r[1][0]) / s, 0.25 * s, (r[1][2] + r[2][1]) / s, (r[0][2] - r[2][0]) / s)
    else:
        s = 2.0 * math.sqrt(1.0 + r[2][2] - r[0][0] - r[1][1])
        q = ((r[0][2] + r[2][0]) / s, (r[1][2] + r[2][1]) / s, 0.25 * s, (r[1][0] - r[0][1]) / s)
    n = math.sqrt(sum(c * c for c in q))
    q = tuple(c / n for c in q)
    return q if q[3] >= 0 else tuple(-c for c in q)


def wrap(a):
    """Angle in (-pi, pi]."""
    a = math.fmod(a + math.pi, 2 * math.pi)
    if a <= 0:
        a += 2 * math.pi
    return a - math.pi


def read_poses(path):
    """[(R, t)] of KITTI's camera-to-world rows. Errors name the file, line and field."""
    poses = []
    with open(path) as f:
        for line_no, line in enumerate(f, 1):
            fields = line.split()
            if not fields or fields[0].startswith("#"):
                continue
            if len(fields) != 12:
                raise InputError(f"{path}:{line_no}: expected 12 numbers (a 3x4 [R|t]), got {len(fields)}")
            try:
                v = [float(x) for x in fields]
            except ValueError:
                raise InputError(f"{path}:{line_no}: not a number in '{line.strip()}'")
            if not all(math.isfinite(x) for x in v):
                raise InputError(f"{path}:{line_no}: non-finite value")
            r = ((v[0], v[1], v[2]), (v[4], v[5], v[6]), (v[8], v[9], v[10]))
            rrt = matmul(r, tuple(zip(*r)))
            off = max(abs(rrt[i][j] - (i == j)) for i in range(3) for j in range(3))
            det = (r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1])
                   - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0])
                   + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]))
            if off > 1e-3 or det < 0:
                raise InputError(f"{path}:{line_no}: R is not a rotation (|R R^T - I| = {off:.2g}, det {det:.3g})")
            poses.append((r, (v[3], v[7], v[11])))
    if not poses:
        raise InputError(f"{path}: no poses")
    return poses


def read_times(path, count):
    times = []
    with open(path) as f:
        for line_no, line in enumerate(f, 1):
            s = line.strip()
            if not s or s.startswith("#"):
                continue
            try:
                t = float(s.split()[0])
            except ValueError:
                raise InputError(f"{path}:{line_no}: not a time in seconds: '{s}'")
            if not math.isfinite(t) or (times and t <= times[-1]):
                raise InputError(f"{path}:{line_no}: times must be finite and strictly increasing")
            times.append(t)
    if len(times) != count:
        raise InputError(f"{path}: {len(times)} times for {count} poses (need one per pose)")
    return times


def ground_pose(r, t):
    """Robot (x, y, yaw) of a camera pose in the z-up world: centre and forward heading."""
    forward = (r[0][2], r[1][2])  # the camera's z axis in the world, on the ground
    if math.hypot(*forward) < 1e-6:
        raise InputError("a camera looks straight up or down: no heading")
    return t[0], t[1], math.atan2(forward[1], forward[0])


def simulate_odometry(truth, scale_error, yaw_drift, distance_noise, yaw_noise, seed):
    """Wheel odometry [(x, y, yaw)] from the truth increments (see the docstring)."""
    rng = random.Random(seed)
    scale = 1.0 + scale_error
    odom = [truth[0]]
    for (ax, ay, ayaw), (bx, by, byaw) in zip(truth, truth[1:]):
        dx, dy = bx - ax, by - ay
        forward = math.cos(ayaw) * dx + math.sin(ayaw) * dy
        lateral = -math.sin(ayaw) * dx + math.cos(ayaw) * dy
        dist = math.hypot(forward, lateral)
        dyaw = wrap(byaw - ayaw)
        moved = dist > 1e-9 or abs(dyaw) > 1e-9
        f = forward * scale + distance_noise * math.sqrt(dist) * rng.gauss(0, 1)
        l = lateral * scale
        dyaw_odom = dyaw + yaw_drift * dist + (yaw_noise * rng.gauss(0, 1) if moved else 0.0)
        px, py, pyaw = odom[-1]
        odom.append((px + math.cos(pyaw) * f - math.sin(pyaw) * l,
                     py + math.sin(pyaw) * f + math.cos(pyaw) * l,
                     wrap(pyaw + dyaw_odom)))
    return odom


def main(argv):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("poses", help="KITTI poses.txt (12 numbers per line: 3x4 camera-to-world [R|t], m)")
    p.add_argument("--out", required=True, help="TUM trajectory to write (camera poses, z-up world)")
    p.add_argument("--times", help="KITTI times.txt, one time (s) per pose; default: t0 + i / rate")
    p.add_argument("--rate", type=float, default=10.0, help="frame rate without --times, Hz (default 10)")
    p.add_argument("--t0", type=float, default=0.0, help="time of frame 0 without --times, s (default 0)")
    p.add_argument("--camera-height", type=float, default=0.0,
                   help="camera height above the ground, m: the world origin goes there (default 0: "
                        "the first camera centre; KITTI's is about 1.65)")
    p.add_argument("--odometry-out", help="also write a simulated wheel odometry CSV t,x,y,yaw (m, rad)")
    p.add_argument("--scale-error", type=float, default=0.02,
                   help="odometry distance scale error, fraction (default 0.02: 2%% too long)")
    p.add_argument("--yaw-drift", type=float, default=0.25,
                   help="odometry heading drift, deg per metre driven (default 0.25)")
    p.add_argument("--distance-noise", type=float, default=0.01,
                   help="odometry random distance error, m per sqrt(m) (default 0.01)")
    p.add_argument("--yaw-noise", type=float, default=0.2,
                   help="odometry random heading error, deg per frame (default 0.2)")
    p.add_argument("--seed", type=int, default=1, help="random seed of the odometry noise (default 1)")
    a = p.parse_args(argv)
    if not (a.rate > 0 and math.isfinite(a.rate)):
        p.error("--rate must be > 0 Hz")
    for name in ("t0", "camera_height", "scale_error", "yaw_drift", "distance_noise", "yaw_noise"):
        if not math.isfinite(getattr(a, name)):
            p.error(f"--{name.replace('_', '-')} must be finite")
    if a.scale_error <= -1:
        p.error("--scale-error must be > -1")
    if a.distance_noise < 0 or a.yaw_noise < 0:
        p.error("--distance-noise and --yaw-noise must be >= 0")

    try:
        kitti = read_poses(a.poses)
        times = read_times(a.times, len(kitti)) if a.times else [a.t0 + i / a.rate for i in range(len(kitti))]
        world = []
        for r, t in kitti:
            c = matvec(W, t)
            world.append((matmul(W, r), (c[0], c[1], c[2] + a.camera_height)))
        truth = [ground_pose(r, t) for r, t in world]
    except (InputError, OSError) as e:
        sys.exit(f"kitti_poses_to_tum: {e}")

    src = f"from {a.poses}" + (f", times {a.times}" if a.times else f", {a.rate:g} Hz")
    lines = ["# t x y z qx qy qz qw",
             f"# KITTI camera poses {src}; world_from_camera, z-up world = W * KITTI world, "
             f"W = [[0,0,1],[-1,0,0],[0,-1,0]]; camera height {a.camera_height:g} m"]
    for ti, (r, c) in zip(times, world):
        q = quaternion(r)
        lines.append(" ".join(repr(float(v)) for v in (ti, *c, *q)))
    try:
        with open(a.out, "w") as f:
            f.write("\n".join(lines) + "\n")
        if a.odometry_out:
            odom = simulate_odometry(truth, a.scale_error, math.radians(a.yaw_drift),
                                     a.distance_noise, math.radians(a.yaw_noise), a.seed)
            with open(a.odometry_out, "w") as f:
                f.write("t,x,y,yaw\n")
                for ti, (x, y, yaw) in zip(times, odom):
                    f.write(f"{ti!r},{x!r},{y!r},{yaw!r}\n")
    except OSError as e:
        sys.exit(f"kitti_poses_to_tum: {e}")

    length = sum(math.hypot(b[0] - a_[0], b[1] - a_[1]) for a_, b in zip(truth, truth[1:]))
    turn = sum(wrap(b[2] - a_[2]) for a_, b in zip(truth, truth[1:]))
    z = [c[2] for _, c in world]
    msg = (f"{len(world)} poses over {times[-1] - times[0]:.2f} s: path {length:.2f} m, "
           f"turn {math.degrees(turn):+.1f} deg, end ({truth[-1][0]:.2f}, {truth[-1][1]:.2f}) m, "
           f"camera z {min(z):.2f}..{max(z):.2f} m -> {a.out}")
    if a.odometry_out:
        o = odom[-1]
        err = math.hypot(o[0] - truth[-1][0], o[1] - truth[-1][1])
        msg += (f"\nodometry: end ({o[0]:.2f}, {o[1]:.2f}) m, {err:.2f} m and "
                f"{math.degrees(wrap(o[2] - truth[-1][2])):+.1f} deg off the truth -> {a.odometry_out}")
    print(msg, file=sys.stderr)


if __name__ == "__main__":
    main(sys.argv[1:])
