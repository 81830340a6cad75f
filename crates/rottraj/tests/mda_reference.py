"""MDAnalysis as the independent reference for rottraj's tests.

  read PATH OUT [--lammps]   MDAnalysis' reading of PATH: OUT.f32 (frames x
                             atoms x 3 float32, little-endian, Å) and OUT.json
                             (n_atoms, times in ps, steps, dimensions
                             a b c alpha beta gamma or null).
  write PATH FRAMES ATOMS SEED OUT
                             a trajectory written by MDAnalysis (format from
                             the extension) from seeded coordinates; the
                             coordinates, times, steps and dimensions it was
                             given go to OUT.f32 / OUT.json as above.
  trr SRC OUT [--double] [--drop-x K]
                             SRC (a single-precision TRR) rewritten to OUT
                             frame by frame with struct: every real as a
                             double, and/or frame K's x block removed.
"""

import json
import sys
import warnings

import numpy as np

warnings.filterwarnings("ignore")
import MDAnalysis as mda  # noqa: E402
from MDAnalysis.coordinates.DCD import DCDReader, DCDWriter  # noqa: E402
from MDAnalysis.coordinates.LAMMPS import DCDReader as LammpsDCDReader  # noqa: E402
from MDAnalysis.coordinates.TRR import TRRReader, TRRWriter  # noqa: E402
from MDAnalysis.coordinates.XTC import XTCReader, XTCWriter  # noqa: E402


def dump(out, positions, times, steps, dims):
    np.ascontiguousarray(positions, dtype="<f4").tofile(out + ".f32")
    meta = {
        "n_atoms": int(positions.shape[1]) if positions.ndim == 3 else 0,
        "n_frames": len(times),
        "times": [float(t) for t in times],
        "steps": [int(s) for s in steps],
        "dimensions": [None if d is None else [float(x) for x in d] for d in dims],
    }
    with open(out + ".json", "w") as f:
        json.dump(meta, f)


def read(path, out, lammps):
    gromacs = path.lower().endswith((".xtc", ".trr"))
    if path.lower().endswith(".xtc"):
        r = XTCReader(path)
    elif path.lower().endswith(".trr"):
        r = TRRReader(path)
    else:
        r = (LammpsDCDReader if lammps else DCDReader)(path)
    pos, times, steps, dims = [], [], [], []
    for ts in r:
        pos.append(ts.positions.copy())
        times.append(ts.time)
        steps.append(ts.data.get("step", ts.frame) if gromacs else ts.frame)
        d = ts.dimensions
        dims.append(None if d is None or not np.any(d[:3]) else d.copy())
    positions = np.array(pos, dtype=np.float32).reshape(len(pos), r.n_atoms, 3)
    dump(out, positions, times, steps, dims)


def synthetic(frames, atoms, seed):
    """A chain of 1.5 Å steps that drifts a little each frame."""
    rng = np.random.default_rng(seed)
    steps = rng.normal(size=(atoms, 3))
    steps *= 1.5 / np.linalg.norm(steps, axis=1, keepdims=True)
    chain = 30.0 + np.cumsum(steps, axis=0)
    noise = rng.normal(scale=0.3, size=(frames, atoms, 3))
    return (chain[None] + noise).astype(np.float32)


def write(path, frames, atoms, seed, out):
    coords = synthetic(frames, atoms, seed)
    dims = np.array([61.5, 62.25, 70.0, 80.0, 95.0, 100.0])
    times = [2.5 * i for i in range(frames)]
    steps = [1250 * i for i in range(frames)]
    u = mda.Universe.empty(atoms, trajectory=True)
    if path.lower().endswith(".xtc"):
        w = XTCWriter(path, atoms)
    elif path.lower().endswith(".trr"):
        w = TRRWriter(path, atoms)
    else:
        w = DCDWriter(path, atoms, dt=2.5, nsavc=1250, istart=0)
    for i in range(frames):
        ts = u.trajectory.ts
        ts.positions = coords[i]
        ts.dimensions = dims
        ts.time = times[i]
        ts.data["step"] = steps[i]
        w.write(u)
    w.close()
    dump(out, coords, times, steps, [dims] * frames)


def trr(src, out, double, drop_x):
    """Rewrites the TRR frames of src (GROMACS' layout, single precision)."""
    import struct

    data, at, frames = open(src, "rb").read(), 0, []
    while at < len(data):
        sizes = list(struct.unpack(">13i", data[at + 24 : at + 76]))
        t, lam = struct.unpack(">2f", data[at + 76 : at + 84])
        at += 84
        blocks = []
        for k in (2, 3, 4, 7, 8, 9):
            n = sizes[k] // 4
            blocks.append(struct.unpack(f">{n}f", data[at : at + 4 * n]))
            at += 4 * n
        if len(frames) == drop_x:
            blocks[3], sizes[7] = (), 0
        real = "d" if double else "f"
        sizes = [s * (2 if double else 1) for s in sizes[:10]] + sizes[10:]
        head = data[:24] + struct.pack(">13i", *sizes) + struct.pack(f">2{real}", t, lam)
        body = b"".join(struct.pack(f">{len(b)}{real}", *b) for b in blocks)
        frames.append(head + body)
    open(out, "wb").write(b"".join(frames))


if __name__ == "__main__":
    cmd, args = sys.argv[1], sys.argv[2:]
    if cmd == "read":
        read(args[0], args[1], "--lammps" in args)
    elif cmd == "write":
        write(args[0], int(args[1]), int(args[2]), int(args[3]), args[4])
    elif cmd == "trr":
        drop = int(args[args.index("--drop-x") + 1]) if "--drop-x" in args else -1
        trr(args[0], args[1], "--double" in args, drop)
    else:
        sys.exit(f"unknown command {cmd}")
