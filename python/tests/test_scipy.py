"""rot.Rotation against scipy.spatial.transform.Rotation, to 1e-12 in f64."""

import pickle
import warnings

import numpy as np
import pytest
from scipy.spatial.transform import Rotation as SR

import rot
from rot import Rotation as R
from conftest import EULER_SPECS, TOL, same_rotation_quat


def pair(q):
    return R.from_quat(q), SR.from_quat(q)


# ---- from_* / as_* pairs ------------------------------------------------------


@pytest.mark.parametrize("scalar_first", [False, True])
def test_quat_roundtrip_matches_scipy(quats, scalar_first):
    q = quats * 3.7  # not unit: both normalise
    if scalar_first:
        q = q[:, [3, 0, 1, 2]]
    r = R.from_quat(q, scalar_first=scalar_first)
    s = SR.from_quat(q, scalar_first=scalar_first)
    for canonical in (False, True):
        np.testing.assert_allclose(
            r.as_quat(canonical, scalar_first=scalar_first),
            s.as_quat(canonical, scalar_first=scalar_first),
            atol=TOL,
            rtol=0,
        )


def test_single_and_stack_shapes(quats):
    r = R.from_quat(quats[0])
    assert r.single and r.as_quat().shape == (4,) and r.as_matrix().shape == (3, 3)
    assert r.shape == ()
    s = R.from_quat(quats[:1])
    assert not s.single and len(s) == 1 and s.as_matrix().shape == (1, 3, 3)
    assert s.shape == (1,)


def test_matrix_matches_scipy(quats):
    r, s = pair(quats)
    np.testing.assert_allclose(r.as_matrix(), s.as_matrix(), atol=TOL, rtol=0)
    m = s.as_matrix()
    assert same_rotation_quat(R.from_matrix(m).as_quat(), SR.from_matrix(m).as_quat())
    # One matrix: single.
    assert same_rotation_quat(R.from_matrix(m[3]).as_quat(), SR.from_matrix(m[3]).as_quat())


def test_from_matrix_orthogonalises_like_scipy(rng):
    m = SR.random(50, rng=rng).as_matrix() + rng.normal(scale=1e-3, size=(50, 3, 3))
    assert same_rotation_quat(R.from_matrix(m).as_quat(), SR.from_matrix(m).as_quat())
    # Far from orthogonal but positive determinant: scipy's result too.
    d = np.diag([1.0, 2.0, 3.0])
    assert same_rotation_quat(R.from_matrix(d).as_quat(), SR.from_matrix(d).as_quat())


@pytest.mark.parametrize("degrees", [False, True])
def test_rotvec_matches_scipy(quats, degrees):
    r, s = pair(quats)
    np.testing.assert_allclose(
        r.as_rotvec(degrees=degrees), s.as_rotvec(degrees=degrees), atol=1e-10 if degrees else TOL, rtol=0
    )
    v = s.as_rotvec(degrees=degrees)
    assert same_rotation_quat(
        R.from_rotvec(v, degrees=degrees).as_quat(), SR.from_rotvec(v, degrees=degrees).as_quat()
    )


def test_mrp_matches_scipy(quats):
    r, s = pair(quats[:-20])  # half-turns: the MRP is ±axis, scipy picks one
    np.testing.assert_allclose(r.as_mrp(), s.as_mrp(), atol=TOL, rtol=0)
    p = s.as_mrp()
    assert same_rotation_quat(R.from_mrp(p).as_quat(), SR.from_mrp(p).as_quat())


@pytest.mark.parametrize("seq", EULER_SPECS)
def test_euler_random_matches_scipy(rng, seq):
    angles = rng.uniform(-np.pi, np.pi, size=(200, 3))
    np.testing.assert_allclose(
        R.from_euler(seq, angles).as_quat(), SR.from_euler(seq, angles).as_quat(), atol=TOL, rtol=0
    )
    q = SR.random(200, rng=rng).as_quat()
    r, s = pair(q)
    np.testing.assert_allclose(r.as_euler(seq), s.as_euler(seq), atol=1e-10, rtol=0)


