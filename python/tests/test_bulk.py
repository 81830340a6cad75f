"""rot.transform, superpose, align and rmsd_matrix against numpy references
(matrix products in float64, Kabsch by SVD)."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation as SR

import rot
from rot import Rotation as R


def kabsch(moving, fixed, w=None):
    """Reference: weighted Kabsch by numpy's SVD → (R, t, rmsd)."""
    w = np.ones(len(moving)) if w is None else np.asarray(w, float)
    cm = (w[:, None] * moving).sum(0) / w.sum()
    cf = (w[:, None] * fixed).sum(0) / w.sum()
    h = ((moving - cm) * w[:, None]).T @ (fixed - cf)
    u, _, vt = np.linalg.svd(h)
    d = np.sign(np.linalg.det(vt.T @ u.T))
    r = vt.T @ np.diag([1, 1, d]) @ u.T
    t = cf - r @ cm
    rmsd = np.sqrt((w * ((moving @ r.T + t - fixed) ** 2).sum(1)).sum() / w.sum())
    return r, t, rmsd


@pytest.fixture
def cloud(rng):
    return rng.normal(scale=20, size=(5000, 3)) + [100, -50, 30]


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
@pytest.mark.parametrize("device", ["cpu", "auto"])
def test_transform_matches_numpy(cloud, rng, dtype, device):
    pts = cloud.astype(dtype)
    r = R.random(rng=rng)
    t = np.array([1.5, -2.0, 3.0])
    got = rot.transform(pts, r, t, device=device)
    assert got.dtype == dtype and got.shape == pts.shape
    want = pts.astype(np.float64) @ r.as_matrix().T + t
    # f32: a few ulps of the coordinates' size; f64: a few ulps too.
    eps = np.finfo(dtype).eps
    scale = np.abs(pts).sum(axis=1, keepdims=True) + np.abs(t)
    assert (np.abs(got - want) <= 4 * eps * scale).all()


def test_transform_gpu_matches_numpy(cloud, rng):
    """The GPU path (lavapipe under CI): f32 within rotgpu's bound."""
    pts = cloud.astype(np.float32)
    r = R.random(rng=rng)
    got = rot.transform(pts, r, [1.0, 2.0, 3.0], device="gpu")
    want = pts.astype(np.float64) @ r.as_matrix().T + [1.0, 2.0, 3.0]
    scale = np.abs(pts).sum(axis=1, keepdims=True) + 3
    assert (np.abs(got - want) <= 4 * np.finfo(np.float32).eps * scale).all()


def test_transform_out_in_place_and_frames(cloud, rng):
    pts = np.ascontiguousarray(cloud)
    r = R.random(rng=rng)
    out = np.empty_like(pts)
    res = rot.transform(pts, r, out=out)
    assert res is out
    np.testing.assert_allclose(out, pts @ r.as_matrix().T, atol=1e-12)
    # In place: out is the input.
    work = pts.copy()
    assert rot.transform(work, r, out=work) is work
    np.testing.assert_allclose(work, out, atol=0)
    # (F, N, 3) with one rotation and translation per frame.
    frames = np.stack([pts[:100]] * 4)
    rs = R.random(4, rng=rng)
    ts = rng.normal(size=(4, 3))
    got = rot.transform(frames, rs, ts)
    for f in range(4):
        np.testing.assert_allclose(got[f], frames[f] @ rs[f].as_matrix().T + ts[f], atol=1e-12)
    # One rotation for all frames; a scipy Rotation is accepted too.
    got = rot.transform(frames, SR.from_quat(rs[1].as_quat()))
    np.testing.assert_allclose(got[3], frames[3] @ rs[1].as_matrix().T, atol=1e-12)


def test_transform_converts_or_refuses(cloud, rng):
    r = R.random(rng=rng)
    # Non-contiguous float64 and integer input are converted once.
    strided = np.asfortranarray(cloud)
    np.testing.assert_allclose(rot.transform(strided, r), cloud @ r.as_matrix().T, atol=1e-12)
    ints = np.arange(30).reshape(10, 3)
    assert rot.transform(ints, r).dtype == np.float64
    with pytest.raises(ValueError, match=r"\(N, 3\)"):
        rot.transform(np.zeros((10, 4)), r)
    with pytest.raises(ValueError, match="float32"):
        rot.transform(cloud.astype(np.float32), r, out=np.empty((5000, 3)))
    with pytest.raises(ValueError, match="C-contiguous"):
        rot.transform(cloud, r, out=np.empty((3, 5000)).T)
    with pytest.raises(ValueError, match="frames"):
        rot.transform(np.zeros((4, 10, 3)), R.random(3, rng=rng))
    with pytest.raises(ValueError, match="device"):
        rot.transform(cloud, r, device="tpu")
    with pytest.raises(TypeError):
        rot.transform(cloud, "not a rotation")


