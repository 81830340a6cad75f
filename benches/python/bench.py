"""Speed of the Python package against its baselines, all in one run.

    python benches/python/bench.py            # 10^7 points, 10^6 rotations
    python benches/python/bench.py --quick    # 10^6 / 10^5 (a smoke test)

Each figure is the best of several repetitions (wall time, all cores).
Ratios compare numbers taken in this same run, on this machine:
rot.transform float32 against numpy's ``matmul(pts, R.T, out=)`` and
against the Rust CPU path with no Python in it (rotgpu's transform on
Rust-owned memory); float64 against scipy's ``Rotation.apply``; stack
operations against scipy 1.17. Prints a Markdown table.
"""

import argparse
import time

import numpy as np
from scipy.spatial.transform import Rotation as SR

import rot
from rot import _rot


def best(f, reps):
    t = float("inf")
    for _ in range(reps):
        s = time.perf_counter()
        f()
        t = min(t, time.perf_counter() - s)
    return t


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--reps", type=int, default=7)
    args = ap.parse_args()
    n_pts = 10**6 if args.quick else 10**7
    n_rot = 10**5 if args.quick else 10**6
    reps = args.reps
    rng = np.random.default_rng(0)
    r = rot.Rotation.random(rng=rng)
    m = r.as_matrix()
    t = np.array([1.0, 2.0, 3.0])
    rows = []

    # float32 points: rot.transform vs numpy matmul vs the Rust path.
    p32 = rng.normal(scale=30, size=(n_pts, 3)).astype(np.float32)
    o32 = np.empty_like(p32)
    m32 = m.T.astype(np.float32)
    t32 = t.astype(np.float32)

    def numpy32():
        np.matmul(p32, m32, out=o32)
        np.add(o32, t32, out=o32)

    t_np32 = best(numpy32, reps)
    t_rot32 = best(lambda: rot.transform(p32, r, t, out=o32, device="cpu"), reps)
    t_rust32 = _rot._rust_transform_seconds(p32, r, reps)
    mp = n_pts / 1e6
    rows.append((f"transform f32, {n_pts:.0e} points", t_rot32, "numpy matmul(out=) + t", t_np32))
    rows.append((f"transform f32, {n_pts:.0e} points", t_rot32, "Rust CPU path (rotgpu, no Python)", t_rust32))

    # float64 points: rot.transform vs scipy apply (+ t).
    p64 = p32.astype(np.float64)
    o64 = np.empty_like(p64)
    s = SR.from_quat(r.as_quat())
    t_sp64 = best(lambda: s.apply(p64) + t, max(2, reps // 2))
    t_rot64 = best(lambda: rot.transform(p64, r, t, out=o64, device="cpu"), reps)
    rows.append((f"transform f64, {n_pts:.0e} points", t_rot64, "scipy Rotation.apply + t", t_sp64))
    del p32, o32, p64, o64

    # Stacks of rotations.
    q = rng.normal(size=(n_rot, 4))
    rs, ss = rot.Rotation.from_quat(q), SR.from_quat(q)
    q2 = rng.normal(size=(n_rot, 4))
    rs2, ss2 = rot.Rotation.from_quat(q2), SR.from_quat(q2)
    v = rng.normal(size=(n_rot, 3))
    for name, fr, fs in [
        ("from_quat", lambda: rot.Rotation.from_quat(q), lambda: SR.from_quat(q)),
        ("as_matrix", rs.as_matrix, ss.as_matrix),
        ("p * q", lambda: rs * rs2, lambda: ss * ss2),
        ("apply (one vector each)", lambda: rs.apply(v), lambda: ss.apply(v)),
        ("as_euler('zyz')", lambda: rs.as_euler("zyz"), lambda: ss.as_euler("zyz")),
        ("inv", rs.inv, ss.inv),
    ]:
        rows.append((f"Rotation.{name}, {n_rot:.0e}", best(fr, reps), "scipy", best(fs, reps)))

    import scipy

    print(f"numpy {np.__version__}, scipy {scipy.__version__}; best of {reps}\n")
    print("| operation | rot | baseline | baseline time | rot speed-up |")
    print("|---|---|---|---|---|")
    for name, tr, base, tb in rows:
        print(f"| {name} | {tr * 1e3:.1f} ms | {base} | {tb * 1e3:.1f} ms | {tb / tr:.2f}× |")
    print()
    print(f"rot.transform f32: {mp / t_rot32:.0f} M points/s; numpy {mp / t_np32:.0f}; Rust path {mp / t_rust32:.0f}")
    print(f"rot.transform f64: {mp / t_rot64:.0f} M points/s; scipy apply {mp / t_sp64:.0f}")


if __name__ == "__main__":
    main()
