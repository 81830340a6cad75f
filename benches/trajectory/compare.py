#!/usr/bin/env python3
"""Trajectory jobs of `rot` against their peers, in one run on one machine.

* align + write: `rot superpose --ensemble X.xtc --top X.gro -o Y.xtc`
  against `gmx trjconv -fit rot+trans` and MDAnalysis `AlignTraj` (all
  fitting on the Cα atoms and writing every atom to XTC);
* the frame × frame RMSD matrix of 1,000 frames × 214 Cα: `rot rmsd-matrix
  --npy` against mdtraj (`md.rmsd` row by row, as its docs compute it);
* peak memory (max RSS from /usr/bin/time -v) of the alignment for 100
  and for 10 frames.

The inputs are made from mdanalysistests' real adenylate-kinase files
(47,681 atoms, 10 frames; ROT_MDA_DATA as .ci/run sets it): the 100-frame
trajectory repeats them, each copy turned by a random rotation and jittered,
so that every frame needs its own fit. Times are the best of REPEAT runs,
wall clock, each tool as its own process, with the CPU time (user + system
of all its threads) of that run beside it; ratios are to rot in the same
run, with the load average before and after (on a loaded machine the
wall-clock ratios follow the CPU ones). Usage: python3
benches/trajectory/compare.py [--repeat N]
(build `cargo build --release` first; OMP_WAIT_POLICY=PASSIVE for mdtraj).
"""

import argparse
import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
ROT = ROOT / "target" / "release" / "rot"
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")


def data_dir():
    d = os.environ.get("ROT_MDA_DATA")
    if not d:
        home = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache"))
        found = sorted(p for p in (home / "rot" / "mdanalysistests").glob("mdanalysistests-*") if p.is_dir())
        d = found[-1] / "MDAnalysisTests" / "data" if found else None
    if not d or not (Path(d) / "adk_oplsaa.gro").is_file():
        sys.exit("needs ROT_MDA_DATA with adk_oplsaa.gro and adk_oplsaa.xtc (see .ci/run)")
    return Path(d)


def make_inputs(data, work):
    """X.gro/X.xtc (100 frames), X10.xtc (10 frames), ca.gro/ca1000.xtc."""
    import MDAnalysis as mda
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(20)
    u = mda.Universe(str(data / "adk_oplsaa.gro"), str(data / "adk_oplsaa.xtc"))
    shutil.copy(data / "adk_oplsaa.gro", work / "X.gro")
    base = [(ts.positions.copy(), ts.dimensions.copy()) for ts in u.trajectory]
    ca = u.select_atoms("name CA")
    ca.write(str(work / "ca.gro"))
    with mda.Writer(str(work / "X.xtc"), u.atoms.n_atoms) as w100, \
         mda.Writer(str(work / "X10.xtc"), u.atoms.n_atoms) as w10, \
         mda.Writer(str(work / "ca1000.xtc"), ca.n_atoms) as wca:
        for k in range(1000):
            pos, dims = base[k % len(base)]
            c = pos.mean(axis=0)
            r = Rotation.random(random_state=rng.integers(1 << 31)).as_matrix()
            moved = (pos - c) @ r.T + c + rng.normal(0, 0.3, pos.shape)
            u.atoms.positions = moved.astype(np.float32)
            u.trajectory.ts.dimensions = dims
            u.trajectory.ts.time = 10.0 * k
            if k < 100:
                w100.write(u.atoms)
            if k < 10:
                w10.write(u.atoms)
            wca.write(ca)