def test_superpose_matches_kabsch(cloud, rng):
    r0 = R.random(rng=rng)
    fixed = r0.apply(cloud) + [4, 5, 6] + rng.normal(scale=0.5, size=cloud.shape)
    w = rng.uniform(0.5, 2, size=len(cloud))
    for weights in (None, w):
        rr, t, rmsd = rot.superpose(cloud, fixed, weights)
        m, tt, rm = kabsch(cloud, fixed, weights)
        np.testing.assert_allclose(rr.as_matrix(), m, atol=1e-10)
        np.testing.assert_allclose(t, tt, atol=1e-8)
        assert abs(rmsd - rm) < 1e-10
        # R·moving + t ≈ fixed
        np.testing.assert_allclose(rr.apply(cloud) + t, fixed, atol=5)
    with pytest.raises(ValueError):
        rot.superpose(cloud, fixed[:10])
    with pytest.raises(ValueError, match="weight"):
        rot.superpose(cloud, fixed, -w)


def test_superpose_refuses_sets_that_do_not_determine_a_rotation(rng):
    def flat(p, w=None):
        # Independent reference: the second singular value of the centred
        # points of non-zero weight, relative to their RMS extent.
        q = p if w is None else p[w != 0]
        if len(q) < 3:
            return True
        s = np.linalg.svd(q - q.mean(axis=0), compute_uv=False)
        return np.sqrt((s[1:] ** 2).sum()) <= 1e-3 * np.sqrt((s**2).sum())

    line = np.outer(rng.normal(size=8), rng.normal(size=3)) + rng.normal(size=3)
    plane = rng.normal(size=(8, 3))
    cases = [
        (rng.normal(size=(2, 3)), None, "only 2 points"),
        (line, None, "the 8 points are \\(nearly\\) collinear"),
        (line + rng.normal(scale=1e-6, size=line.shape), None, "collinear"),
        (plane[:3], np.array([1.0, 2.0, 0.0]), "only 2 points"),
        (line + rng.normal(scale=0.1, size=line.shape), None, None),
        (plane, None, None),
    ]
    other = rng.normal(size=(8, 3))
    for p, w, err in cases:
        assert flat(p, w) == (err is not None)
        q = other[: len(p)]
        for moving, fixed, which in ((p, q, "moving"), (q, p, "fixed")):
            if err is None:
                rot.superpose(moving, fixed, w)
                continue
            named = which if not flat(q, w) else "moving"  # (moving is checked first)
            with pytest.raises(ValueError, match=f"cannot fit `{named}`: .*{err}.*allow_degenerate"):
                rot.superpose(moving, fixed, w)
            # allow_degenerate fits anyway: the least-squares RMSD is still Kabsch's.
            _, _, rmsd = rot.superpose(moving, fixed, w, allow_degenerate=True)
            assert abs(rmsd - kabsch(moving, fixed, w)[2]) < 1e-9


def test_align_and_rmsd_refuse_a_reference_that_determines_no_rotation(rng):
    # The one determinacy rule of rot.superpose and the CLI, on the
    # reference of a trajectory (before, any rotation was returned).
    line = np.outer(rng.normal(size=8), rng.normal(size=3)) + rng.normal(size=3)
    frames = np.stack([line, line @ SR.random(random_state=1).as_matrix().T])
    for f in (rot.align, rot.rmsd):
        with pytest.raises(ValueError, match="cannot fit `reference`: .*collinear.*allow_degenerate"):
            f(frames)
        with pytest.raises(ValueError, match="only 2 points"):
            f(frames[:, :2])
        with pytest.raises(ValueError, match="only 2 points"):
            f(frames, weights=np.r_[1.0, 1.0, np.zeros(6)])
        f(frames, allow_degenerate=True)  # fits anyway
    # A NaN is named as such, with no advice to fit anyway.
    bad = rng.normal(size=(50, 3))
    bad[7, 1] = np.nan
    with pytest.raises(ValueError, match="entry 7 contains a NaN") as e:
        rot.superpose(bad, rng.normal(size=(50, 3)))
    assert "allow_degenerate" not in str(e.value)


