"""scipy 1.17 parity: dunders, N-d stacks, Davenport at gimbal lock,
bit-exact pickles, scipy Rotations accepted, against scipy as reference."""

import pickle
import warnings

import numpy as np
import pytest
from scipy.spatial.transform import Rotation as SR

import rot
from rot import Rotation as R

from conftest import TOL, same_rotation_quat


def both(name, *args, **kw):
    return getattr(R, name)(*args, **kw), getattr(SR, name)(*args, **kw)


# ---- dunders ---------------------------------------------------------------


def test_bool_is_always_true_like_scipy():
    for r, s in [both("identity"), both("identity", 0), both("identity", 3)]:
        assert bool(r) is True and bool(s) is True


def test_equality_is_identity_and_rotations_hash():
    a, b = R.identity(), R.identity()
    assert a == a and a != b and (SR.identity() != SR.identity())
    assert len({a, b, a}) == 2
    assert [b, a].index(a) == 1 and a in [b, a] and R.identity() not in [a, b]
    assert hash(a) == hash(a)


def test_iteration_yields_first_axis_like_scipy():
    q = np.random.default_rng(1).normal(size=(5, 4))
    r, s = R.from_quat(q), SR.from_quat(q)
    got = [x.as_quat() for x in r]
    want = [x.as_quat() for x in s]
    np.testing.assert_allclose(got, want, atol=TOL)
    assert all(x.single for x in r)
    with pytest.raises(TypeError):
        iter(R.identity())
    q3 = np.random.default_rng(2).normal(size=(2, 3, 4))
    assert [x.shape for x in R.from_quat(q3)] == [x.shape for x in SR.from_quat(q3)] == [(3,), (3,)]


@pytest.mark.parametrize(
    "index",
    [True, False, 1, -1, slice(1, 4), [0, 2], np.array([True, False, True, False, True]), None],
)
def test_indexing_as_numpy_like_scipy(index):
    q = np.random.default_rng(3).normal(size=(5, 4))
    r, s = R.from_quat(q), SR.from_quat(q)
    got, want = r[index], s[index]
    assert got.shape == want.shape and got.single == want.single
    np.testing.assert_allclose(got.as_quat(), want.as_quat(), atol=TOL)


@pytest.mark.parametrize(
    "shape, index",
    [((2, 3), (1, 2)), ((2, 3), (-1, 0)), ((2, 3, 4), (1, 2, 3)), ((5,), (1,)), ((2, 3), (1, None)),
     ((2, 3), (Ellipsis, 1)), ((2, 3), (slice(None), 1))],
)
def test_nd_indexing_as_numpy(shape, index):
    # scipy refuses tuple indices; numpy's on the quaternions is the
    # reference: a tuple of ints picks one rotation (shape (), single),
    # which was once a stack of one.
    q = np.random.default_rng(5).normal(size=shape + (4,))
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    pick = np.arange(q[..., 0].size).reshape(shape)[index]
    want = q.reshape(-1, 4)[pick]
    for got in (R.from_quat(q)[index], rot.RigidTransform.from_rotation(R.from_quat(q))[index]):
        assert got.shape == pick.shape and got.single == (pick.ndim == 0)
    np.testing.assert_allclose(R.from_quat(q)[index].as_quat(canonical=False), want, atol=TOL)


def test_setitem_drops_leading_unit_dimensions_as_numpy():
    # r[1, 2] is one element; a value of shape (1,) sets it, as numpy's
    # q[1, 2] = np.ones((1, 4)) does (refused once the index was single).
    q = np.random.default_rng(7).normal(size=(2, 3, 4))
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    r, new = R.from_quat(q), R.from_quat(q[0, 0][None])
    r[1, 2] = new
    want = q.copy()
    want[1, 2] = q[0, 0][None]
    np.testing.assert_allclose(r.as_quat(canonical=False), want, atol=TOL)
    with pytest.raises(ValueError):
        r[1, 2] = R.from_quat(q[0, :2])


