"""Every public function and method on bad input: a ValueError or
TypeError (or IndexError, ...), never pyo3's PanicException (a
BaseException that slips past ``except Exception``)."""

import inspect
import itertools
import warnings

import numpy as np
import pytest

import rot
from rot import Rotation as R

BAD = [
    None,
    "xyz",
    -1,
    0,
    2**70,
    2**62,
    1.5,
    True,
    np.nan,
    [],
    np.zeros(0),
    np.zeros((0, 3)),
    np.zeros((0, 4)),
    np.zeros((2, 0, 3)),
    np.zeros((0, 6, 3)),
    np.zeros((0, 6, 3), dtype=np.float32),
    np.zeros((2, 5)),
    np.full((2, 3), np.nan),
    np.full((2, 4), np.inf),
    np.zeros((2, 4)),
    np.zeros((3, 3)),
    np.ones((2, 3, 3)) * 1e308,
    np.ones((4,), dtype=complex),
    np.ones((7, 3), dtype=np.float32)[::2],
    np.ones((2, 3, 4)),
    [[1, 2, 3], [4, 5]],
    object(),
]


def _readonly(shape, dtype=np.float64):
    a = np.ones(shape, dtype)
    a.flags.writeable = False
    return a


def _call(f, *args, **kw):
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            f(*args, **kw)
    except Exception:
        pass
    except BaseException as e:  # PanicException derives from BaseException
        pytest.fail(f"{getattr(f, '__name__', f)}{args!r:.200} raised {type(e).__name__}: {e}")


def _public(obj):
    for name in dir(obj):
        if name.startswith("_") and name not in ("__getitem__", "__setitem__", "__mul__", "__pow__", "__iter__", "__len__"):
            continue
        a = getattr(obj, name)
        if callable(a):
            yield name, a


def _nargs(f):
    try:
        sig = inspect.signature(f)
    except (TypeError, ValueError):
        return 2
    return sum(
        p.default is inspect.Parameter.empty and p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)
        for p in sig.parameters.values()
    )


def test_module_functions_on_bad_input():
    for name, f in _public(rot):
        if inspect.ismodule(f) or inspect.isclass(f):
            continue
        n = max(_nargs(f), 1)
        for args in itertools.product(BAD[:12], repeat=min(n, 2)):
            _call(f, *args, *([R.identity()] * (n - 2)))
        for b in BAD:
            _call(f, b)
            _call(f, b, R.identity())
            _call(f, np.ones((5, 3)), b)


@pytest.mark.parametrize("r", [R.identity(), R.random(3, rng=0), R.identity(0), R.random(shape=(2, 2), rng=1)])
def test_rotation_methods_on_bad_input(r):
    for name, f in _public(r):
        n = _nargs(f)
        _call(f)
        for b in BAD:
            _call(f, *([b] * max(n, 1)))
            _call(f, b, b, b)
            _call(f, "zyz", b)
            _call(f, np.eye(3), "e", b)
    for b in BAD:
        _call(r.__getitem__, b)
        _call(r.__setitem__, b, R.identity())
        _call(r.__setitem__, slice(None), b)


def test_constructors_on_bad_input():
    for name, f in _public(R):
        if not name.startswith(("from_", "identity", "random", "align", "concatenate", "create", "reduce")):
            continue
        for b in BAD:
            _call(f, b)
            _call(f, b, b)
            _call(f, "xyz", b)
            _call(f, np.eye(3), "e", b)
            _call(f, num=b)
            _call(f, shape=b)


def test_transform_out_overlap_and_readonly_are_value_errors():
    p = np.random.default_rng(0).random((100, 3))
    r = R.random(rng=0)
    want = r.apply(p)
    # The same memory through a view: in place, as out=p.
    q = p.copy()
    got = rot.transform(q, r, out=q[:])
    np.testing.assert_allclose(got, want, atol=1e-12)
    np.testing.assert_allclose(q, want, atol=1e-12)
    # Partly overlapping: a ValueError.
    big = np.zeros((101, 3))
    big[:100] = p
    with pytest.raises(ValueError):
        rot.transform(big[:100], r, out=big[1:])
    with pytest.raises(ValueError):
        rot.transform(p, r, out=_readonly((100, 3)))
    with pytest.raises(ValueError):
        rot.transform(p.astype(np.float32), r, out=_readonly((100, 3), np.float32))


_TOO_LARGE = r'''
import resource, sys, numpy as np
resource.setrlimit(resource.RLIMIT_AS, (6 << 30, 6 << 30))
import rot
a = rot.Rotation.random(100000, rng=1)
t = rot.RigidTransform.identity(100000)
frames = np.random.default_rng(0).normal(size=(40000, 3, 3)).astype(np.float32)
calls = [
    lambda: rot.Rotation.random(10**12),
    lambda: rot.Rotation.random(shape=(100000, 100000)),
    lambda: rot.Rotation.identity(10**12),
    lambda: a[:, None] * a,
    lambda: a.apply(np.ones((100000, 1, 3))),
    lambda: a[:, None].approx_equal(a),
    lambda: rot.Rotation.from_davenport(
        np.broadcast_to(np.eye(3), (100000, 1, 3, 3)), "e", np.zeros((100000, 3))),
    lambda: t[:, None] * t,
    lambda: rot.rmsd_matrix(frames),
]
for k, call in enumerate(calls):
    try:
        call()
        print(k, "no error")
    except MemoryError:
        print(k, "MemoryError")
# Jobs that fit still run under the same limit.
assert (a[:100, None] * a[:100]).shape == (100, 100)
assert rot.rmsd_matrix(frames[:50]).shape == (50, 50)
print("ok")
'''


def test_a_job_too_large_for_the_host_is_a_memory_error():
    # Each was once an abort of the whole process (SIGABRT, "memory
    # allocation of N bytes failed"): the rmsd matrix after all its work.
    import subprocess
    import sys

    run = subprocess.run([sys.executable, "-c", _TOO_LARGE], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-2000:]
    lines = run.stdout.split("\n")
    assert lines[-2] == "ok", run.stdout
    assert all(line.endswith("MemoryError") for line in lines[:-2]), run.stdout
    assert len(lines) == 11, run.stdout


_FITS = r'''
import resource, numpy as np
resource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30))
import rot
r = rot.Rotation.from_quat([0, 0, 0.6, 0.8])
out = r.apply(np.ones((30_000_000, 3)))
print("ok", out.shape)
'''


def test_the_memory_check_asks_what_the_job_needs():
    # One rotation applied to 30 million vectors needs their 720 MB out:
    # under a 3 GiB address-space limit it runs. The check once asked 80
    # bytes an element of every broadcast (2.4 GB here) and refused it.
    import subprocess
    import sys

    run = subprocess.run([sys.executable, "-c", _FITS], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0 and run.stdout.startswith("ok (30000000, 3)"), run.stdout + run.stderr[-2000:]