@pytest.mark.parametrize("scale", [1e-320, 1e-200, 1e-30, 3.0, 1e30, 1e150, 1e300])
def test_weights_of_any_scale_fit_alike(rng, scale):
    # Uniform or not, weights times any factor give the reference fit
    # (before: 1e-200 gave a half-turn and RMSD 9.8, 1e300 a NaN).
    a = rng.normal(scale=5, size=(50, 3))
    b = a @ SR.from_euler("z", 90, degrees=True).as_matrix().T + rng.normal(scale=0.1, size=(50, 3))
    shape = 0.5 + rng.random(50)
    w = shape * scale
    r, _, want = kabsch(a, b, w / w.max())
    got_r, _, got = rot.superpose(a, b, w)
    assert abs(got - want) < 1e-9 * want
    assert np.abs(got_r.as_matrix() - r).max() < 1e-9
    frames = np.stack([b, a])
    assert abs(rot.rmsd(frames, 0, w)[1] - want) < 1e-9 * want
    assert abs(rot.align(frames, 0, w)[1][1] - want) < 1e-9 * want
    assert abs(rot.rmsd_matrix(frames, w)[0, 1] - want) < 1e-9 * want


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_align_and_rmsd_matrix(rng, dtype):
    base = rng.normal(scale=10, size=(300, 3))
    frames = np.stack(
        [SR.random(rng=rng).apply(base + rng.normal(scale=0.3, size=base.shape)) + rng.normal(size=3) for _ in range(12)]
    ).astype(dtype)
    aligned, rmsds = rot.align(frames)
    assert aligned.dtype == dtype and aligned.shape == frames.shape and rmsds.shape == (12,)
    f64 = frames.astype(np.float64)
    for k in range(12):
        m, t, rm = kabsch(f64[k], f64[0])
        # float32 runs through rotgpu's batch (f32 sums in f64 blocks).
        tol = 1e-10 if dtype == np.float64 else 1e-3
        rtol = 1e-9 if dtype == np.float64 else 1e-4
        np.testing.assert_allclose(aligned[k], f64[k] @ m.T + t, atol=tol)
        assert abs(rmsds[k] - rm) < rtol
    assert rmsds[0] < rtol
    # reference as an array and as a negative index
    a2, r2 = rot.align(frames, f64[3])
    a3, r3 = rot.align(frames, -9)
    np.testing.assert_allclose(r2, r3, atol=1e-12)
    mat = rot.rmsd_matrix(frames)
    assert mat.shape == (12, 12)
    np.testing.assert_allclose(mat, mat.T, atol=0)
    np.testing.assert_allclose(np.diag(mat), 0, atol=1e-6)
    for i, j in [(0, 5), (3, 11), (7, 2)]:
        assert abs(mat[i, j] - kabsch(f64[i], f64[j])[2]) < rtol
    np.testing.assert_allclose(mat[:, 0], rmsds, atol=rtol)
    with pytest.raises(ValueError):
        rot.align(frames, 12)
    with pytest.raises(ValueError):
        rot.align(frames[0])


def _trajectory(rng, frames=10, atoms=400, dtype=np.float64):
    base = rng.normal(scale=10, size=(atoms, 3)) + [50, -20, 300]
    return np.stack(
        [SR.random(rng=rng).apply(base + rng.normal(scale=0.2 * k, size=base.shape)) + rng.normal(size=3) for k in range(frames)]
    ).astype(dtype)


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_rmsd_matches_svd_without_moving_anything(rng, dtype):
    frames = _trajectory(rng, dtype=dtype)
    before = frames.copy()
    w = rng.uniform(0.5, 2, size=frames.shape[1])
    f64 = frames.astype(np.float64)
    tol = 1e-9 if dtype == np.float64 else 2e-5
    for weights in (None, w):
        for reference in (0, 4, -1, f64[2]):
            got = rot.rmsd(frames, reference, weights)
            ref = f64[reference] if isinstance(reference, int) else reference
            want = [kabsch(f64[k], ref, weights)[2] for k in range(len(frames))]
            assert got.shape == (len(frames),) and got.dtype == np.float64
            np.testing.assert_allclose(got, want, atol=tol)
            # the same numbers as align's, which does move the frames
            np.testing.assert_allclose(rot.align(frames, reference, weights)[1], got, atol=tol)
    np.testing.assert_array_equal(frames, before)
    assert rot.rmsd(frames, device="cpu")[0] < tol


