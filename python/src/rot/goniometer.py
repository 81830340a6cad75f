"""Goniometer factorisation: the angles about designated axes that reach a
rotation (rotcore's closed form, every solution).

``axes`` are the rows of a ``(3, 3)`` array **in the order applied** (the
first is the axis nearest the crystal): ``R = R(a3, θ3) R(a2, θ2) R(a1, θ1)``.
"""

import numpy as np

from ._rot import factorize, kappa_axes

#: An Eulerian cradle, rows in the order applied: φ about −Z, χ about +Y,
#: ω about −Z — ``Rotation.from_diffractometer``'s geometry, so
#: ``factorize(r, EULERIAN)`` gives ``(φ, χ, ω)`` triples.
EULERIAN = np.array([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]])


def kappa(alpha=50.0, degrees=True):
    """The axes ``(φ, κ, ω)`` (rows, the order applied) of a kappa
    goniometer whose κ axis is tilted by ``alpha`` from the ω axis
    (ω about −Z, κ tilted towards +Y, φ about −Z at κ = 0). Reaches
    Eulerian χ up to ``2·alpha``."""
    return kappa_axes(alpha, degrees)


#: Common kappa geometries by their tilt α.
KAPPA = {50.0: kappa(50.0), 60.0: kappa(60.0)}

__all__ = ["EULERIAN", "KAPPA", "factorize", "kappa"]
