"""The forms scipy lacks, against their definitions (ITC B §3.3.1.2 /
rotcore's SPEC), computed independently with numpy and scipy."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation as SR

import rot
from rot import Rotation as R
from conftest import TOL, same_rotation_quat


def axis_angle_ref(q):
    """Unit axis and angle in [0, π] from scipy's rotation vector."""
    v = SR.from_quat(q).as_rotvec()
    th = np.linalg.norm(v, axis=-1)
    ax = np.where(th[..., None] > 0, v / np.where(th > 0, th, 1)[..., None], [0.0, 0.0, 1.0])
    return ax, th


def test_gibbs_is_axis_tan_half_angle(quats):
    q = quats[:-37]  # the edge set holds half-turns, which have no Gibbs vector
    ax, th = axis_angle_ref(q)
    g = R.from_quat(q).as_gibbs()
    np.testing.assert_allclose(g, ax * np.tan(th / 2)[:, None], atol=1e-10, rtol=1e-12)
    assert same_rotation_quat(R.from_gibbs(g).as_quat(), q)
    # (1, 1, 1) is 120° about [111] (ITC B's example).
    np.testing.assert_allclose(R.from_gibbs([1, 1, 1]).magnitude(), 2 * np.pi / 3, atol=TOL)
    with pytest.raises(ValueError, match="index 1"):
        R.from_quat([[0, 0, 0, 1], [0, 0, 1, 0]]).as_gibbs()


def test_gibbs_composition_is_the_rotation_product(rng):
    r1 = rng.normal(size=(100, 3))
    r2 = rng.normal(size=(100, 3))
    got = rot.compose_gibbs(r1, r2)
    # r1 first, then r2: scipy's product r2 * r1.
    want = (SR.from_rotvec(2 * np.arctan(np.linalg.norm(r2, axis=1))[:, None] * r2 / np.linalg.norm(r2, axis=1)[:, None])
            * SR.from_rotvec(2 * np.arctan(np.linalg.norm(r1, axis=1))[:, None] * r1 / np.linalg.norm(r1, axis=1)[:, None]))
    np.testing.assert_allclose(R.from_gibbs(got).as_matrix(), want.as_matrix(), atol=1e-10)
    assert rot.compose_gibbs([1, 1, 1], [0, 0, 0.5]).shape == (3,)
    with pytest.raises(ValueError, match="half-turn"):
        rot.compose_gibbs([1, 0, 0], [1, 0, 0])  # two quarter turns about x


def test_axis_angle(quats, rng):
    ax, th = axis_angle_ref(quats)
    a, t = R.from_quat(quats).as_axis_angle()
    np.testing.assert_allclose(t, th, atol=TOL)
    keep = (th > 1e-6) & (th < np.pi - 1e-6)
    np.testing.assert_allclose(a[keep], ax[keep], atol=1e-10)
    axis = rng.normal(size=(20, 3))
    ang = rng.uniform(-7, 7, size=20)
    want = SR.from_rotvec(axis / np.linalg.norm(axis, axis=1)[:, None] * ang[:, None])
    assert same_rotation_quat(R.from_axis_angle(axis, ang).as_quat(), want.as_quat())
    assert R.from_axis_angle([0, 0, 1], 90, degrees=True).single
    a1, t1 = R.from_axis_angle([0, 0, 1], 90, degrees=True).as_axis_angle(degrees=True)
    np.testing.assert_allclose(a1, [0, 0, 1], atol=TOL)
    assert abs(t1 - 90) < 1e-12
    with pytest.raises(ValueError):
        R.from_axis_angle([0, 0, 0], 1.0)


