"""rot — rotations for crystallography, structural biology and MD analysis.

Built from the Rust crates ``rotcore`` (every rotation form of International
Tables for Crystallography Vol. B §3.3.1.2, after R. Diamond) and ``rotgpu``
(bulk transforms on the CPU and the GPU).

* :class:`Rotation` — a stand-in for ``scipy.spatial.transform.Rotation``
  (same names, arguments and conventions) plus the forms scipy lacks
  (Gibbs vector, axis–angle, diffractometer ω/χ/φ, (p, q, r), Diamond's S
  and T).
* :func:`transform` — ``R·p + t`` on float32/float64 coordinate arrays in
  place, GIL released, CPU or GPU.
* :func:`superpose`, :func:`align`, :func:`rmsd`, :func:`rmsd_matrix` —
  least-squares superposition of coordinate sets and trajectories.
* :mod:`rot.goniometer` — factorisation about designated axes.
* :mod:`rot.dask` — the same on Dask arrays (laptop, LocalCluster, cluster).

Conventions: active rotations, right-handed axes, quaternions scalar last
``(x, y, z, w)``, ``p * q`` applies ``q`` first.
"""

from ._rot import (
    Rotation,
    align,
    compose_gibbs,
    rmsd,
    rmsd_matrix,
    superpose,
    transform,
)
from . import goniometer

__all__ = [
    "Rotation",
    "align",
    "compose_gibbs",
    "goniometer",
    "rmsd",
    "rmsd_matrix",
    "superpose",
    "transform",
]
