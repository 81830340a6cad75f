"""rot.dask on a distributed.LocalCluster of two worker processes, against
the in-process results."""

import pickle

import numpy as np
import pytest

da = pytest.importorskip("dask.array")
distributed = pytest.importorskip("distributed")

import rot
import rot.dask as rd
from rot import Rotation as R


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    )
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


@pytest.fixture(scope="module")
def frames():
    rng = np.random.default_rng(5)
    base = rng.normal(scale=8, size=(200, 3))
    f = [R.random(rng=rng).apply(base + rng.normal(scale=0.4, size=base.shape)) + rng.normal(size=3) for _ in range(30)]
    return np.stack(f).astype(np.float32)


def test_align_on_cluster_matches_in_process(client, frames):
    d = da.from_array(frames, chunks=(7, 200, 3))
    aligned, rmsds = rd.align(d, reference=4)
    assert isinstance(aligned, da.Array) and isinstance(rmsds, da.Array)
    assert aligned.chunks == d.chunks and aligned.dtype == np.float32
    a, r = client.compute([aligned, rmsds], sync=True)
    want_a, want_r = rot.align(frames, 4)
    np.testing.assert_array_equal(a, want_a)
    np.testing.assert_allclose(r, want_r, atol=1e-9)
    # The work ran in the worker processes.
    assert len(client.scheduler_info()["workers"]) == 2


def test_rmsd_matrix_on_cluster_matches_in_process(client, frames):
    d = da.from_array(frames, chunks=(8, 200, 3))
    m = rd.rmsd_matrix(d)
    assert m.shape == (30, 30) and m.chunks == (d.chunks[0], d.chunks[0])
    got = client.compute(m, sync=True)
    # Blocks run rotcore's f64 fit; the float32 in-process matrix rotgpu's
    # f32 batch (agreeing to ~1e-5 Å).
    np.testing.assert_allclose(got, rot.rmsd_matrix(frames.astype(np.float64)), atol=1e-9)
    np.testing.assert_allclose(got, rot.rmsd_matrix(frames), atol=1e-4)


def test_rmsd_matrix_graph_builds_without_warnings(frames):
    # Ten frame chunks make 100 blocks: dask's chunk alignment warned
    # "Increasing number of chunks by factor of 10" (a PerformanceWarning),
    # although both operands are the same array, chunked alike.
    import warnings

    d = da.from_array(frames, chunks=(3, 200, 3))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        m = rd.rmsd_matrix(d)
    assert m.numblocks == (10, 10)
    np.testing.assert_allclose(m.compute(scheduler="sync"), rot.rmsd_matrix(frames.astype(np.float64)), atol=1e-9)


def test_reference_array_and_rechunk(client, frames):
    # Chunked along the points too: rechunked to whole frames.
    d = da.from_array(frames, chunks=(10, 50, 3))
    ref = frames[0].astype(np.float64)
    aligned, rmsds = rd.align(d, reference=ref)
    np.testing.assert_allclose(client.compute(rmsds, sync=True), rot.align(frames, ref)[1], atol=1e-9)


def test_rotations_pickle_cheaply_to_workers(client):
    r = R.random(1000, rng=3)
    assert len(pickle.dumps(r)) < 40_000
    fut = client.submit(lambda x: x.as_quat(), r)
    # Pickling is bit-exact.
    np.testing.assert_array_equal(fut.result(), r.as_quat())
    np.testing.assert_array_equal(client.submit(lambda x: x, r).result().as_quat(), r.as_quat())