def test_setitem_from_itself_and_nd():
    q = np.random.default_rng(4).normal(size=(6, 4))
    r = R.from_quat(q)
    before = r.as_quat()
    r[:] = r
    np.testing.assert_array_equal(r.as_quat(), before)
    r[::-1] = r  # reads the whole value before writing
    np.testing.assert_array_equal(r.as_quat(), before[::-1])
    r2, s2 = R.from_quat(q.reshape(2, 3, 4)), SR.from_quat(q.reshape(2, 3, 4))
    r2[0] = R.identity()
    s2[0] = SR.identity()
    np.testing.assert_allclose(r2.as_quat(), s2.as_quat(), atol=TOL)


# ---- N-d stacks --------------------------------------------------------------

SHAPES = [(2, 3), (1, 4), (2, 1, 3)]


@pytest.mark.parametrize("shape", SHAPES)
def test_nd_constructors_and_accessors(shape):
    rng = np.random.default_rng(5)
    q = rng.normal(size=(*shape, 4))
    r, s = R.from_quat(q), SR.from_quat(q)
    assert r.shape == s.shape == shape and len(r) == len(s)
    for m in ["as_quat", "as_matrix", "as_rotvec", "as_mrp", "magnitude"]:
        np.testing.assert_allclose(getattr(r, m)(), getattr(s, m)(), atol=1e-12, err_msg=m)
    np.testing.assert_allclose(r.as_euler("zyx"), s.as_euler("zyx"), atol=1e-10)
    np.testing.assert_allclose(r.as_davenport(np.eye(3), "e"), s.as_davenport(np.eye(3), "e"), atol=1e-10)
    for ctor, arg in [
        ("from_matrix", s.as_matrix()),
        ("from_rotvec", s.as_rotvec()),
        ("from_mrp", s.as_mrp()),
    ]:
        x, y = getattr(R, ctor)(arg), getattr(SR, ctor)(arg)
        assert x.shape == y.shape
        assert same_rotation_quat(x.as_quat().reshape(-1, 4), y.as_quat().reshape(-1, 4), 1e-12)
    e = rng.uniform(-1, 1, size=(*shape, 3))
    x, y = R.from_euler("xyz", e), SR.from_euler("xyz", e)
    assert x.shape == y.shape
    np.testing.assert_allclose(x.as_quat(), y.as_quat(), atol=TOL)
    assert r.inv().shape == shape and (r ** 0.5).shape == shape


def test_nd_identity_random_and_mean():
    assert R.identity(shape=(2, 3)).shape == SR.identity(shape=(2, 3)).shape == (2, 3)
    assert R.identity(shape=4).shape == (4,)
    assert R.random(shape=(3, 2), rng=0).shape == (3, 2)
    r = R.random(shape=(4, 5), rng=1)
    s = SR.from_quat(r.as_quat())
    for axis in [None, 0, 1, -1, (0, 1)]:
        a, b = r.mean(axis=axis), s.mean(axis=axis)
        assert a.shape == b.shape
        assert same_rotation_quat(a.as_quat().reshape(-1, 4), b.as_quat().reshape(-1, 4), 1e-10)
    w = np.random.default_rng(2).random((4, 5))
    assert same_rotation_quat(r.mean(w, axis=0).as_quat(), s.mean(w, axis=0).as_quat(), 1e-10)


@pytest.mark.parametrize("rs, vs", [((2, 3), (3, 3)), ((2, 1), (4, 3)), ((), (2, 5, 3)), ((3,), (3,)), ((4, 1), (1, 3))])
def test_nd_apply_and_compose_broadcast_like_scipy(rs, vs):
    rng = np.random.default_rng(6)
    q = rng.normal(size=(*rs, 4))
    v = rng.normal(size=vs)
    r, s = R.from_quat(q), SR.from_quat(q)
    np.testing.assert_allclose(r.apply(v), s.apply(v), atol=1e-12)
    np.testing.assert_allclose(r.apply(v, inverse=True), s.apply(v, inverse=True), atol=1e-12)
    q2 = rng.normal(size=(*vs[:-1], 4))
    a, b = r * R.from_quat(q2), s * SR.from_quat(q2)
    assert a.shape == b.shape
    np.testing.assert_allclose(a.as_matrix(), b.as_matrix(), atol=1e-12)
    np.testing.assert_array_equal(r.approx_equal(R.from_quat(q2)), s.approx_equal(SR.from_quat(q2)))