def _misaligned(a):
    """A copy of ``a`` whose buffer starts one byte past an aligned one
    (numpy's ALIGNED flag unset), as Dask may unpickle it."""
    raw = np.zeros(a.nbytes + 1, np.uint8)
    out = np.frombuffer(raw.data, dtype=a.dtype, count=a.size, offset=1).reshape(a.shape)
    out[...] = a
    return out


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_bulk_inputs_read_in_place_or_converted(rng, dtype):
    """Arrays used in place (C-contiguous, aligned, float32/float64) and
    every layout that is converted first (Fortran order, strided,
    byte-swapped, misaligned, read-only, integer) give the same results,
    and align leaves its input as it was (it writes a new array)."""
    frames = _trajectory(rng, frames=6, atoms=80, dtype=dtype)
    aligned, rmsds = rot.align(frames)
    rmsd = rot.rmsd(frames)
    pair = rot.superpose(frames[1].astype(np.float64), frames[0].astype(np.float64))
    readonly = frames.copy()
    readonly.flags.writeable = False
    layouts = [
        np.asfortranarray(frames),
        np.repeat(frames, 2, axis=1)[:, ::2],
        frames.astype(frames.dtype.newbyteorder(">")),
        _misaligned(frames),
        readonly,
    ]
    for other in layouts:
        before = np.array(other, copy=True)
        a, r = rot.align(other)
        assert a.dtype == dtype and a.flags.c_contiguous and not np.shares_memory(a, other)
        np.testing.assert_array_equal(a, aligned)
        np.testing.assert_array_equal(r, rmsds)
        np.testing.assert_array_equal(rot.rmsd(other), rmsd)
        np.testing.assert_array_equal(other, before)
        q, t, d = rot.superpose(other[1], other[0])
        assert d == pytest.approx(pair[2], abs=1e-9 if dtype == np.float64 else 1e-5)
    # Integer coordinates go to float64.
    ints = np.rint(frames * 10).astype(np.int32)
    a, r = rot.align(ints)
    assert a.dtype == np.float64
    np.testing.assert_allclose(r, rot.rmsd(ints.astype(np.float64)), atol=1e-12)


def test_bulk_device_is_keyword_only_and_checked(rng):
    frames = _trajectory(rng, frames=4, atoms=50)
    for f in (rot.align, rot.rmsd):
        with pytest.raises(TypeError):
            f(frames, 0, None, "cpu")
        with pytest.raises(ValueError, match="unknown device"):
            f(frames, device="tpu")
    with pytest.raises(TypeError):
        rot.rmsd_matrix(frames, None, "cpu")
    with pytest.raises(TypeError):
        rot.superpose(frames[0], frames[1], None, "cpu")
    np.testing.assert_allclose(rot.rmsd_matrix(frames, device="cpu"), rot.rmsd_matrix(frames), atol=0)
    assert rot.superpose(frames[0], frames[1], device="cpu")[2] == rot.superpose(frames[0], frames[1])[2]


def test_gpu_refusals_speak_python(rng):
    # float64 frames and weights run on the CPU only: device="gpu" is a
    # ValueError naming Python's argument (it was a RuntimeError telling
    # the caller to "choose DeviceChoice::Cpu", a Rust name).
    f32 = _trajectory(rng, frames=4, atoms=50)
    for call in (
        lambda: rot.rmsd(f32.astype(np.float64), device="gpu"),
        lambda: rot.align(f32.astype(np.float64), device="gpu"),
        lambda: rot.rmsd_matrix(f32.astype(np.float64), device="gpu"),
        lambda: rot.rmsd(f32, 0, np.ones(50), device="gpu"),
    ):
        with pytest.raises(ValueError, match='use device="cpu" or "auto"') as e:
            call()
        assert "DeviceChoice" not in str(e.value)


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_bad_frames_are_named(rng, dtype):
    frames = _trajectory(rng, frames=5, atoms=60, dtype=dtype)
    frames[3, 17, 1] = np.nan
    for call in (lambda: rot.align(frames), lambda: rot.rmsd(frames), lambda: rot.rmsd_matrix(frames)):
        with pytest.raises(ValueError, match="frame 3, atom 17"):
            call()
    with pytest.raises(ValueError, match="weight"):
        rot.rmsd(frames[:3], 0, -np.ones(60))
    with pytest.raises(ValueError, match="weights"):
        rot.rmsd(frames[:3], 0, np.ones(59))


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_weighted_rmsd_matrix_matches_svd(rng, dtype):
    frames = _trajectory(rng, frames=7, atoms=120, dtype=dtype)
    w = rng.uniform(0.5, 2, size=120)
    f64 = frames.astype(np.float64)
    m = rot.rmsd_matrix(frames, w)
    tol = 1e-9 if dtype == np.float64 else 2e-5
    for i in range(7):
        for j in range(7):
            assert abs(m[i, j] - kabsch(f64[i], f64[j], w)[2]) < tol


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_the_reference_frame_fits_itself_exactly(rng, dtype):
    # A frame equal to the reference is the identity fit, RMSD exactly 0
    # (it was a rescored f32 sum, about 3e-7 Å), on the CPU.
    frames = _trajectory(rng, frames=5, atoms=300, dtype=dtype)
    for k in (0, 3):
        r = rot.rmsd(frames, k, device="cpu")
        assert r[k] == 0.0 and (np.delete(r, k) > 0.01).all()
    w = rng.uniform(0.5, 2, size=300)
    assert rot.rmsd(frames, 2, w, device="cpu")[2] == 0.0