@pytest.mark.parametrize("seq", EULER_SPECS)
def test_euler_gimbal_lock_matches_scipy(seq):
    proper = seq[0].lower() == seq[2].lower()
    mids = [0.0, np.pi] if proper else [np.pi / 2, -np.pi / 2]
    for mid in mids:
        angles = np.array([[0.3, mid, 0.5], [-2.0, mid, 1.1], [0.0, mid, 0.0]])
        s = SR.from_euler(seq, angles)
        r = R.from_euler(seq, angles)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            want = s.as_euler(seq)
        with pytest.warns(UserWarning, match="Gimbal lock"):
            got = r.as_euler(seq)
        np.testing.assert_allclose(got, want, atol=1e-12, rtol=0)
        a, locked = r.as_euler(seq, return_lock=True)
        np.testing.assert_array_equal(a, got)
        assert locked.all()
    # Away from lock: no warning, nothing locked.
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        _, locked = R.from_euler(seq, [0.3, 0.7, 0.5]).as_euler(seq, return_lock=True)
    assert locked is False


def test_euler_shapes_like_scipy():
    for seq, ang in [("z", 0.3), ("z", [0.3]), ("z", [[0.3], [0.4]]), ("xy", [[1, 2]]), ("xyz", [1, 2, 3])]:
        r, s = R.from_euler(seq, ang), SR.from_euler(seq, ang)
        assert r.single == s.single
        np.testing.assert_allclose(r.as_quat(), s.as_quat(), atol=TOL, rtol=0)


def test_euler_degrees_matches_scipy():
    r = R.from_euler("zyz", [30, 45, 60], degrees=True)
    s = SR.from_euler("zyz", [30, 45, 60], degrees=True)
    np.testing.assert_allclose(r.as_quat(), s.as_quat(), atol=TOL, rtol=0)
    np.testing.assert_allclose(r.as_euler("zyz", degrees=True), [30, 45, 60], atol=1e-12)


# ---- operations ---------------------------------------------------------------


def test_apply_matches_scipy(quats, rng):
    r, s = pair(quats)
    v = rng.normal(size=(len(quats), 3))
    for inverse in (False, True):
        np.testing.assert_allclose(r.apply(v, inverse), s.apply(v, inverse), atol=TOL, rtol=0)
        # One rotation, many vectors; many rotations, one vector.
        np.testing.assert_allclose(r[3].apply(v, inverse), s[3].apply(v, inverse), atol=TOL, rtol=0)
        np.testing.assert_allclose(r.apply(v[0], inverse), s.apply(v[0], inverse), atol=TOL, rtol=0)
        assert r[3].apply(v[0]).shape == (3,)


def test_inv_mul_pow_magnitude_match_scipy(quats, rng):
    r, s = pair(quats)
    perm = rng.permutation(len(quats))
    p, sp = pair(quats[perm])
    np.testing.assert_allclose((r * p).as_quat(), (s * sp).as_quat(), atol=TOL, rtol=0)
    np.testing.assert_allclose(r.inv().as_quat(), s.inv().as_quat(), atol=TOL, rtol=0)
    np.testing.assert_allclose(r.magnitude(), s.magnitude(), atol=TOL, rtol=0)
    assert isinstance(r[0].magnitude(), float)
    # scipy's order: p * q applies q first.
    v = rng.normal(size=3)
    np.testing.assert_allclose((r[0] * p[0]).apply(v), r[0].apply(p[0].apply(v)), atol=TOL)
    for n in [0, 1, -1, 2, 0.5, -2.5, 3.25]:
        got = (r**n).as_quat()
        want = (s**n).as_quat()
        assert same_rotation_quat(got, want, 1e-11), n
    # Broadcast: a single rotation against a stack.
    np.testing.assert_allclose((r[2] * p).as_quat(), (s[2] * sp).as_quat(), atol=TOL, rtol=0)


def test_approx_equal_like_scipy(quats):
    r, s = pair(quats)
    t = r * R.from_rotvec([1e-9, 0, 0])
    ts = s * SR.from_rotvec([1e-9, 0, 0])
    np.testing.assert_array_equal(r.approx_equal(t), s.approx_equal(ts))
    np.testing.assert_array_equal(r.approx_equal(t, atol=1e-10), s.approx_equal(ts, atol=1e-10))
    assert r[0].approx_equal(t[0]) is True


