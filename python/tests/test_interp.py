"""rot.Slerp, rot.RotationSpline, Rotation.create_group and
Rotation.reduce against scipy 1.17."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation as SR
from scipy.spatial.transform import RotationSpline as SSpline
from scipy.spatial.transform import Slerp as SSlerp

import rot
from rot import Rotation as R

from conftest import same_rotation_quat


def keys(n=6, seed=0):
    rng = np.random.default_rng(seed)
    times = np.cumsum(rng.uniform(0.2, 1.5, size=n))
    q = rng.normal(size=(n, 4))
    return times, q


def test_slerp_matches_scipy():
    times, q = keys()
    s, ref = rot.Slerp(times, R.from_quat(q)), SSlerp(times, SR.from_quat(q))
    t = np.linspace(times[0], times[-1], 57)
    assert same_rotation_quat(s(t).as_quat(), ref(t).as_quat(), 1e-12)
    assert s(times[2]).single and s(t.reshape(3, 19)).shape == (3, 19)
    np.testing.assert_array_equal(s.times, times)
    # A scipy Rotation is accepted as the keyframes.
    s2 = rot.Slerp(times, SR.from_quat(q))
    assert same_rotation_quat(s2(t).as_quat(), ref(t).as_quat(), 1e-12)
    with pytest.raises(ValueError):
        s(times[-1] + 1)
    with pytest.raises(ValueError):
        rot.Slerp(times[::-1], R.from_quat(q))
    with pytest.raises(ValueError):
        rot.Slerp(times[:3], R.from_quat(q))


@pytest.mark.parametrize(
    "n, gap, step",
    [(2, 1.0, 0.8), (4, 1.0, 1e-5), (7, 1.0, 0.6), (9, 0.5, 1.5), (12, 2.0, 0.7)],
)
def test_rotation_spline_matches_scipy_between_keyframes(n, gap, step):
    # scipy's end conditions (chord rates at the ends) and its 10-pass
    # solve, from gentle to fast turns between keyframes and near zero.
    rng = np.random.default_rng(n)
    times = np.cumsum(rng.uniform(0.2, 1.0, size=n) * gap)
    rv = np.cumsum(rng.normal(size=(n, 3)) * step, axis=0)
    s, ref = rot.RotationSpline(times, R.from_rotvec(rv)), SSpline(times, SR.from_rotvec(rv))
    t = np.concatenate([times, np.linspace(times[0], times[-1], 201)])
    assert same_rotation_quat(s(t).as_quat(), ref(t).as_quat(), 1e-10)
    for order in (1, 2):
        want = ref(t, order)
        np.testing.assert_allclose(s(t, order), want, rtol=0, atol=1e-10 * (1 + np.abs(want).max()))
    # The rate is scipy's body-frame rate: Rᵀ Ṙ = [ω]×.
    h = 1e-6
    tm = np.linspace(times[0] + 0.01, times[-1] - 0.01, 23)
    d = (s(tm - h).inv() * s(tm + h)).as_rotvec() / (2 * h)
    np.testing.assert_allclose(d, s(tm, 1), atol=1e-6 * (1 + np.abs(d).max()))


def test_rotation_spline_shapes_and_errors():
    rng = np.random.default_rng(1)
    times = np.cumsum(rng.uniform(0.5, 1.5, size=7))
    q = SR.from_rotvec(np.cumsum(rng.uniform(-0.6, 0.6, size=(7, 3)), axis=0)).as_quat()
    s = rot.RotationSpline(times, R.from_quat(q))
    t = np.linspace(times[0], times[-1], 23)
    assert s(times[3]).single and s(t.reshape(23, 1)).shape == (23, 1)
    with pytest.raises(ValueError):
        s(t, 3)


@pytest.mark.parametrize("group", ["I", "O", "T", "C1", "C4", "D2", "D5"])
@pytest.mark.parametrize("axis", ["X", "Y", "Z"])
def test_create_group_matches_scipy(group, axis):
    g, ref = R.create_group(group, axis), SR.create_group(group, axis)
    assert len(g) == len(ref)
    # The same set of rotations (up to order and the sign of q).
    d = np.abs(g.as_quat() @ ref.as_quat().T)
    assert (d.max(axis=1) > 1 - 1e-12).all() and (d.max(axis=0) > 1 - 1e-12).all()
    if group[0] in "CD":
        # Cn and Dn in scipy's order too (the README's table says so).
        assert (np.diag(d) > 1 - 1e-12).all()
    with pytest.raises(ValueError):
        R.create_group("D0")
    with pytest.raises(ValueError):
        R.create_group("C3", "W")


def test_reduce_matches_scipy():
    r = R.random(40, rng=2)
    s = SR.from_quat(r.as_quat())
    for lg, rg in [("O", "O"), (None, "D3"), ("T", None)]:
        left = None if lg is None else R.create_group(lg)
        right = None if rg is None else R.create_group(rg)
        sl = None if lg is None else SR.from_quat(left.as_quat())
        sr = None if rg is None else SR.from_quat(right.as_quat())
        got, li, ri = r.reduce(left, right, return_indices=True)
        want = s.reduce(sl, sr)
        np.testing.assert_allclose(got.magnitude(), want.magnitude(), atol=1e-12)
        assert (li is None) == (lg is None) and (ri is None) == (rg is None)
        # The reduced rotation is l * p * r for the reported indices.
        lq = R.identity() if li is None else None
        for k in range(len(r)):
            a = R.identity() if li is None else left[int(li[k])]
            b = R.identity() if ri is None else right[int(ri[k])]
            assert (a * r[k] * b).approx_equal(got[k], atol=1e-12)
        del lq
    assert r[0].reduce(R.create_group("O")).single