def test_diffractometer_is_rz_ry_rz(rng):
    ang = rng.uniform(-np.pi, np.pi, size=(200, 3))
    ang[:, 1] = np.abs(ang[:, 1])  # χ in [0, π] as returned
    om, chi, ph = ang.T
    # R = Rz(−ω) Ry(χ) Rz(−φ): extrinsic zyz with (−φ, χ, −ω).
    want = SR.from_euler("zyz", np.stack([-ph, chi, -om], axis=1))
    r = R.from_diffractometer(ang)
    np.testing.assert_allclose(r.as_matrix(), want.as_matrix(), atol=TOL)
    back, locked = r.as_diffractometer(return_lock=True)
    np.testing.assert_allclose(back, ang, atol=1e-10)
    assert not locked.any()
    _, l0 = R.from_diffractometer([0.3, 0.0, 0.2]).as_diffractometer(return_lock=True)
    assert l0 is True


def test_pqr_is_the_diagonal(quats):
    r = R.from_quat(quats)
    d, signs = r.as_pqr()
    np.testing.assert_allclose(d, np.diagonal(r.as_matrix(), axis1=1, axis2=2), atol=TOL)
    # (P, Q, R, S) = 2 (x, y, z, w) of the canonical quaternion (S ≥ 0).
    q = r.as_quat(canonical=True)
    nz = np.abs(q) > 1e-9
    np.testing.assert_array_equal(signs[nz], np.sign(q[nz]))


def test_diamond_s_and_t(quats, rng):
    r = R.from_quat(quats)
    s = r.as_diamond_s()
    t = r.as_diamond_t()
    eye = np.broadcast_to(np.eye(4), s.shape)
    np.testing.assert_allclose(s @ np.swapaxes(s, 1, 2), eye, atol=TOL)
    np.testing.assert_allclose(np.linalg.det(s), -1, atol=TOL)
    np.testing.assert_allclose(np.linalg.det(t), 1, atol=TOL)
    # S·S = diag(R, 1): the homogeneous point rotated.
    ss = s @ s
    np.testing.assert_allclose(ss[:, :3, :3], r.as_matrix(), atol=TOL)
    np.testing.assert_allclose(ss[:, 3, 3], 1, atol=TOL)
    # T(q) p = q·p (Hamilton product, scalar last).
    p = SR.random(rng=rng)
    want = (SR.from_quat(quats) * p).as_quat()
    got = t @ p.as_quat()
    assert same_rotation_quat(got, want)


def test_return_lock_instead_of_warning():
    r = R.from_euler("zyz", [[0.3, 0.0, 0.5], [0.3, 0.4, 0.5]])
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        a, locked = r.as_euler("zyz", return_lock=True)
    np.testing.assert_array_equal(locked, [True, False])
    np.testing.assert_allclose(a[0], [0.8, 0, 0], atol=TOL)


def test_goniometer_factorize_all_solutions(rng):
    r = R.random(50, rng=rng)
    reach = r[r.as_diffractometer()[:, 1] < np.radians(99)]
    for rr, axes in ((r, rot.goniometer.EULERIAN), (reach, rot.goniometer.kappa(50.0))):
        sols = rot.goniometer.factorize(rr, axes)
        for k, s in enumerate(sols):
            assert s.shape[1] == 3 and 1 <= len(s) <= 2
            for t in s:
                # R = R(a3, θ3) R(a2, θ2) R(a1, θ1).
                m = np.eye(3)
                for a, th in zip(axes, t):
                    m = SR.from_rotvec(a / np.linalg.norm(a) * th).as_matrix() @ m
                np.testing.assert_allclose(m, rr[k].as_matrix(), atol=1e-10)
    # The Eulerian cradle gives (φ, χ, ω), both solutions.
    s = rot.goniometer.factorize(R.from_diffractometer([0.1, 0.2, 0.3]), rot.goniometer.EULERIAN)
    assert any(np.allclose(t, [0.3, 0.2, 0.1]) for t in s) and len(s) == 2
    _, locked = rot.goniometer.factorize(R.identity(), rot.goniometer.EULERIAN, return_lock=True)
    assert locked is True
    # Kappa 50° cannot reach χ > 100°.
    with pytest.raises(ValueError):
        rot.goniometer.factorize(R.from_diffractometer([0, np.radians(150), 0]), rot.goniometer.kappa(50.0))
    np.testing.assert_allclose(rot.goniometer.KAPPA[50.0], rot.goniometer.kappa(50.0))
