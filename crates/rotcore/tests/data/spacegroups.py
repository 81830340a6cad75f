#!/usr/bin/env python3
"""Reference data for rotcore's space-group table, written by gemmi.

    python3 crates/rotcore/tests/data/spacegroups.py            # writes spacegroups.txt
    python3 crates/rotcore/tests/data/spacegroups.py --rust F   # also writes the table F

``spacegroups.txt`` (read by crates/rotcore/tests/spacegroups.rs), one record
a line, fields separated by ``|``:

    S|number|ccp4|H-M|ext|qualifier|Hall|sym ops (triplets, space-separated)|centring (24ths, a,b,c;...)
    Q|query|alpha|gamma|index of the S line gemmi's find_spacegroup_by_name picks, or -1

The S lines are gemmi's 564 settings (the cctbx sgtbx set: the 530 Hall
settings of ITB Table A1.4.2.7 plus the non-standard centrings found in the
PDB), in gemmi's order; the operators are gemmi's own expansion of each Hall
symbol (sym_ops x cen_ops), an implementation independent of rotcore's.
The Q lines are symbol spellings (full, short, xHM, PDB-style, no spaces,
odd case, numbers, garbage) with gemmi's answer for each.

``--rust F`` writes the names and Hall symbols (not the operators) as the
static table of crates/rotcore/src/symmetry/sgtable.rs; rotcore expands the
Hall symbols itself, and the test compares that expansion with the S lines.
"""
import re
import sys
from pathlib import Path

import gemmi

HERE = Path(__file__).resolve().parent


def ext_of(sg):
    return "" if sg.ext in ("\x00", "") else sg.ext


def key(sg):
    return (sg.number, sg.ccp4, sg.hm, ext_of(sg), sg.qualifier, sg.hall)


def spellings(sg):
    """Ways a user or a file might write this setting's symbol."""
    hm, ext = sg.hm, ext_of(sg)
    out = {hm, sg.xhm(), sg.short_name(), hm.replace(" ", ""), hm.lower(), hm.upper()}
    if ext:
        out |= {f"{hm} :{ext}", f"{hm}:{ext.lower()}", hm.replace(" ", "") + ext, f"{hm} : {ext}"}
        out.add(f"{hm}:{'2' if ext == '1' else '1' if ext == '2' else 'R' if ext == 'H' else 'H'}")
    if hm.startswith("R "):
        out.add("H" + hm[1:])
    parts = hm.split()
    if len(parts) == 4 and parts[1] == "1" and parts[3] == "1":
        out |= {f"{parts[0]} {parts[2]}", f"{parts[0]}{parts[2]}"}  # P 21/c, P21/c
    if len(parts) == 4 and parts[1] == "1" and parts[2] == "1":
        out.add(f"{parts[0]} {parts[3]}")  # B 2 for B 1 1 2
    if "-3" in hm and sg.number >= 200:
        out.add(hm.replace("-3", "3").replace(" ", ""))  # Pm3, Fm3m (IT 1952)
    return out


EXTRA = [
    "", " ", "0", "231", "999", "3.5", "P", "Q 1", "P 7", "P 1 :3", "P 21/c:1", "xyz",
    "P 21 21 2 A", "P 21 21 2a", "A e m 2", "C m c e", "C c c e", "C c c e:2", "A e a a:2",
    "B b e b", "P 1 21 1", "p 21 21 21", "  P 21 21 21  ", "P212121", "C 2", "B 2", "I 2",
    "P 2/m", "P 21/n", "P 21/a", "C 2/c", "R 3", "H 3", "R 3 2", "H 3 2", "R -3 m", "R3R",
    "R3H", "F d -3 m", "Fd3m", "I a -3 d", "P n -3 n", "P 4/n", "P 42/n m c", "I 41/a m d",
    "P 1 1 21", "P 1 1 21/b", "C 1 2/c 1", "B 1 1 b", "P -3 1 m", "P 63/m m c", "P 6/m c c",
    "F 4/m m m", "C 4 2 2", "P 21/m 21/m 2/n", "P 21/b 21/c 21/a", "P 4/m 2/m 2/m",
    "1003", "3018", "5005", "P 31 2 1", "P 3 1 2 1", "P 31 21", "P 65",
]
# The ITA (2002) 'e' symbols, bare and with both origin choices.
E_NAMES = ["A e m 2", "B m e 2", "B 2 e m", "C 2 m e", "C m 2 e", "A e 2 m", "A e a 2", "B b e 2",
           "B 2 e b", "C 2 c e", "C c 2 e", "A e 2 a", "C m c e", "C c m e", "A e m a", "A e a m",
           "B b e m", "B m e b", "C m m e", "A e m m", "B m e m", "C c c e", "A e a a", "B b e b"]