def test_identity_concatenate_indexing(quats):
    assert R.identity().single and len(R.identity(4)) == 4
    np.testing.assert_array_equal(R.identity(3).as_quat(), SR.identity(3).as_quat())
    r, s = pair(quats)
    c = R.concatenate([r[0], r[1:4], r])
    assert len(c) == 4 + len(r)
    np.testing.assert_array_equal(c.as_quat()[:4], r.as_quat()[:4])
    for idx in [5, -1, slice(2, 40, 3), slice(None, None, -1), [0, 4, -2], np.arange(len(quats)) % 3 == 0]:
        np.testing.assert_allclose(r[idx].as_quat(), s[idx].as_quat(), atol=TOL, rtol=0)
        assert r[idx].single == s[idx].single
    assert [x.single for x in r[:3]] == [True] * 3
    r2 = R.from_quat(quats)
    r2[1:3] = R.identity()
    np.testing.assert_array_equal(r2[1:3].as_quat(), R.identity(2).as_quat())


def test_equality_and_pickle(quats):
    r = R.from_quat(quats)
    back = pickle.loads(pickle.dumps(r))
    assert isinstance(back, R) and not back.single
    # Pickling is bit-exact; `==` is identity (scipy's), values compare
    # with approx_equal.
    np.testing.assert_array_equal(back.as_quat(), r.as_quat())
    assert back != r and r == r
    assert r[0].approx_equal(back[0]) and not r[0].approx_equal(r[1])
    assert R.from_quat(-quats).approx_equal(r).all()  # q and -q: the same rotation
    one = pickle.loads(pickle.dumps(r[3]))
    assert one.single
    np.testing.assert_array_equal(one.as_quat(), r[3].as_quat())
    # A stack pickles as its quaternions: about 32 bytes a rotation.
    assert len(pickle.dumps(R.identity(10_000))) < 33 * 10_000 + 1000


def test_repr_like_scipy(quats):
    for q in (quats[0], quats[:2]):
        assert repr(R.from_quat(q)) == repr(SR.from_quat(q))


# ---- errors -------------------------------------------------------------------


@pytest.mark.parametrize(
    "call",
    [
        lambda: R.from_quat([0, 0, 0, 0]),
        lambda: R.from_quat([[0, 0, 0, 1], [0, 0, 0, 0]]),
        lambda: R.from_quat([np.nan, 0, 0, 1]),
        lambda: R.from_quat([1, 2, 3]),
        lambda: R.from_matrix(np.diag([1, 1, -1])),
        lambda: R.from_matrix(np.zeros((3, 3))),
        lambda: R.from_matrix(np.eye(2)),
        lambda: R.from_rotvec([1, 2]),
        lambda: R.from_rotvec([np.inf, 0, 0]),
        lambda: R.from_mrp([1, 2]),
        lambda: R.from_euler("xyZ", [1, 2, 3]),
        lambda: R.from_euler("xxz", [1, 2, 3]),
        lambda: R.from_euler("xyzx", [1, 2, 3, 4]),
        lambda: R.from_euler("xyz", [1, 2]),
        lambda: R.from_euler("xyz", [1, np.nan, 3]),
        lambda: R.identity().as_euler("xy"),
        lambda: R.identity(3) * R.identity(2),
        lambda: R.identity(2).apply(np.zeros((3, 3))),
        lambda: R.identity(2).apply(np.zeros((3, 2))),
    ],
)
def test_value_errors_where_scipy_raises(call):
    with pytest.raises(ValueError):
        call()


def test_error_messages_name_the_problem():
    with pytest.raises(ValueError, match="zero-norm.*index 1"):
        R.from_quat([[0, 0, 0, 1], [0, 0, 0, 0]])
    with pytest.raises(ValueError, match="determinant"):
        R.from_matrix(np.diag([1, 1, -1]))
    with pytest.raises(ValueError, match=r"got \(2,\)"):
        R.from_rotvec([1, 2])
    with pytest.raises(TypeError):
        len(R.identity())
    with pytest.raises(TypeError):
        R.identity()[0]
    with pytest.raises(IndexError):
        R.identity(3)[3]
    with pytest.raises(TypeError):
        R()
    # scipy's constructor: Rotation(quat) is from_quat(quat).
    np.testing.assert_array_equal(R([0, 0, 1, 1]).as_quat(), R.from_quat([0, 0, 1, 1]).as_quat())


def test_readme_example():
    q = rot.Rotation.from_euler("zyz", [30, 45, 60], degrees=True).as_quat()
    np.testing.assert_allclose(q, SR.from_euler("zyz", [30, 45, 60], degrees=True).as_quat(), atol=TOL)