def cpu_seconds():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def best(cmd, repeat, stdin=None, cwd=None):
    """The best wall-clock time of `cmd` over `repeat` runs, and the CPU
    time (user + system, all threads) of that run."""
    runs = []
    for _ in range(repeat):
        t, c = time.perf_counter(), cpu_seconds()
        subprocess.run(cmd, input=stdin, cwd=cwd, check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        runs.append((time.perf_counter() - t, cpu_seconds() - c))
    return min(runs)


MDA_ALIGN = """
import sys, time, MDAnalysis as mda
from MDAnalysis.analysis import align
u = mda.Universe(sys.argv[1], sys.argv[2]); ref = mda.Universe(sys.argv[1], sys.argv[2])
t = time.perf_counter()
align.AlignTraj(u, ref, select="name CA", filename=sys.argv[3]).run()
open(sys.argv[4], "a").write(f"{time.perf_counter() - t} ")
"""

MDTRAJ_MATRIX = """
import sys, time, numpy as np, mdtraj as md
t = md.load(sys.argv[2], top=sys.argv[1])
start = time.perf_counter()
t.center_coordinates()
m = np.empty((t.n_frames, t.n_frames), dtype=np.float32)
for i in range(t.n_frames):
    m[i] = md.rmsd(t, t, i, precentered=True)
open(sys.argv[3], "a").write(f"{time.perf_counter() - start} ")
"""


def min_time(path):
    return min(float(x) for x in path.read_text().split())


def max_rss_kb(cmd):
    out = subprocess.run(["/usr/bin/time", "-v"] + cmd, check=True,
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    return int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", out.stderr).group(1))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    if not ROT.is_file():
        sys.exit(f"{ROT} missing: cargo build --release")
    work = Path(tempfile.mkdtemp(prefix="rot-traj-bench-"))
    make_inputs(data_dir(), work)
    load_before = os.getloadavg()
    py = sys.executable
    rot_align = [str(ROT), "superpose", "--ensemble", "X.xtc", "--top", "X.gro",
                 "-o", "Y_rot.xtc", "--device", "cpu"]
    rows = []
    t_rot = best(rot_align, args.repeat, cwd=work)
    rows.append(("align + write XTC, 100 × 47,681 atoms", "rot superpose", t_rot, t_rot))
    if shutil.which("gmx"):
        gmx = ["gmx", "-quiet", "trjconv", "-s", "X.gro", "-f", "X.xtc", "-o", "Y_gmx.xtc",
               "-fit", "rot+trans"]
        t = best(gmx, args.repeat, stdin=b"3\n0\n", cwd=work)
        rows.append(("", "gmx trjconv -fit rot+trans", t, t_rot))
    t = best([py, "-c", MDA_ALIGN, "X.gro", "X.xtc", "Y_mda.xtc", "mda.t"], args.repeat, cwd=work)
    rows.append(("", "MDAnalysis AlignTraj", t, t_rot))
    inner = {"MDAnalysis AlignTraj": min_time(work / "mda.t")}
    rot_m = [str(ROT), "rmsd-matrix", "ca1000.xtc", "--top", "ca.gro", "--npy", "m.npy",
             "--device", "cpu"]
    t_m = best(rot_m, args.repeat, cwd=work)
    rows.append(("RMSD matrix, 1,000 × 214 Cα", "rot rmsd-matrix", t_m, t_m))
    t = best([py, "-c", MDTRAJ_MATRIX, "ca.gro", "ca1000.xtc", "mdtraj.t"], args.repeat, cwd=work)
    rows.append(("", "mdtraj md.rmsd (row by row)", t, t_m))
    inner["mdtraj md.rmsd (row by row)"] = min_time(work / "mdtraj.t")
    load = ", ".join(f"{a[0]:.1f}" for a in (load_before, os.getloadavg()))
    print(f"load average (1 min) before and after the timed runs, {os.cpu_count()} CPUs: {load}\n")
    print(f"| job | tool | wall (best of {args.repeat}) | × rot | CPU (user+sys) | × rot |")
    print("|---|---|---:|---:|---:|---:|")
    for job, tool, (t, c), (bt, bc) in rows:
        print(f"| {job} | {tool} | {t:.3f} s | {t / bt:.2f} | {c:.3f} s | {c / bc:.2f} |")
    print("\nin-process time of the Python peers' call alone (no interpreter start, imports "
          "or topology/trajectory load), best of the same runs:")
    for tool, t in inner.items():
        print(f"  {tool}: {t:.3f} s")
    rss100 = max_rss_kb([str(ROT), "superpose", "--ensemble", str(work / "X.xtc"), "--top",
                         str(work / "X.gro"), "-o", str(work / "Y100.xtc"), "--device", "cpu"])
    rss10 = max_rss_kb([str(ROT), "superpose", "--ensemble", str(work / "X10.xtc"), "--top",
                        str(work / "X.gro"), "-o", str(work / "Y10.xtc"), "--device", "cpu"])
    print(f"\npeak memory (max RSS) of rot superpose -o: 100 frames {rss100 / 1024:.1f} MiB, "
          f"10 frames {rss10 / 1024:.1f} MiB, ratio {rss100 / rss10:.2f}")
    shutil.rmtree(work)


if __name__ == "__main__":
    main()
