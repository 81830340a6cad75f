"""Davenport angles, random, mean and align_vectors against scipy."""

import os
import warnings

import numpy as np
import pytest
from scipy.spatial.transform import Rotation as SR

from rot import Rotation as R
from conftest import TOL, same_rotation_quat

DAVENPORT_AXES = [
    np.eye(3),
    np.eye(3)[[2, 1, 2]],
    np.array([[0, 0, 1], [1, 0, 0], [0, 0.6, 0.8]]),
    np.array([[0, 0, 1], [1, 0, 0], [0, -0.6, 0.8]]),
    np.array([[0, 0, 1], [1, 0, 0], [0, 0.6, -0.8]]),
    np.array([[1, 1, 0], [-1, 1, 0], [0.3, 0.3, 1]]),  # not unit: normalised
]


@pytest.mark.parametrize("order", ["extrinsic", "intrinsic", "e", "i"])
@pytest.mark.parametrize("k", range(len(DAVENPORT_AXES)))
def test_davenport_matches_scipy(quats, rng, order, k):
    axes = DAVENPORT_AXES[k]
    r, s = R.from_quat(quats[:-37]), SR.from_quat(quats[:-37])  # not the edge set
    np.testing.assert_allclose(r.as_davenport(axes, order), s.as_davenport(axes, order), atol=1e-10, rtol=0)
    ang = rng.uniform(-np.pi, np.pi, size=(50, 3))
    np.testing.assert_allclose(
        R.from_davenport(axes, order, ang).as_quat(), SR.from_davenport(axes, order, ang).as_quat(), atol=TOL, rtol=0
    )


@pytest.mark.parametrize("order", ["extrinsic", "intrinsic"])
def test_davenport_lock_matches_scipy(order):
    axes = DAVENPORT_AXES[2]
    lam = np.arctan2(np.cross(axes[0], axes[1]) @ axes[2], axes[0] @ axes[2])
    mid = -lam if order == "extrinsic" else lam - np.pi
    ang = np.array([[0.3, mid, 0.5], [1.0, mid, -0.4]])
    s = SR.from_davenport(axes, order, ang)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        want = s.as_davenport(axes, order)
    got, locked = R.from_davenport(axes, order, ang).as_davenport(axes, order, return_lock=True)
    assert locked.all()
    # rotcore's three-axis solver takes the middle angle through an arccos,
    # good to ~√ε (2e-8 here) exactly at lock; scipy's atan2 form is exact.
    np.testing.assert_allclose(got, want, atol=1e-7, rtol=0)


def test_davenport_fewer_axes_and_errors():
    for axes, ang in [([0, 0, 2], 1.0), ([[0, 0, 1], [0, 1, 0]], [[1.0, 2.0]])]:
        r, s = R.from_davenport(axes, "e", ang), SR.from_davenport(axes, "e", ang)
        assert r.single == s.single
        np.testing.assert_allclose(r.as_quat(), s.as_quat(), atol=TOL)
    with pytest.raises(ValueError, match="orthogonal"):
        R.from_davenport([[0, 0, 1], [0, 1, 1]], "e", [1.0, 2.0])
    with pytest.raises(ValueError, match="order"):
        R.from_davenport([[0, 0, 1], [0, 1, 0]], "foo", [1.0, 2.0])


def test_random_is_uniform_and_seeded():
    a = R.random(20000, rng=7)
    b = R.random(20000, rng=np.random.default_rng(7))
    np.testing.assert_array_equal(a.as_quat(), b.as_quat())
    assert R.random().single and len(R.random(3)) == 3
    # Haar measure: the angle has density (1 − cos θ)/π, mean π/2 + 2/π.
    theta = a.magnitude()
    assert abs(theta.mean() - (np.pi / 2 + 2 / np.pi)) < 0.02
    # Uniform directions of any fixed vector: mean ≈ 0, second moment I/3.
    v = a.apply([0.0, 0.0, 1.0])
    assert np.abs(v.mean(axis=0)).max() < 0.02
    np.testing.assert_allclose(v.T @ v / len(v), np.eye(3) / 3, atol=0.02)


def test_random_is_haar_by_kolmogorov_smirnov():
    # 10^5 rotations over several random streams (blocks of 16384): the
    # angle's CDF (θ − sin θ)/π and the axis's z uniform on [−1, 1].
    from scipy import stats

    rv = R.random(100_000, rng=11).as_rotvec()
    theta = np.linalg.norm(rv, axis=1)
    assert stats.kstest(theta, lambda t: (t - np.sin(t)) / np.pi).pvalue > 1e-3
    assert stats.kstest(rv[:, 2] / theta, stats.uniform(-1, 2).cdf).pvalue > 1e-3
    q = R.random(100_000, rng=12).as_quat()
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, rtol=0, atol=4e-16)
    # Uniform on S³: each component's square has mean 1/4.
    np.testing.assert_allclose((q**2).mean(axis=0), 0.25, atol=5e-3)


