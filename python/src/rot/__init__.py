"""rot — rotations for crystallography, structural biology and MD analysis.

Built from the Rust crates ``rotcore`` (every rotation form of International
Tables for Crystallography Vol. B §3.3.1.2, after R. Diamond) and ``rotgpu``
(bulk transforms on the CPU and the GPU).

* :class:`Rotation` — a stand-in for ``scipy.spatial.transform.Rotation``
  (same names, arguments and conventions) plus the forms scipy lacks
  (Gibbs vector, axis–angle, diffractometer ω/χ/φ, (p, q, r), Diamond's S
  and T).
* :class:`RigidTransform` — scipy's rigid transforms (``R x + t``).
* :class:`Slerp`, :class:`RotationSpline` — scipy's interpolators.
* :func:`transform` — ``R·p + t`` on float32/float64 coordinate arrays in
  place, GIL released, CPU or GPU.
* :func:`superpose`, :func:`align`, :func:`rmsd`, :func:`rmsd_matrix` —
  least-squares superposition of coordinate sets and trajectories.
* :class:`SymOp`, :func:`space_group`, :class:`UnitCell` — crystallographic
  symmetry operators (exact), the operators of the 564 space-group settings
  of cctbx/gemmi by H-M or Hall symbol, and unit-cell orthogonalisation.
* :func:`read_xtc`, :func:`write_xtc`, :func:`read_dcd`, :func:`write_dcd`,
  :func:`read_trr`, :func:`write_trr`
  — MD trajectories as ``(F, N, 3)`` float32 Å frames and times in ps
  (Rust readers, no MDAnalysis needed).
* :mod:`rot.goniometer` — factorisation about designated axes.
* :mod:`rot.dask` — the same on Dask arrays (laptop, LocalCluster, cluster).

Conventions: active rotations, right-handed axes, quaternions scalar last
``(x, y, z, w)``, ``p * q`` applies ``q`` first.
"""

from ._rot import (
    RigidTransform,
    Rotation,
    SymOp,
    UnitCell,
    RotationSpline,
    Slerp,
    align,
    compose_gibbs,
    read_dcd,
    read_trr,
    read_xtc,
    rmsd,
    rmsd_matrix,
    space_group,
    superpose,
    transform,
    write_dcd,
    write_trr,
    write_xtc,
)
from . import goniometer

__all__ = [
    "RigidTransform",
    "Rotation",
    "SymOp",
    "UnitCell",
    "RotationSpline",
    "Slerp",
    "align",
    "compose_gibbs",
    "goniometer",
    "read_dcd",
    "read_trr",
    "read_xtc",
    "rmsd",
    "rmsd_matrix",
    "space_group",
    "superpose",
    "transform",
    "write_dcd",
    "write_trr",
    "write_xtc",
]
