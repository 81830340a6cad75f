"""Trajectory reading speed: rot.read_xtc / read_dcd against MDAnalysis, in
one process, on the same files.

    python benches/python/trajectory_read.py              # 100 frames × 47,681 atoms
    python benches/python/trajectory_read.py --quick      # 20 frames
    ROT_MDA_DATA=.../MDAnalysisTests/data python ...      # also the real adk_oplsaa.xtc

Both sides produce the same thing, an (F, N, 3) float32 array of every frame
in Å (MDAnalysis: its reader's frames stacked, as
``u.trajectory.timeseries(order="fac")`` does). Each figure is the best of
several repetitions (wall time); the ratio is MDAnalysis' time over rot's
from this same run. The synthetic files are written by rot (a chain of
1.5 Å steps that drifts between frames, ADK-sized). Prints a Markdown table.
"""

import argparse
import os
import pathlib
import tempfile
import time
import warnings

import numpy as np

import rot
from bench import best  # the same best-of-n timer as the other benchmarks

warnings.filterwarnings("ignore")
from MDAnalysis.coordinates.DCD import DCDReader  # noqa: E402
from MDAnalysis.coordinates.XTC import XTCReader  # noqa: E402


def mda_all(path):
    r = (XTCReader if str(path).endswith(".xtc") else DCDReader)(str(path))
    out = np.empty((r.n_frames, r.n_atoms, 3), np.float32)
    for i, ts in enumerate(r):
        out[i] = ts.positions
    return out


def chain(frames, atoms, seed=7):
    rng = np.random.default_rng(seed)
    step = rng.normal(size=(atoms, 3))
    step *= 1.5 / np.linalg.norm(step, axis=1, keepdims=True)
    base = 40.0 + np.cumsum(step, axis=0)
    return (base + rng.normal(scale=0.3, size=(frames, atoms, 3))).astype(np.float32)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--reps", type=int, default=5)
    args = ap.parse_args()
    frames = 20 if args.quick else 100
    tmp = pathlib.Path(tempfile.mkdtemp(prefix="rot-traj-bench-"))
    data = chain(frames, 47_681)
    cases = []
    for ext in ("xtc", "dcd"):
        p = tmp / f"synthetic.{ext}"
        getattr(rot, f"write_{ext}")(p, data)
        cases.append((f"synthetic {ext.upper()}", p, getattr(rot, f"read_{ext}")))
    real = pathlib.Path(os.environ.get("ROT_MDA_DATA", "/nonexistent")) / "adk_oplsaa.xtc"
    if real.is_file():
        cases.append(("adk_oplsaa.xtc (real)", real, rot.read_xtc))

    print("| file | frames × atoms | rot (s) | MDAnalysis (s) | MDAnalysis / rot | rot frames/s |")
    print("|---|---|---|---|---|---|")
    for name, path, read in cases:
        ours = read(path)[0]
        theirs = mda_all(path)
        assert np.array_equal(ours, theirs), name
        t_rot = best(lambda: read(path), args.reps)
        t_mda = best(lambda: mda_all(path), args.reps)
        f, n = ours.shape[:2]
        print(f"| {name} | {f} × {n} | {t_rot:.3f} | {t_mda:.3f} | {t_mda / t_rot:.2f}× | {f / t_rot:.0f} |")
    for p in tmp.iterdir():
        p.unlink()
    tmp.rmdir()


if __name__ == "__main__":
    main()
