#!/usr/bin/env python3
"""Reference data for rotcore's scipy-compatible spline, written by scipy.

    python3 crates/rotcore/tests/data/splines.py      # writes splines.txt

``splines.txt`` (read by crates/rotcore/tests/spline.rs), one record a line, fields
separated by ``|``, numbers as Python's repr (shortest round trip):

    C|times|rotation vectors of the keyframes (x y z, flattened)
    E|t|rotation vector|angular rate|angular acceleration

Each C line (a set of keyframes) is followed by its E lines: scipy's
``RotationSpline(times, Rotation.from_rotvec(rv))`` evaluated at every keyframe and at
points between them; the rate and acceleration are scipy's (body frame, ``spline(t, 1)``
and ``spline(t, 2)``). The cases go from gentle turns, where scipy's solve settles in a
few passes, to fast ones, where it stops unsettled after its 10 (``MAX_ITER``), so the
values depend on the pass count and on scipy's stopping rule.
"""
import os
import numpy as np
from scipy.spatial.transform import Rotation, RotationSpline

CASES = [  # (seed, keyframes, time scale, step in rad)
    (1, 5, 1.0, 0.3), (2, 6, 1.0, 0.8), (3, 7, 0.7, 1.2), (4, 8, 1.0, 1.6),
    (5, 5, 0.4, 2.0), (6, 9, 2.0, 0.5), (7, 6, 0.3, 1.0), (8, 10, 1.0, 2.4),
]


def main():
    out = []
    for seed, n, scale, step in CASES:
        rng = np.random.default_rng(seed)
        times = np.cumsum(rng.uniform(0.2, 1.0, size=n) * scale)
        rv = Rotation.from_rotvec(np.cumsum(rng.normal(size=(n, 3)) * step, axis=0)).as_rotvec()
        s = RotationSpline(times, Rotation.from_rotvec(rv))
        out.append("C|" + " ".join(map(repr, times.tolist())) + "|" + " ".join(map(repr, rv.ravel().tolist())))
        t = np.sort(np.concatenate([times, np.linspace(times[0], times[-1], 17)[1:-1]]))
        r, w, a = s(t).as_rotvec(), s(t, 1), s(t, 2)
        for k in range(len(t)):
            out.append("|".join(["E", repr(float(t[k]))] + [" ".join(map(repr, v[k].tolist())) for v in (r, w, a)]))
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "splines.txt")
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")


if __name__ == "__main__":
    main()
