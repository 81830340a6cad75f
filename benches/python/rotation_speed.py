"""rot.Rotation against scipy 1.17 on every constructor and accessor.

    python benches/python/rotation_speed.py              # N = 10^6, 7 rounds
    python benches/python/rotation_speed.py --n 100000 --rounds 3
    python benches/python/rotation_speed.py --only from_quat,as_quat
    RAYON_NUM_THREADS=1 python benches/python/rotation_speed.py --clock cpu

Both libraries run in this one process, interleaved: each round times
every operation once with rot and once with scipy (alternating which goes
first), and the table reports the median over rounds of each time and the
ratio scipy time / rot time (> 1: rot is faster). Before the timed pair,
each operation runs once untimed in both libraries, so neither pays for
the heap the previous operation left. Prints a Markdown table.
OPENBLAS_NUM_THREADS defaults to 1 (see below). `--clock cpu` times the
process's CPU time (all its threads) instead of the wall clock: the work
each call does, blind to waiting for a core on a busy machine (with
RAYON_NUM_THREADS=1, one core's work against scipy's one core).
"""

import argparse
import os
import statistics
import time

# scipy's Rotation calls are single-threaded; OpenBLAS's idle threads
# (numpy's BLAS, loaded with scipy) would otherwise spin beside rot's
# worker pool on a small machine.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np
from scipy.spatial.transform import Rotation as SR

import rot

R = rot.Rotation


def cases(n, rng):
    q = rng.normal(size=(n, 4))
    v = rng.normal(size=(n, 3))
    e = rng.uniform(-1, 1, size=(n, 3))
    m = SR.from_quat(q).as_matrix()
    r, s = R.from_quat(q), SR.from_quat(q)
    r1, s1 = R.from_quat(q[0]), SR.from_quat(q[0])
    return {
        "from_quat": (lambda: R.from_quat(q), lambda: SR.from_quat(q)),
        "from_rotvec": (lambda: R.from_rotvec(v), lambda: SR.from_rotvec(v)),
        "from_matrix": (lambda: R.from_matrix(m), lambda: SR.from_matrix(m)),
        "from_euler": (lambda: R.from_euler("zyx", e), lambda: SR.from_euler("zyx", e)),
        "as_quat": (r.as_quat, s.as_quat),
        "as_matrix": (r.as_matrix, s.as_matrix),
        "as_rotvec": (r.as_rotvec, s.as_rotvec),
        "as_euler": (lambda: r.as_euler("zyx"), lambda: s.as_euler("zyx")),
        "apply (1 rotation, N vectors)": (lambda: r1.apply(v), lambda: s1.apply(v)),
        "apply (N rotations, N vectors)": (lambda: r.apply(v), lambda: s.apply(v)),
        "random": (lambda: R.random(n, rng=1), lambda: SR.random(n, rng=1)),
        "mean": (r.mean, s.mean),
    }


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=10**6)
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--clock", choices=["wall", "cpu"], default="wall")
    ap.add_argument("--only", help="comma-separated operations (default: all)")
    args = ap.parse_args()
    clock = time.perf_counter if args.clock == "wall" else time.process_time
    table = cases(args.n, np.random.default_rng(0))
    if args.only:
        table = {k: table[k] for k in args.only.split(",")}
    times = {k: ([], []) for k in table}
    for k in range(args.rounds):
        for name, (f_rot, f_sp) in table.items():
            order = [(0, f_rot), (1, f_sp)] if k % 2 == 0 else [(1, f_sp), (0, f_rot)]
            # One untimed call of each first, so the heap is this
            # operation's: the one before may have handed memory back to
            # the system (scipy's from_euler does), and the next large
            # allocation, whichever library makes it, then pays for fresh
            # pages (115 page faults for as_quat's 32 MB after it).
            for _, f in order:
                f()
            for which, f in order:
                t = clock()
                f()
                times[name][which].append(clock() - t)
    print(f"N = {args.n}, median of {args.rounds} interleaved rounds, one process, {args.clock} clock\n")
    print("| operation | rot (ms) | scipy (ms) | scipy / rot |")
    print("|---|---:|---:|---:|")
    for name, (tr, ts) in times.items():
        a, b = statistics.median(tr), statistics.median(ts)
        print(f"| {name} | {a * 1e3:.1f} | {b * 1e3:.1f} | {b / a:.2f} |")


if __name__ == "__main__":
    main()