@pytest.mark.parametrize("rs", [(), (1,), (1, 1)])
@pytest.mark.parametrize("vs", [(20_001, 3), (3, 7, 3), (3,)])
def test_one_rotation_applied_to_a_stack_like_scipy(rs, vs):
    # Past the one-core threshold (8192 rows) and a block size, and small.
    rng = np.random.default_rng(8)
    q = rng.normal(size=(*rs, 4))
    v = rng.normal(size=vs)
    r, s = R.from_quat(q), SR.from_quat(q)
    for inverse in (False, True):
        a, b = r.apply(v, inverse=inverse), s.apply(v, inverse=inverse)
        assert a.shape == b.shape
        np.testing.assert_allclose(a, b, atol=1e-12, rtol=0)
    # F-ordered and strided vectors give the same rows.
    np.testing.assert_allclose(r.apply(np.asfortranarray(v)), s.apply(v), atol=1e-12, rtol=0)
    w = np.repeat(v, 2, axis=-1)[..., ::2]
    np.testing.assert_allclose(r.apply(w), s.apply(v), atol=1e-12, rtol=0)


def test_concatenate_like_scipy():
    a, b = R.random(shape=(2, 3), rng=0), R.random(shape=(1, 3), rng=1)
    sa, sb = SR.from_quat(a.as_quat()), SR.from_quat(b.as_quat())
    np.testing.assert_allclose(R.concatenate([a, b]).as_quat(), SR.concatenate([sa, sb]).as_quat(), atol=0)
    one = R.identity()
    assert R.concatenate(one).single == SR.concatenate(SR.identity()).single
    assert R.concatenate([one, R.identity(2)]).shape == (3,)


# ---- precision -------------------------------------------------------------


@pytest.mark.parametrize("order", ["extrinsic", "intrinsic"])
@pytest.mark.parametrize("offset", [0.0, 1e-15, 1e-12, 1e-9, 1e-7, 1e-5])
@pytest.mark.parametrize("which", [0, 1])
def test_davenport_exact_at_and_near_lock(order, offset, which):
    axes = np.array([[0, 0, 1], [1, 0, 0], [0, 0.6, 0.8]])
    lam = np.arctan2(np.cross(axes[0], axes[1]) @ axes[2], axes[0] @ axes[2])
    mid = (-lam if order == "extrinsic" else lam - np.pi) + which * np.pi
    ang = np.array([[0.3, mid + offset, 0.5], [1.0, mid - offset, -0.4], [-2.0, mid + offset, 2.5]])
    r = R.from_davenport(axes, order, ang)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        got = r.as_davenport(axes, order)
    back = R.from_davenport(axes, order, got)
    assert np.abs(back.as_matrix() - r.as_matrix()).max() <= 1e-14
    assert np.abs(back.as_quat(canonical=True) - r.as_quat(canonical=True)).max() <= 1e-14
    if offset == 0.0:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            want = SR.from_quat(r.as_quat()).as_davenport(axes, order)
        np.testing.assert_allclose(got, want, atol=1e-12, rtol=0)


def test_euler_and_davenport_agree_at_lock():
    r = R.from_euler("zxz", [[0.4, 0.0, 0.2], [0.4, np.pi, 0.2]])
    e = r.as_euler("zxz", suppress_warnings=True)
    d = r.as_davenport(np.eye(3)[[2, 0, 2]], "e", suppress_warnings=True)
    wrap = lambda a: (a + np.pi) % (2 * np.pi) - np.pi  # noqa: E731
    np.testing.assert_allclose(wrap(d), wrap(e), atol=1e-15)


