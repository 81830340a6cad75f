"""rot.read_xtc / write_xtc / read_dcd / write_dcd / read_trr / write_trr against MDAnalysis."""

import os
import pathlib
import warnings

import stat

import numpy as np
import pytest

import rot

mda = pytest.importorskip("MDAnalysis")
from MDAnalysis.coordinates.DCD import DCDReader, DCDWriter  # noqa: E402
from MDAnalysis.coordinates.XTC import XTCReader, XTCWriter  # noqa: E402
from MDAnalysis.coordinates.TRR import TRRReader  # noqa: E402

warnings.filterwarnings("ignore", category=DeprecationWarning)

# XTC stores 0.001 nm: rounding moves a coordinate at most 0.005 Å (+ f32).
XTC_TOL = 0.005 + 1e-4


def chain(rng, frames, atoms):
    step = rng.normal(size=(atoms, 3))
    step *= 1.5 / np.linalg.norm(step, axis=1, keepdims=True)
    base = 30.0 + np.cumsum(step, axis=0)
    return (base + rng.normal(scale=0.3, size=(frames, atoms, 3))).astype(np.float32)


def mda_frames(path):
    r = (XTCReader if str(path).endswith(".xtc") else DCDReader)(str(path))
    pos = np.array([ts.positions.copy() for ts in r], dtype=np.float32)
    times = np.array([ts.time for ts in r])
    return pos.reshape(len(times), r.n_atoms, 3), times


def mda_write(path, frames, dt):
    u = mda.Universe.empty(frames.shape[1], trajectory=True)
    xtc = str(path).endswith(".xtc")
    w = XTCWriter(str(path), frames.shape[1]) if xtc else DCDWriter(str(path), frames.shape[1], dt=dt)
    for i, f in enumerate(frames):
        u.trajectory.ts.positions = f
        u.trajectory.ts.dimensions = [60.0, 61.0, 62.0, 90.0, 90.0, 90.0]
        u.trajectory.ts.time = dt * i
        w.write(u)
    w.close()


def data_file(name):
    d = os.environ.get("ROT_MDA_DATA")
    if not d or not (pathlib.Path(d) / name).is_file():
        if os.environ.get("CI"):
            pytest.fail("ROT_MDA_DATA must name mdanalysistests' data directory under CI")
        pytest.skip("ROT_MDA_DATA not set")
    return pathlib.Path(d) / name


@pytest.mark.parametrize("ext", ["xtc", "dcd"])
def test_rot_writes_what_mdanalysis_reads(tmp_path, rng, ext):
    frames = chain(rng, 8, 1500)
    times = 4.0 * np.arange(8) + 100.0
    path = tmp_path / f"rot.{ext}"
    getattr(rot, f"write_{ext}")(path, frames, times)
    theirs, their_times = mda_frames(path)
    tol = XTC_TOL if ext == "xtc" else 0.0
    assert theirs.shape == frames.shape
    assert np.abs(theirs - frames).max() <= tol
    np.testing.assert_allclose(their_times, times, rtol=1e-6)


@pytest.mark.parametrize("ext", ["xtc", "dcd"])
def test_rot_reads_what_mdanalysis_writes_as_mdanalysis_reads_it(tmp_path, rng, ext):
    frames = chain(rng, 10, 1200)
    path = tmp_path / f"mda.{ext}"
    mda_write(path, frames, 2.0)
    theirs, their_times = mda_frames(path)
    ours, times = getattr(rot, f"read_{ext}")(str(path))
    assert ours.dtype == np.float32 and ours.shape == (10, 1200, 3)
    np.testing.assert_array_equal(ours, theirs)
    np.testing.assert_allclose(times, their_times, rtol=1e-6, atol=1e-9)
    part, part_times = getattr(rot, f"read_{ext}")(path, start=1, stop=9, step=3)
    np.testing.assert_array_equal(part, theirs[1:9:3])
    np.testing.assert_allclose(part_times, their_times[1:9:3], rtol=1e-6, atol=1e-9)
    past, _ = getattr(rot, f"read_{ext}")(path, start=7, stop=1000)
    np.testing.assert_array_equal(past, theirs[7:])


def test_a_real_xtc_reads_bit_for_bit_as_in_mdanalysis():
    path = data_file("adk_oplsaa.xtc")
    theirs, their_times = mda_frames(path)
    ours, times = rot.read_xtc(path)
    np.testing.assert_array_equal(ours, theirs)
    np.testing.assert_array_equal(times, their_times)


def test_a_real_namd_dcd_reads_as_in_mdanalysis():
    path = data_file("adk_gbis_tmd-fast1_NAMD.dcd")
    theirs, their_times = mda_frames(path)
    ours, times = rot.read_dcd(path, step=7)
    np.testing.assert_array_equal(ours, theirs[::7])
    np.testing.assert_allclose(times, their_times[::7], rtol=1e-9)


