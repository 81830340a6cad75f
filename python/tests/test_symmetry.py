"""rot.SymOp, rot.space_group and rot.UnitCell against gemmi."""

import json
import pickle
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import rot

gemmi = pytest.importorskip("gemmi")

TRIPLETS = [
    "x,y,z", "-x,-y,-z", "-y,x-y,z+1/3", "-x+y,-x,z+2/3", "y,x,-z", "-x,y+1/2,-z+1/2",
    "x+1/2,-y,z", "z,x,y", "-z+1/4,-y+3/4,x+1/4", "x-y,x,z+1/6", "-y,x,z+1/4",
    "y+1/2,-x,-z", "x+1/2,y+1/2,z", "-x+1/4,y+1/4,-z+1/4", "x,x-y,z+1/2",
]


def ops_set(ops):
    """Triplets with translations reduced to [0, 1)."""
    return {op.reduced().triplet() for op in ops}


def gemmi_set(sg):
    return {op.wrap().triplet() for op in sg.operations()}


@pytest.mark.parametrize("t", TRIPLETS)
def test_symop_parts_match_gemmi(t):
    op, g = rot.SymOp(t), gemmi.Op(t)
    np.testing.assert_array_equal(op.rotation, np.array(g.rot) // gemmi.Op.DEN)
    assert op.rotation.dtype == np.int64 and op.rotation.shape == (3, 3)
    np.testing.assert_array_equal(op.translation, np.array(g.tran) / gemmi.Op.DEN)
    assert op.triplet() == g.triplet()
    np.testing.assert_array_equal(op.seitz(), np.array(g.seitz(), float))
    assert rot.SymOp(g.triplet()) == op
    assert eval(repr(op), {"rot": rot}) == op


@pytest.mark.parametrize("a", TRIPLETS)
def test_products_inverses_powers_match_gemmi(a):
    ga = gemmi.Op(a)
    for b in TRIPLETS:
        # gemmi's a * b applies b first, as rot's; compare modulo the lattice.
        assert (rot.SymOp(a) * rot.SymOp(b)).reduced().triplet() == (ga * gemmi.Op(b)).wrap().triplet()
    assert rot.SymOp(a).inv().reduced().triplet() == ga.inverse().wrap().triplet()
    assert rot.SymOp(a) * rot.SymOp(a).inv() == rot.SymOp("x,y,z")
    for k in range(-7, 8):
        expected = gemmi.Op("x,y,z")
        for _ in range(abs(k)):
            expected = expected * (ga if k > 0 else ga.inverse())
        power = rot.SymOp(a) ** k
        assert power.reduced().triplet() == expected.wrap().triplet(), k
        # Not reduced: the Seitz matrix power (numpy, float).
        np.testing.assert_allclose(power.seitz(), np.linalg.matrix_power(rot.SymOp(a).seitz(), k), atol=1e-9)
    # Exact for large powers too: op^(n·q) is a pure translation.
    big = rot.SymOp("-y,x-y,z+1/3") ** 3_000_000
    assert big.triplet() == "x,y,z+1000000"


def test_equality_and_hashing():
    a, b = rot.SymOp("x+1/2,y,z"), rot.SymOp("1/2+X, Y, Z")
    assert a == b and hash(a) == hash(b) and len({a, b}) == 1
    assert a != rot.SymOp("x-1/2,y,z")
    assert a.equals_mod_lattice(rot.SymOp("x-1/2,y,z"))
    assert a in [rot.SymOp("x,y,z"), b]
    assert str(a) == "x+1/2,y,z"


def test_pickle_round_trip_is_exact():
    for t in TRIPLETS:
        op = rot.SymOp(t) * rot.SymOp("x+3,y-2,z")
        assert pickle.loads(pickle.dumps(op)) == op


KEYS = ["triplet", "rotation", "translation", "type", "axis", "sense", "intrinsic", "location", "symbol"]


def rot_binary():
    """The `rot` tool built by `cargo build --release`, if present."""
    root = Path(__file__).resolve().parents[2]
    exe = root / "target" / "release" / "rot"
    return str(exe) if exe.exists() else shutil.which("rot")


def test_classify_has_the_fields_of_rot_symop_json():
    info = rot.SymOp("-y,x-y,z+1/3").classify()
    assert list(info) == KEYS
    assert info["type"] == 3 and info["axis"] == [0, 0, 1] and info["sense"] == "+"
    assert info["intrinsic"] == [0.0, 0.0, 1 / 3] and info["symbol"].startswith("3+(0,0,1/3)")
    assert rot.SymOp("x,y,z").classify()["sense"] is None
    exe = rot_binary()
    if exe is None:
        pytest.skip("the rot tool is not built")
    out = subprocess.run([exe, "symop", "--json", *TRIPLETS], capture_output=True, text=True, check=True)
    for t, line in zip(TRIPLETS, out.stdout.splitlines()):
        assert rot.SymOp(t).classify() == json.loads(line), t


def test_classify_types_match_gemmi_point_groups():
    # The rotation type from (det, trace) against gemmi's operators of P m -3 m.
    det_trace = {(1, 3): 1, (1, -1): 2, (1, 0): 3, (1, 1): 4, (1, 2): 6,
                 (-1, -3): -1, (-1, 1): -2, (-1, 0): -3, (-1, -1): -4, (-1, -2): -6}
    for sg in ["P m -3 m", "P 6/m m m"]:
        for g in gemmi.SpaceGroup(sg).operations():
            r = np.array(g.rot) // gemmi.Op.DEN
            key = (round(np.linalg.det(r)), int(np.trace(r)))
            assert rot.SymOp(g.triplet()).classify()["type"] == det_trace[key]


@pytest.mark.parametrize("bad", ["", "x,y", "x,y,w", "x+y,y,z", "2x,y,z", "x,y,z+1/5", "(1 0 0|0 0 0)"])
def test_bad_operators_are_value_errors(bad):
    with pytest.raises(ValueError):
        rot.SymOp(bad)


def test_space_group_operators_match_gemmi_for_every_setting():
    n = 0
    for g in gemmi.spacegroup_table():
        ext = "" if g.ext in ("\x00", "") else ":" + g.ext
        ops = rot.space_group(g.hm + ext)
        assert len(ops) == len(list(g.operations())), g.xhm()
        assert ops_set(ops) == gemmi_set(g), g.xhm()
        assert ops[0] == rot.SymOp("x,y,z")
        assert ops_set(rot.space_group("Hall: " + g.hall)) == gemmi_set(g), g.hall
        n += 1
    assert n == 564


@pytest.mark.parametrize("symbol", [
    "P 1 21/c 1", "P21/c", "P 21/n", "P 21/a", "C 2/c", "C2", "B 2", "P 21 21 21", "P212121",
    "R 3", "H 3", "R 3 :R", "R3R", "R -3 c", "F d -3 m", "Fd-3m:2", "F d 3 m", "P n n n", "P n n n:2",
    "I 41/a m d", "P 43 21 2", "P 61 2 2", "P 63/m m c", "I a -3 d", "C m c e", "A e m 2",
    "P 21 21 2 A", "P 1 1 21", "19", "1003", "230",
])
def test_bare_and_spelt_symbols_resolve_as_gemmi(symbol):
    g = gemmi.find_spacegroup_by_name(symbol)
    assert g is not None
    assert ops_set(rot.space_group(symbol)) == gemmi_set(g)


def test_hall_symbols_and_unknown_symbols():
    assert ops_set(rot.space_group("-P 2ybc")) == gemmi_set(gemmi.SpaceGroup("P 1 21/c 1"))
    # H-M `P 2` is b-unique; Hall `P 2` is c-unique.
    assert ops_set(rot.space_group("P 2")) == gemmi_set(gemmi.SpaceGroup("P 1 2 1"))
    assert ops_set(rot.space_group("Hall: P 2")) == gemmi_set(gemmi.SpaceGroup("P 1 1 2"))
    for bad in ["", "P 5", "Q 1", "231", "P 21/q", "Hall: P 7", "xyz"]:
        with pytest.raises(ValueError):
            rot.space_group(bad)


CELLS = [
    (50.0, 60.0, 70.0, 90.0, 90.0, 90.0),
    (31.0, 47.0, 53.0, 71.0, 83.0, 101.0),
    (78.5, 78.5, 37.2, 90.0, 90.0, 120.0),
    (45.0, 45.0, 45.0, 80.0, 80.0, 80.0),
]


@pytest.mark.parametrize("params", CELLS)
def test_unit_cell_matches_gemmi(params, rng):
    cell, g = rot.UnitCell(*params), gemmi.UnitCell(*params)
    assert cell.parameters == params
    assert cell.volume == pytest.approx(g.volume, rel=1e-12)
    np.testing.assert_allclose(cell.orthogonalization_matrix, np.array(g.orth.mat), atol=1e-12)
    np.testing.assert_allclose(cell.fractionalization_matrix, np.array(g.frac.mat), atol=1e-15)
    xyz = rng.normal(scale=40.0, size=(200, 3))
    frac = cell.fractionalize(xyz)
    assert frac.shape == (200, 3)
    expected = np.array([g.fractionalize(gemmi.Position(*p)).tolist() for p in xyz])
    np.testing.assert_allclose(frac, expected, atol=1e-13)
    back = cell.orthogonalize(frac)
    expected = np.array([g.orthogonalize(gemmi.Fractional(*f)).tolist() for f in frac])
    np.testing.assert_allclose(back, expected, atol=1e-11)
    np.testing.assert_allclose(back, xyz, atol=1e-11)
    single = cell.fractionalize(xyz[0])
    assert single.shape == (3,)
    np.testing.assert_allclose(single, frac[0], atol=0)


def test_cartesian_operators_match_gemmi():
    for symbol, params in [("P 61 2 2", CELLS[2]), ("P 21 21 21", CELLS[0]), ("P -1", CELLS[1]),
                           ("R 3 2:R", CELLS[3])]:
        cell, g = rot.UnitCell(*params), gemmi.UnitCell(*params)
        for op in rot.space_group(symbol):
            m = cell.cartesian_matrix(op)
            assert m.shape == (4, 4)
            np.testing.assert_array_equal(m[3], [0, 0, 0, 1])
            tr = g.op_as_transform(gemmi.Op(op.triplet()))
            np.testing.assert_allclose(m[:3, :3], np.array(tr.mat.tolist()), atol=1e-12)
            np.testing.assert_allclose(m[:3, 3], np.array(tr.vec.tolist()), atol=1e-10)
            np.testing.assert_allclose(m[:3, :3] @ m[:3, :3].T, np.eye(3), atol=1e-12)
            # A proper operator is a RigidTransform with gemmi's action on
            # points; an improper one is refused.
            pts = np.random.default_rng(0).normal(size=(5, 3)) * 10
            want = pts @ np.array(tr.mat.tolist()).T + np.array(tr.vec.tolist())
            if np.linalg.det(m[:3, :3]) > 0:
                t = cell.cartesian(op)
                assert isinstance(t, rot.RigidTransform) and t.single
                np.testing.assert_allclose(t.apply(pts), want, atol=1e-10)
                np.testing.assert_allclose(t.as_matrix(), m, atol=1e-12)
            else:
                with pytest.raises(ValueError, match="cartesian_matrix"):
                    cell.cartesian(op)


def test_unit_cell_errors_are_value_errors():
    for bad in [(0, 1, 1, 90, 90, 90), (10, 10, 10, 90, 90, 190), (10, 10, 10, 120, 120, 120),
                (float("nan"), 1, 1, 90, 90, 90)]:
        with pytest.raises(ValueError):
            rot.UnitCell(*bad)
    cell = rot.UnitCell(*CELLS[0])
    with pytest.raises(ValueError):
        cell.cartesian(rot.SymOp("-y,x,z"))  # a 4-fold of an orthorhombic cell
    with pytest.raises(ValueError):
        cell.cartesian_matrix(rot.SymOp("-y,x,z"))
    for bad in [np.zeros((4, 2)), np.zeros((2, 3, 3)), "abc"]:
        with pytest.raises((ValueError, TypeError)):
            cell.fractionalize(bad)


def test_stub_lists_every_public_method():
    import ast

    tree = ast.parse(Path(rot.__file__).with_name("_rot.pyi").read_text())
    classes = {n.name: n for n in tree.body if isinstance(n, ast.ClassDef)}
    for cls in (rot.SymOp, rot.UnitCell):
        stub = {n.name for n in classes[cls.__name__].body if isinstance(n, ast.FunctionDef)}
        public = {n for n in dir(cls) if not n.startswith("_")}
        assert public <= stub, public - stub


BAD_TEXT = ["", " ", "\x00", "é", "x" * 10_000, "P " + "2 " * 1000, "(" * 50, "-" * 30, "Hall:", "1e400"]


def test_bad_input_raises_value_error_never_a_panic():
    for text in BAD_TEXT:
        for f in (rot.SymOp, rot.space_group):
            try:
                f(text)
            except ValueError:
                pass
    op = rot.SymOp("-y,x-y,z+1/3")
    for k in [2**70, -(2**70), 1.5, "2"]:
        with pytest.raises((ValueError, TypeError)):
            op ** k
    with pytest.raises(ValueError):
        rot.SymOp("x+1000000,y,z") ** (2**40)
    with pytest.raises(TypeError):
        op * 2
    assert op != "x,y,z"
