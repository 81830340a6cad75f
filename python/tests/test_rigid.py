"""rot.RigidTransform against scipy 1.17's RigidTransform."""

import pickle

import numpy as np
import pytest
from scipy.spatial.transform import RigidTransform as ST
from scipy.spatial.transform import Rotation as SR

import rot
from rot import RigidTransform as T
from rot import Rotation as R


@pytest.fixture
def pair():
    rng = np.random.default_rng(11)
    q = rng.normal(size=(5, 4))
    t = rng.normal(size=(5, 3))
    return T.from_components(t, R.from_quat(q)), ST.from_components(t, SR.from_quat(q))


def test_constructors_and_accessors_match_scipy(pair):
    a, b = pair
    np.testing.assert_allclose(a.as_matrix(), b.as_matrix(), atol=1e-12)
    np.testing.assert_allclose(a.as_exp_coords(), b.as_exp_coords(), atol=1e-12)
    np.testing.assert_allclose(a.as_dual_quat(), b.as_dual_quat(), atol=1e-12)
    np.testing.assert_allclose(a.as_dual_quat(scalar_first=True), b.as_dual_quat(scalar_first=True), atol=1e-12)
    np.testing.assert_allclose(a.translation, b.translation, atol=0)
    np.testing.assert_allclose(a.rotation.as_matrix(), b.rotation.as_matrix(), atol=1e-12)
    t, r = a.as_components()
    np.testing.assert_allclose(t, b.translation, atol=0)
    for ctor, arg in [
        ("from_matrix", b.as_matrix()),
        ("from_exp_coords", b.as_exp_coords()),
        ("from_dual_quat", b.as_dual_quat()),
        ("from_translation", b.translation),
    ]:
        np.testing.assert_allclose(getattr(T, ctor)(arg).as_matrix(), getattr(ST, ctor)(arg).as_matrix(), atol=1e-12)
    np.testing.assert_allclose(
        T.from_rotation(SR.from_quat(b.rotation.as_quat())).as_matrix(), ST.from_rotation(b.rotation).as_matrix(), atol=1e-12
    )
    assert T.identity().single and T.identity(3).shape == (3,) and T.identity(shape=(2, 2)).shape == (2, 2)
    np.testing.assert_allclose(T.identity(2).as_matrix(), ST.identity(2).as_matrix())


def test_operations_match_scipy(pair):
    a, b = pair
    v = np.random.default_rng(1).normal(size=(5, 3))
    np.testing.assert_allclose(a.apply(v), b.apply(v), atol=1e-12)
    np.testing.assert_allclose(a.apply(v, inverse=True), b.apply(v, inverse=True), atol=1e-12)
    np.testing.assert_allclose(a[0].apply(v), b[0].apply(v), atol=1e-12)
    np.testing.assert_allclose(a.inv().as_matrix(), b.inv().as_matrix(), atol=1e-12)
    np.testing.assert_allclose((a * a[::-1]).as_matrix(), (b * b[::-1]).as_matrix(), atol=1e-12)
    # scipy's fractional power strays ~3e-8 from exp(0.3 log T); ours is
    # exact to rounding there.
    np.testing.assert_allclose((a ** 0.3).as_matrix(), (b ** 0.3).as_matrix(), atol=1e-7)
    np.testing.assert_allclose((a ** 0.3).as_exp_coords(), 0.3 * a.as_exp_coords(), atol=1e-14)
    np.testing.assert_allclose((a ** -1).as_matrix(), b.inv().as_matrix(), atol=1e-12)
    np.testing.assert_allclose(T.concatenate([a, a[0]]).as_matrix(), ST.concatenate([b, b[0]]).as_matrix(), atol=1e-12)
    np.testing.assert_allclose(a.mean().as_matrix(), b.mean().as_matrix(), atol=1e-10)
    w = np.arange(1.0, 6.0)
    np.testing.assert_allclose(a.mean(w).as_matrix(), b.mean(w).as_matrix(), atol=1e-10)
    # A scipy RigidTransform is accepted.
    np.testing.assert_allclose((a * b).as_matrix(), (b * b).as_matrix(), atol=1e-12)


def test_dunders_and_pickle(pair):
    a, _ = pair
    assert bool(a) and bool(T.identity(0)) and len(a) == 5
    assert [x.single for x in a] == [True] * 5
    assert a[np.array([True, False, True, False, False])].shape == (2,)
    a2 = T.identity(5)
    a2[:] = a
    np.testing.assert_array_equal(a2.as_matrix(), a.as_matrix())
    a[:] = a
    back = pickle.loads(pickle.dumps(a))
    np.testing.assert_array_equal(back.as_matrix(), a.as_matrix())
    assert pickle.loads(pickle.dumps(a[1])).single
    with pytest.raises(ValueError):
        T.from_matrix(np.ones((4, 4)))
    with pytest.raises(TypeError):
        T.identity()[0]


def test_nan_in_a_transform_is_a_value_error_not_a_nan_transform():
    # Before: from_translation/from_matrix/from_components kept a NaN
    # translation, `** nan` gave NaN quaternions, and rot.transform's NaN
    # translation was a RuntimeError (the device errors' type).
    r = rot.Rotation.from_euler("z", 30, degrees=True)
    bad_m = np.eye(4)
    bad_m[0, 3] = np.nan
    for make in (
        lambda: rot.RigidTransform.from_translation([np.nan, 0, 0]),
        lambda: rot.RigidTransform.from_translation([[0, 0, 0], [0, np.inf, 0]]),
        lambda: rot.RigidTransform.from_matrix(bad_m),
        lambda: rot.RigidTransform.from_components([0, 0, -np.inf], r),
    ):
        with pytest.raises(ValueError, match="not finite"):
            make()
    t = rot.RigidTransform.from_components([1.0, 2.0, 3.0], r)
    for x in (np.nan, np.inf):
        with pytest.raises(ValueError, match="exponent"):
            t**x
        with pytest.raises(ValueError, match="exponent"):
            r**x
    with pytest.raises(ValueError, match="translation"):
        rot.transform(np.ones((2, 3)), r, [np.nan, 0, 0])
    # Finite values are untouched.
    np.testing.assert_allclose((t**0.5 * t**0.5).as_matrix(), t.as_matrix(), atol=1e-12)
