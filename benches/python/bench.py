"""Speed of the Python package against its baselines, all in one run.

    python benches/python/bench.py            # 10^7 points, 10^6 rotations
    python benches/python/bench.py --quick    # 10^6 / 10^5 (a smoke test)
    python benches/python/bench.py --superposition   # only the superposition rows

Each figure is the best of several repetitions (wall time, all cores).
Ratios compare numbers taken in this same run, on this machine:
rot.transform float32 against numpy's ``matmul(pts, R.T, out=)`` and
against the Rust CPU path with no Python in it (rotgpu's transform on
Rust-owned memory); float64 against scipy's ``Rotation.apply``; stack
operations against scipy 1.17; the trajectory superpositions (98 frames
× 3,341 atoms, float32) — ``rot.align``, ``rot.rmsd``, ``rot.rmsd_matrix``
— against numpy's batched SVD (Kabsch) and, when installed, mdtraj's
``superpose``/``rmsd`` (OpenMP set passive, as it must be beside other
threads; with ``--superposition`` OpenBLAS held to one thread, see below)
and MDAnalysis' qcprot kernel. Prints a Markdown table.
"""

import argparse
import os
import sys
import time

os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
# With --superposition, numpy's and scipy's OpenBLAS get one thread: none
# of those rows' peers uses BLAS threads (numpy's batched SVD of 3 × 3
# matrices, mdtraj's OpenMP, qcprot), and OpenBLAS's idle workers spin
# after each BLAS call (the setup's scipy rotations, the SVD baseline),
# beside rot's worker pool on a small machine (as rotation_speed.py
# avoids). The full run keeps them for numpy's matmul baseline.
if "--superposition" in sys.argv:
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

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


def best_alternating(fs, reps):
    """The best of ``reps`` wall times of each of ``fs``, the calls
    alternated (f, g, f, g, …) so that a change of load hits both."""
    ts = [float("inf")] * len(fs)
    for _ in range(reps):
        for i, f in enumerate(fs):
            s = time.perf_counter()
            f()
            ts[i] = min(ts[i], time.perf_counter() - s)
    return ts


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--reps", type=int, default=7)
    ap.add_argument("--superposition", action="store_true", help="only the superposition rows")
    args = ap.parse_args()
    if args.superposition:
        print_rows(superposition_rows(np.random.default_rng(0), args.reps), args.reps)
        return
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

    rows.extend(superposition_rows(rng, reps))
    print_rows(rows, reps)
    print(f"rot.transform f32: {mp / t_rot32:.0f} M points/s; numpy {mp / t_np32:.0f}; Rust path {mp / t_rust32:.0f}")
    print(f"rot.transform f64: {mp / t_rot64:.0f} M points/s; scipy apply {mp / t_sp64:.0f}")


def print_rows(rows, reps):
    import scipy

    print(f"numpy {np.__version__}, scipy {scipy.__version__}; best of {reps}; load average {os.getloadavg()[0]:.1f}\n")
    print("| operation | rot | baseline | baseline time | rot speed-up |")
    print("|---|---|---|---|---|")
    for name, tr, base, tb in rows:
        print(f"| {name} | {tr * 1e3:.2f} ms | {base} | {tb * 1e3:.2f} ms | {tb / tr:.2f}× |")
    print()


def kabsch_batch(frames, ref):
    """numpy reference: every frame's Kabsch fit onto ``ref`` by batched SVD
    → RMSDs (float64)."""
    x = frames - frames.mean(1, keepdims=True)
    y = ref - ref.mean(0)
    h = np.einsum("fni,nj->fij", x, y)
    u, sv, vt = np.linalg.svd(h)
    d = np.sign(np.linalg.det(u @ vt))
    sv[:, 2] *= d
    g = (x**2).sum((1, 2)) + (y**2).sum()
    return np.sqrt(np.maximum(g - 2 * sv.sum(1), 0) / len(ref))


