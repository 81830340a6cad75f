"""rot — rotations for crystallography, structural biology and MD analysis.

Every rotation form of International Tables for Crystallography Vol. B
§3.3.1.2 (R. Diamond) from the Rust crates ``rotcore`` and ``rotgpu``:

* :class:`Rotation` — a stand-in for ``scipy.spatial.transform.Rotation``
  (same names, arguments and conventions), plus the forms scipy lacks.

Conventions: active rotations, right-handed axes, quaternions scalar last,
``p * q`` applies ``q`` first.
"""

from ._rot import Rotation

__all__ = ["Rotation"]
