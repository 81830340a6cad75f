"""Shared fixtures: random and edge rotations as scipy quaternions."""

import itertools

import numpy as np
import pytest

TOL = 1e-12

# All 24 scipy Euler specs: 12 sequences, lower case (extrinsic) and upper
# case (intrinsic).
SEQUENCES = [
    "".join(p)
    for p in itertools.product("xyz", repeat=3)
    if p[0] != p[1] and p[1] != p[2]
]
EULER_SPECS = SEQUENCES + [s.upper() for s in SEQUENCES]


def edge_quats():
    """Identity, half-turns (axes and diagonals), tiny and near-π angles."""
    rows = [[0, 0, 0, 1]]
    axes = [[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0], [1, 1, 1], [-1, 2, 0.5]]
    for a in axes:
        a = np.asarray(a, float) / np.linalg.norm(a)
        for theta in [np.pi, 1e-9, 1e-15, np.pi - 1e-9, np.pi / 2, -np.pi / 2]:
            rows.append([*(a * np.sin(theta / 2)), np.cos(theta / 2)])
    return np.array(rows)


@pytest.fixture
def rng():
    return np.random.default_rng(20261215)


@pytest.fixture
def quats(rng):
    """500 random unit quaternions (both signs of w) then the edge cases."""
    q = rng.normal(size=(500, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    return np.vstack([q, edge_quats()])


def same_rotation_quat(a, b, tol=TOL):
    """Quaternion arrays equal up to the sign of each row."""
    a = np.atleast_2d(a)
    b = np.atleast_2d(b)
    d = np.minimum(np.abs(a - b).max(axis=1), np.abs(a + b).max(axis=1))
    return d.max() <= tol