def test_random_stack_does_not_depend_on_the_number_of_cores():
    import subprocess
    import sys

    code = "import rot, sys; sys.stdout.buffer.write(rot.Rotation.random(70_000, rng=5).as_quat().tobytes())"
    env = dict(os.environ, RAYON_NUM_THREADS="1")
    one = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, check=True).stdout
    np.testing.assert_array_equal(np.frombuffer(one).reshape(-1, 4), R.random(70_000, rng=5).as_quat())


def test_mean_matches_scipy(quats, rng):
    r, s = R.from_quat(quats), SR.from_quat(quats)
    # A cluster (a well-determined mean) and a weighted spread.
    c = SR.from_rotvec(rng.normal(scale=0.3, size=(100, 3))) * s[0]
    assert same_rotation_quat(R.from_quat(c.as_quat()).mean().as_quat(), c.mean().as_quat())
    w = rng.uniform(0, 2, size=len(quats))
    assert same_rotation_quat(r.mean(w).as_quat(), s.mean(w).as_quat())
    assert r.mean().single
    with pytest.raises(ValueError, match="not unique"):
        R.from_quat([[0, 0, 0, 1], [1, 0, 0, 0]]).mean()
    with pytest.raises(ValueError):
        r.mean(w[:3])


def test_align_vectors_matches_scipy(rng):
    c = SR.random(rng=rng)
    b = rng.normal(size=(30, 3)) * 3
    a = c.apply(b) + rng.normal(scale=0.1, size=(30, 3))
    w = rng.uniform(0.1, 2, size=30)
    for weights in (None, w):
        x = R.align_vectors(a, b, weights, return_sensitivity=True)
        y = SR.align_vectors(a, b, weights, return_sensitivity=True)
        assert same_rotation_quat(x[0].as_quat(), y[0].as_quat())
        assert abs(x[1] - y[1]) < 1e-12
        np.testing.assert_allclose(x[2], y[2], atol=1e-12, rtol=1e-10)
    w[4] = np.inf  # a primary vector
    x, y = R.align_vectors(a, b, w), SR.align_vectors(a, b, w)
    assert same_rotation_quat(x[0].as_quat(), y[0].as_quat(), 1e-10)
    assert abs(x[1] - y[1]) < 1e-9
    # One pair: the shortest arc, as scipy.
    x, y = R.align_vectors(a[0], b[0]), SR.align_vectors(a[0], b[0])
    assert same_rotation_quat(x[0].as_quat(), y[0].as_quat())
    with pytest.raises(ValueError):
        R.align_vectors(a, b[:3])


def test_davenport_axes_per_rotation_match_scipy(rng):
    # Axes (..., 3, 3): a set per rotation, broadcast against the stack as
    # scipy's N-d path does (scipy's 1-D path takes one set only: compared
    # there row by row).
    sets = np.stack([DAVENPORT_AXES[k % len(DAVENPORT_AXES)] for k in range(8)]).reshape(2, 4, 3, 3)
    ang = rng.uniform(-np.pi, np.pi, size=(2, 4, 3))
    for order in ("e", "i"):
        r, s = R.from_davenport(sets, order, ang), SR.from_davenport(sets, order, ang)
        assert r.shape == s.shape == (2, 4)
        assert same_rotation_quat(r.as_quat(), s.as_quat())
        np.testing.assert_allclose(r.as_davenport(sets, order), s.as_davenport(sets, order), atol=1e-10, rtol=0)
        # One set for a whole (2, 4) stack, and a (4,) row of sets broadcast.
        np.testing.assert_allclose(r.as_davenport(sets[1], order), s.as_davenport(sets[1], order), atol=1e-10, rtol=0)
        flat = R.from_quat(r.as_quat().reshape(8, 4))
        want = [SR.from_quat(q).as_davenport(a, order) for q, a in zip(flat.as_quat(), sets.reshape(8, 3, 3))]
        np.testing.assert_allclose(flat.as_davenport(sets.reshape(8, 3, 3), order), want, atol=1e-10, rtol=0)
        a, locked = r.as_davenport(sets, order, return_lock=True)
        assert a.shape == (2, 4, 3) and locked.shape == (2, 4)
    with pytest.raises(ValueError, match="broadcast"):
        R.from_davenport(sets, "e", ang[:, :3])
    with pytest.raises(ValueError, match="orthogonal"):
        R.from_davenport(np.stack([np.eye(3), [[0, 0, 1], [0, 1, 1], [1, 0, 0]]]), "e", np.zeros((2, 3)))