def superposition_rows(rng, reps, frames=98, atoms=3341):
    base = rng.normal(scale=20, size=(atoms, 3))
    # C-ordered float32, as MDAnalysis' timeseries and mdtraj's xyz hold
    # frames (scipy's apply returns F-ordered rows; a strided input would
    # time numpy's copy).
    traj = np.ascontiguousarray(
        np.stack(
            [SR.random(rng=rng).apply(base + rng.normal(scale=0.7, size=base.shape)) + rng.normal(scale=30, size=3) for _ in range(frames)]
        ),
        dtype=np.float32,
    )
    traj64 = traj.astype(np.float64)
    rows = []
    size = f"{frames}×{atoms}"
    # The Rust path (Rotator::cpu() on Rust-owned frames, no Python; in
    # place for align, as a Rust caller holding its frames would),
    # alternated with the Python call.
    t_align = t_rmsd = t_rust_align = t_rust_rmsd = float("inf")
    for _ in range(reps):
        t_align = min(t_align, best(lambda: rot.align(traj, device="cpu"), 1))
        t_rust_align = min(t_rust_align, _rot._rust_superpose_seconds(traj, "align", 1))
        t_rmsd = min(t_rmsd, best(lambda: rot.rmsd(traj, device="cpu"), 1))
        t_rust_rmsd = min(t_rust_rmsd, _rot._rust_superpose_seconds(traj, "rmsd", 1))
    t_mat = best(lambda: rot.rmsd_matrix(traj, device="cpu"), max(2, reps // 2))
    t_np = best(lambda: kabsch_batch(traj64, traj64[0]), reps)
    np.testing.assert_allclose(rot.rmsd(traj), kabsch_batch(traj64, traj64[0]), atol=1e-4)
    rows.append((f"rmsd to frame 0, {size}", t_rmsd, "Rust path (Rotator::rmsd_to_reference, no Python)", t_rust_rmsd))
    rows.append((f"align (moved), {size}", t_align, "Rust path (Rotator::align_trajectory in place, no Python)", t_rust_align))
    rows.append((f"rmsd to frame 0, {size}", t_rmsd, "numpy batched SVD (f64)", t_np))
    rows.append((f"align (moved), {size}", t_align, "numpy batched SVD (f64, not moved)", t_np))
    try:
        import mdtraj

        top = mdtraj.Topology()
        chain = top.add_chain()
        for _ in range(atoms):
            top.add_atom("CA", mdtraj.element.carbon, top.add_residue("ALA", chain))
        t = mdtraj.Trajectory(traj / 10, top)
        t_ours, t_peer = best_alternating([lambda: rot.rmsd(traj, device="cpu"), lambda: mdtraj.rmsd(t, t, 0)], reps)
        rows.append((f"rmsd to frame 0, {size}", t_ours, "mdtraj.rmsd", t_peer))
        t_ours, t_peer = best_alternating([lambda: rot.align(traj, device="cpu"), lambda: t.superpose(t, 0)], reps)
        rows.append((f"align (moved), {size}", t_ours, "mdtraj superpose", t_peer))

        def loop():
            return np.stack([mdtraj.rmsd(t, t, i) for i in range(frames)])

        rows.append((f"rmsd_matrix, {size}", t_mat, "mdtraj.rmsd loop", best(loop, 2)))
    except ImportError:
        pass
    try:
        from MDAnalysis.lib import qcprot

        a, b = traj64[1] - traj64[1].mean(0), traj64[0] - traj64[0].mean(0)
        rot_buf = np.empty(9)

        def qcp():
            for _ in range(100):
                qcprot.CalcRMSDRotationalMatrix(b, a, atoms, rot_buf, None)

        def ours():
            for _ in range(100):
                rot.superpose(a, b)

        t_ours, t_peer = best_alternating([ours, qcp], reps)
        rows.append(("superpose f64 ×100, precentred", t_ours, "MDAnalysis qcprot", t_peer))
    except ImportError:
        pass
    return rows


if __name__ == "__main__":
    main()