def test_pickle_is_bit_exact():
    rng = np.random.default_rng(7)
    q = rng.normal(size=(1000, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    for r in [R.from_quat(q), R.from_quat(q[3]), R.from_quat(q.reshape(10, 100, 4)), R.random(50, rng=1)]:
        back = pickle.loads(pickle.dumps(r))
        assert back.shape == r.shape and back.single == r.single
        np.testing.assert_array_equal(back.as_quat(), r.as_quat())


# ---- scipy Rotation objects --------------------------------------------------


def test_scipy_rotations_accepted_and_converted():
    s = SR.random(4, rng=3)
    r = R.from_scipy(s)
    np.testing.assert_array_equal(r.as_quat(), s.as_quat())
    t = r.to_scipy()
    assert isinstance(t, SR)
    np.testing.assert_array_equal(t.as_quat(), r.as_quat())
    assert R.from_scipy(SR.identity()).single
    np.testing.assert_allclose((r * s).as_matrix(), (s * s).as_matrix(), atol=1e-12)
    assert r.approx_equal(s).all()
    p = np.random.default_rng(0).random((10, 3))
    np.testing.assert_allclose(rot.transform(p, s[0]), s[0].apply(p), atol=1e-12)
    x = R.identity(4)
    x[1] = s[1]
    np.testing.assert_allclose(x[1].as_quat(), s[1].as_quat(), atol=0)
    assert R.concatenate([s[0], r[1]]).shape == (2,)


def test_goniometer_factorize_takes_a_scipy_rotation():
    s = SR.from_euler("zyz", [0.3, 0.4, 0.5])
    axes = np.eye(3)[[2, 1, 2]]
    np.testing.assert_array_equal(rot.goniometer.factorize(s, axes), rot.goniometer.factorize(R.from_scipy(s), axes))


def test_scipy_on_the_left_composes_like_rot_on_the_left():
    # scipy's __mul__ declines rot's objects; rot's __rmul__ composes
    # (it was a TypeError, while rot * scipy worked).
    from scipy.spatial.transform import RigidTransform as ST

    rng = np.random.default_rng(6)
    a, b = SR.from_quat(rng.normal(size=(3, 4))), R.from_quat(rng.normal(size=(1, 4)))
    got = a * b
    assert isinstance(got, R) and got.shape == (3,)
    np.testing.assert_allclose(got.as_matrix(), (a * SR.from_quat(b.as_quat())).as_matrix(), atol=TOL)
    ta = ST.from_components(rng.normal(size=3), SR.from_quat(rng.normal(size=4)))
    tb = rot.RigidTransform.from_components(rng.normal(size=3), R.from_quat(rng.normal(size=4)))
    got = ta * tb
    assert isinstance(got, rot.RigidTransform)
    np.testing.assert_allclose(got.as_matrix(), (ta * ST.from_matrix(tb.as_matrix())).as_matrix(), atol=1e-12)
    with pytest.raises(TypeError):
        "x" * b


def test_complex_input_is_refused_like_scipy():
    # numpy's cast dropped the imaginary part with only a ComplexWarning.
    q = np.array([0, 0, 0.6 + 0.5j, 0.8])
    with pytest.raises(ValueError):
        SR.from_quat(q)
    calls = [
        lambda: R.from_quat(q),
        lambda: R.from_rotvec(np.ones(3, complex)),
        lambda: R.from_matrix(np.eye(3, dtype=complex)),
        lambda: R.identity().apply(np.ones(3, complex)),
        lambda: rot.rmsd(np.ones((2, 5, 3), complex)),
        lambda: rot.transform(np.ones((4, 3), complex), R.identity()),
    ]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for call in calls:
            with pytest.raises(ValueError, match="complex"):
                call()


def test_single_results_have_scipys_types():
    # A single rotation's magnitude is numpy's scalar and its reduce
    # indices are arrays of shape (1,), as scipy returns them (they were a
    # Python float and a numpy integer).
    q = [0.1, 0.2, 0.3, 0.9]
    r, s = R.from_quat(q), SR.from_quat(q)
    assert type(r.magnitude()) is type(s.magnitude())
    for sides in ((R.create_group("O"),), (R.create_group("O"), R.create_group("T"))):
        got = r.reduce(*sides, return_indices=True)
        want = s.reduce(*(SR.from_quat(g.as_quat()) for g in sides), return_indices=True)
        for a, b in zip(got[1:], want[1:]):
            assert type(a) is type(b) and np.shape(a) == np.shape(b)


def test_scipys_refusals_of_ambiguous_arguments():
    # Both seeds, or weights not 1-D, were accepted silently.
    for M in (SR, R):
        with pytest.raises(TypeError):
            M.random(2, rng=1, random_state=1)
        with pytest.raises(ValueError, match="1 dimensional"):
            M.align_vectors(np.eye(3), np.eye(3), weights=np.ones((3, 1)))
    assert R.random(2, random_state=1).approx_equal(R.random(2, rng=1)).all()
    assert R.random(2, rng=None, random_state=3).approx_equal(R.random(2, rng=3)).all()