def test_a_truncated_file_is_a_value_error_naming_the_frame(tmp_path, rng):
    frames = chain(rng, 6, 400)
    path = tmp_path / "a.xtc"
    rot.write_xtc(path, frames)
    data = path.read_bytes()
    cut = tmp_path / "cut.xtc"
    cut.write_bytes(data[: len(data) * 5 // 6 + 40])
    with pytest.raises(ValueError, match=r"cut\.xtc: frame 5 is truncated"):
        rot.read_xtc(cut)
    # The frames before the damage are there for a selection that stops before it.
    np.testing.assert_array_equal(rot.read_xtc(cut, stop=5)[0], rot.read_xtc(path, stop=5)[0])
    dcd = tmp_path / "cut.dcd"
    rot.write_dcd(tmp_path / "b.dcd", frames)
    dcd.write_bytes((tmp_path / "b.dcd").read_bytes()[:-10])
    with pytest.raises(ValueError, match="frame 5"):
        rot.read_dcd(dcd)


def test_a_truncated_real_xtc_says_truncated_in_the_cli_s_words(tmp_path):
    # The frame count fails on the damage; reading must then start from
    # frame 0 again, not from where the count stopped (a bogus magic number).
    cut = tmp_path / "t.xtc"
    cut.write_bytes(data_file("adk_oplsaa.xtc").read_bytes()[:100000])
    with pytest.raises(ValueError) as e:
        rot.read_xtc(cut)
    msg = str(e.value)
    assert "frame 0 is truncated (the file ends inside the compressed coordinates)" in msg, msg
    assert "magic" not in msg


# (MDAnalysis's reader, failing in its constructor, then fails again in its
# destructor.)
@pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")
def test_an_xtc_of_no_frames_is_refused_as_mdanalysis_refuses_to_read_one(tmp_path, rng):
    empty = tmp_path / "empty.xtc"
    empty.write_bytes(b"")
    with pytest.raises(OSError):
        XTCReader(str(empty))
    with pytest.raises(ValueError):
        rot.read_xtc(empty)
    out = tmp_path / "none.xtc"
    with pytest.raises(ValueError, match="no frames"):
        rot.write_xtc(out, np.zeros((0, 5, 3), np.float32))
    assert not out.exists()


def test_bad_input_is_a_clear_error_and_leaves_no_file(tmp_path, rng):
    frames = chain(rng, 3, 20)
    with pytest.raises(FileNotFoundError, match="missing.xtc"):
        rot.read_xtc(tmp_path / "missing.xtc")
    with pytest.raises(ValueError, match="step"):
        rot.read_xtc(tmp_path / "missing.xtc", step=0)
    bad = frames.copy()
    bad[2, 7, 1] = np.nan
    with pytest.raises(ValueError, match="frame 2: atom 7 has a non-finite"):
        rot.write_xtc(tmp_path / "nan.xtc", bad)
    with pytest.raises(ValueError, match=r"shape \(F, N, 3\)"):
        rot.write_xtc(tmp_path / "flat.xtc", frames[0])
    with pytest.raises(ValueError, match=r"`times` to have shape \(3,\)"):
        rot.write_dcd(tmp_path / "t.dcd", frames, [0.0, 1.0])
    with pytest.raises(ValueError, match="evenly spaced"):
        rot.write_dcd(tmp_path / "uneven.dcd", frames, [0.0, 1.0, 3.0])
    assert list(tmp_path.iterdir()) == []
    # A non-XTC file named .xtc.
    junk = tmp_path / "junk.xtc"
    junk.write_bytes(b"\0" * 100)
    with pytest.raises(ValueError, match="junk.xtc: not a valid XTC header"):
        rot.read_xtc(junk)


def test_float64_frames_are_written_as_float32(tmp_path, rng):
    frames = chain(rng, 2, 30).astype(np.float64)
    rot.write_dcd(tmp_path / "d.dcd", frames)
    back, times = rot.read_dcd(tmp_path / "d.dcd")
    np.testing.assert_array_equal(back, frames.astype(np.float32))
    np.testing.assert_allclose(times, [0.0, 1.0], atol=1e-6)


def test_frames_of_no_atoms_keep_their_count_and_times(tmp_path):
    path = tmp_path / "empty.dcd"
    rot.write_dcd(path, np.zeros((3, 0, 3), np.float32), [5.0, 6.0, 7.0])
    frames, times = rot.read_dcd(path)
    assert frames.shape == (3, 0, 3)
    np.testing.assert_allclose(times, [5.0, 6.0, 7.0], rtol=1e-6)


@pytest.mark.parametrize("ext", ["xtc", "trr", "dcd"])
def test_files_no_reader_opens_are_not_written(tmp_path, ext):
    # XTC/TRR of no atoms: MDAnalysis cannot open them ("Couldn't read
    # number of atoms"); a DCD of no frames loses its atom count (read back
    # as (0, 0, 3)). Each was written with no error before.
    write = getattr(rot, f"write_{ext}")
    with pytest.raises(ValueError, match="no frames"):
        write(tmp_path / f"none.{ext}", np.zeros((0, 5, 3), np.float32))
    if ext != "dcd":
        with pytest.raises(ValueError, match="no atoms"):
            write(tmp_path / f"atomless.{ext}", np.zeros((2, 0, 3), np.float32))
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("ext", ["xtc", "trr", "dcd"])
@pytest.mark.parametrize("bad", [np.nan, np.inf, 1e40])
def test_a_time_no_format_can_store_is_refused(tmp_path, rng, ext, bad):
    # NaN was written to TRR and read back silently; 1e40 ps became inf in
    # XTC and TRR, and an infinite DCD time step.
    frames = chain(rng, 3, 10)
    with pytest.raises(ValueError, match="frame 1 cannot be written: its time"):
        getattr(rot, f"write_{ext}")(tmp_path / f"t.{ext}", frames, [0.0, bad, 2.0])
    assert list(tmp_path.iterdir()) == []


def test_a_nan_time_in_a_file_is_a_corrupt_frame(tmp_path, rng):
    path = tmp_path / "nan.trr"
    rot.write_trr(path, chain(rng, 2, 4), [0.0, 1.0])
    raw = bytearray(path.read_bytes())
    size = len(raw) // 2
    # The second frame's time: the single-precision float after the header
    # ints of its frame (the same offset as in the first frame).
    t1 = raw.index(np.float32(1.0).byteswap().tobytes(), size)
    raw[t1 : t1 + 4] = np.float32(np.nan).byteswap().tobytes()
    path.write_bytes(bytes(raw))
    with pytest.raises(ValueError, match="frame 1 is corrupt: its time is NaN"):
        rot.read_trr(path)


def test_writers_go_through_links_and_refuse_what_is_not_a_file(tmp_path, rng):
    # As the CLI writes its outputs. Before, a FIFO or a link was replaced
    # by a regular file and a failed rename left a `.partial` file.
    frames = chain(rng, 2, 6)
    real = tmp_path / "real.xtc"
    link = tmp_path / "link.xtc"
    real.write_bytes(b"old")
    link.symlink_to(real.name)
    rot.write_xtc(link, frames)
    assert link.is_symlink() and real.is_file()
    np.testing.assert_allclose(rot.read_xtc(real)[0], frames, atol=1e-3)
    dangling = tmp_path / "dangling.xtc"
    dangling.symlink_to("nowhere/x.xtc")
    with pytest.raises(FileNotFoundError):
        rot.write_xtc(dangling, frames)
    fifo = tmp_path / "pipe.xtc"
    os.mkfifo(fifo)
    for target in (fifo, tmp_path / "sub"):
        if target.name == "sub":
            target.mkdir()
        with pytest.raises(OSError, match="trajectories are written to regular files"):
            rot.write_dcd(target, frames)
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["dangling.xtc", "link.xtc", "pipe.xtc", "real.xtc", "sub"]
    assert list((tmp_path / "sub").iterdir()) == []


def test_a_real_trr_reads_bit_for_bit_as_in_mdanalysis():
    path = data_file("adk_oplsaa.trr")
    r = TRRReader(str(path))
    theirs = np.array([ts.positions.copy() for ts in r if ts.has_positions], dtype=np.float32)
    their_times = np.array([ts.time for ts in r if ts.has_positions])
    ours, times = rot.read_trr(path)
    np.testing.assert_array_equal(ours, theirs)
    np.testing.assert_allclose(times, their_times, rtol=1e-6, atol=1e-9)
    np.testing.assert_array_equal(rot.read_trr(path, start=2, step=3)[0], theirs[2::3])


def test_write_trr_is_read_by_mdanalysis_exactly(tmp_path, rng):
    frames = chain(rng, 5, 300)
    times = np.arange(5) * 2.5
    path = tmp_path / "a.trr"
    rot.write_trr(path, frames, times)
    r = TRRReader(str(path))
    got = np.array([ts.positions.copy() for ts in r], dtype=np.float32)
    # TRR holds nm: Å → nm → Å in float32 moves a coordinate by an ulp or so.
    np.testing.assert_allclose(got, frames, rtol=3e-7, atol=0)
    np.testing.assert_allclose([ts.time for ts in r], times, rtol=1e-6)
    np.testing.assert_array_equal(rot.read_trr(path)[0], got)
    with pytest.raises(ValueError):
        rot.write_trr(tmp_path / "e.trr", np.zeros((0, 5, 3), np.float32))
