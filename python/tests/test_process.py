"""Process hygiene: forked children compute (a worker pool per process),
spawned Dask workers too, and nothing is printed unless asked."""

import multiprocessing as mp
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import rot


def _frames(seed=1):
    rng = np.random.default_rng(seed)
    base = rng.normal(size=(200, 3))
    r = rot.Rotation.random(64, rng=seed)
    return np.stack([r[i].apply(base) + rng.normal(scale=1e-3, size=base.shape) for i in range(64)])


def _work(seed):
    f = _frames(seed)
    _, rmsds = rot.align(f)
    # A stack big enough to go parallel (past the one-core threshold).
    q = rot.Rotation.random(50_000, rng=seed).as_quat()
    return float(rmsds.max()), q.shape


def test_forked_children_use_their_own_pool():
    # The parent's pool is busy first: its threads do not exist in a child.
    f = _frames(0)
    rot.align(f)
    rot.Rotation.random(100_000, rng=1).as_matrix()
    ctx = mp.get_context("fork")
    with ctx.Pool(2) as pool:
        res = pool.map_async(_work, [1, 2, 3])
        out = res.get(timeout=120)
    for (mx, shape), seed in zip(out, [1, 2, 3]):
        assert shape == (50_000, 4)
        assert mx == pytest.approx(_work(seed)[0], abs=1e-12)


def _align_on(device):
    f = _frames(4).astype(np.float32)
    return rot.align(f, device=device)[1]


@pytest.mark.parametrize("device", ["cpu", "auto", "gpu"])
def test_forked_children_build_their_own_device(device):
    # The parent's rotator (a GPU device for "gpu", lavapipe here) cannot
    # be used in a child: each process builds its own.
    try:
        want = _align_on(device)
    except RuntimeError as e:
        pytest.skip(f"no GPU: {e}")
    ctx = mp.get_context("fork")
    with ctx.Pool(2) as pool:
        out = pool.map_async(_align_on, [device] * 3).get(timeout=120)
    for got in out:
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-5)
    assert np.abs(want).max() < 0.01  # the frames are fitted, not garbage


def test_dask_spawn_local_cluster_after_use():
    distributed = pytest.importorskip("distributed")
    f = _frames(0)
    want = rot.align(f)[1]
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=2, processes=True, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        assert mp.get_start_method(allow_none=True) in (None, "spawn", "fork", "forkserver")
        got = client.submit(lambda x: rot.align(x)[1], f).result(timeout=120)
        np.testing.assert_allclose(got, want, atol=1e-12)


QUIET = textwrap.dedent(
    """
    import numpy as np, rot
    x = np.random.default_rng(0).random((4, 50, 3)).astype(np.float32)
    r = rot.Rotation.random(3, rng=0)
    rot.transform(x, r[0])
    rot.transform(x.astype(np.float64), r[0])
    rot.align(x)
    rot.align(x.astype(np.float64))
    rot.rmsd_matrix(x)
    rot.superpose(x[0], x[1])
    r.as_euler("zyz"); r.mean(); r.apply([1.0, 2.0, 3.0])
    """
)


def test_nothing_printed_without_a_desktop_session():
    env = {k: v for k, v in os.environ.items() if k != "XDG_RUNTIME_DIR"}
    env.setdefault("WGPU_BACKEND", "vulkan")
    p = subprocess.run([sys.executable, "-c", QUIET], env=env, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert p.stdout == "" and p.stderr == ""