EXTRA += E_NAMES + [n + ":1" for n in E_NAMES] + [n.replace(" ", "") + ":2" for n in E_NAMES]
ANGLES = [("R 3", 80.0, 80.0), ("R 3", 90.0, 120.0), ("H 3", 75.0, 75.0), ("R -3 c", 60.0, 60.0),
          ("R 3 2:H", 80.0, 80.0), ("P 3", 80.0, 80.0), ("R 3 :R", 90.0, 120.0)]


def main():
    table = list(gemmi.spacegroup_table())
    index = {key(sg): i for i, sg in reversed(list(enumerate(table)))}
    lines = ["# Written by spacegroups.py (gemmi %s); see that script for the format." % gemmi.__version__]
    for sg in table:
        ops = sg.operations()
        sym = " ".join(op.triplet() for op in ops.sym_ops)
        cen = ";".join(",".join(str(v) for v in c) for c in ops.cen_ops)
        lines.append("|".join(["S", str(sg.number), str(sg.ccp4), sg.hm, ext_of(sg), sg.qualifier,
                               sg.hall.strip(), sym, cen]))
    queries = set(EXTRA)
    for sg in table:
        queries |= spellings(sg)
    for n in range(1, 231):
        queries.add(str(n))
    rows = [(q, 0.0, 0.0) for q in sorted(queries)] + ANGLES
    for q, alpha, gamma in rows:
        assert "|" not in q
        found = gemmi.find_spacegroup_by_name(q, alpha, gamma)
        i = -1 if found is None else index[key(found)]
        lines.append(f"Q|{q}|{alpha}|{gamma}|{i}")
    (HERE / "spacegroups.txt").write_text("\n".join(lines) + "\n")
    if len(sys.argv) == 3 and sys.argv[1] == "--rust":
        write_rust(Path(sys.argv[2]), table)


def write_rust(path, table):
    out = [
        "//! The space-group settings: number, CCP4 number, H-M symbol, extension",
        "//! (origin choice or axes), qualifier and Hall symbol of the 564 settings",
        "//! that cctbx (sgtbx) and gemmi read, in their order.",
        "//!",
        "//! Written by `crates/rotcore/tests/data/spacegroups.py --rust` (from",
        f"//! gemmi {gemmi.__version__}); the operators are not stored but expanded from the",
        "//! Hall symbols, and `tests/spacegroups.rs` checks that expansion against",
        "//! gemmi's for every setting.",
        "",
        "use crate::symmetry::spacegroup::Entry;",
        "",
        "/// Every setting, in gemmi's order (the first of a number is its reference setting).",
        "#[rustfmt::skip]",
        "pub(crate) static SETTINGS: [Entry; %d] = [" % len(table),
    ]
    for sg in table:
        ext = ext_of(sg)
        ext_lit = f"b'{ext}'" if ext else "0"
        hall = sg.hall.strip().replace('"', '\\"')
        out.append(f'    Entry {{ number: {sg.number}, ccp4: {sg.ccp4}, hm: "{sg.hm}", ext: {ext_lit}, '
                   f'qualifier: "{sg.qualifier}", hall: "{hall}" }},')
    out += ["];", ""]
    path.write_text("\n".join(out))


if __name__ == "__main__":
    main()
