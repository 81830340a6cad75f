"""Dask versions of :func:`rot.align` and :func:`rot.rmsd_matrix`.

For trajectories and ensembles that outgrow one machine: ``frames`` is a
``dask.array`` of shape ``(F, N, 3)`` chunked over frames (the point and xyz
axes are each one chunk; other chunkings are rechunked). The results are
lazy dask arrays built with ``map_blocks``/``blockwise``, so the same code
runs on a laptop, a ``distributed.LocalCluster`` or a real cluster; each
block runs the Rust paths of :mod:`rot` with the GIL released. The
reference frame and weights travel to the workers as small numpy arrays.
"""

import numpy as np
import dask.array as da

from . import _rot

__all__ = ["align", "rmsd_matrix"]


def _frames(frames):
    frames = da.asarray(frames)
    if frames.ndim != 3 or frames.shape[2] != 3:
        raise ValueError(f"`frames` must have shape (F, N, 3), got {frames.shape}")
    if len(frames.chunks[1]) != 1 or len(frames.chunks[2]) != 1:
        frames = frames.rechunk({1: -1, 2: -1})
    return frames


def _reference(frames, reference):
    """The reference as a numpy (N, 3) float64 array (a frame is computed)."""
    if isinstance(reference, (int, np.integer)):
        f = frames.shape[0]
        if not -f <= reference < f:
            raise ValueError(f"reference frame {reference} is out of range for {f} frames")
        reference = frames[reference]
    if isinstance(reference, da.Array):
        reference = reference.compute()
    return np.ascontiguousarray(reference, dtype=np.float64)


def _align_block(block, reference, weights):
    aligned, _ = _rot.align(block, reference, weights)
    return aligned


def _rmsd_block(block, reference, weights):
    return _rot._rmsd_to(block, reference, weights)


def align(frames, reference=0, weights=None):
    """Superpose every frame on ``reference`` (a frame index or an
    ``(N, 3)`` array), lazily.

    Returns ``(aligned, rmsds)``: a dask array like ``frames`` (same chunks
    and dtype) and a float64 dask array ``(F,)`` chunked like the frames.
    The RMSDs come from rotcore's RMSD-only path, so computing them alone
    does not form the aligned coordinates.
    """
    frames = _frames(frames)
    ref = _reference(frames, reference)
    w = None if weights is None else np.ascontiguousarray(weights, dtype=np.float64)
    aligned = frames.map_blocks(_align_block, ref, w, dtype=frames.dtype)
    rmsds = frames.map_blocks(
        _rmsd_block, ref, w, dtype=np.float64, drop_axis=[1, 2], chunks=(frames.chunks[0],)
    )
    return aligned, rmsds


def rmsd_matrix(frames):
    """The ``(F, F)`` matrix of RMSDs after superposing each pair of frames,
    lazily: block ``(i, j)`` pairs frame chunk ``i`` with frame chunk ``j``
    (``blockwise``), so the work spreads over the whole matrix."""
    frames = _frames(frames)
    return da.blockwise(
        _rot._rmsd_cross,
        "ij",
        frames,
        "iab",
        frames,
        "jab",
        dtype=np.float64,
        concatenate=True,
        # Both operands are `frames`, chunked alike: nothing to align (and
        # aligning warns that the i × j blocks outnumber the frame chunks).
        align_arrays=False,
    )
