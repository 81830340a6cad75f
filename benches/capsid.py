#!/usr/bin/env python3
"""A synthetic icosahedral capsid for timing `rot assemble`.

Writes a PDB file (and, with --cif, the same as mmCIF) with one
asymmetric unit of N atoms in one chain and REMARK 350 BIOMT /
_pdbx_struct_oper_list records of the 60 rotations of the icosahedral
group (the 120 unit icosians, q and -q giving one rotation).

    python3 benches/capsid.py 100000 /tmp/capsid.pdb [--cif /tmp/capsid.cif]
    rot assemble /tmp/capsid.pdb -o /tmp/capsid-full.pdb
"""

import itertools
import math
import random
import sys


def icosahedral_rotations():
    phi = (1 + 5 ** 0.5) / 2
    qs = set()
    # 24 Hurwitz units.
    for i in range(4):
        for s in (1, -1):
            q = [0.0] * 4
            q[i] = float(s)
            qs.add(tuple(q))
    for signs in itertools.product((0.5, -0.5), repeat=4):
        qs.add(signs)
    # 96 of the form (0, ±1/2, ±phi/2, ±1/(2 phi)) under even permutations.
    base = (0.0, 0.5, phi / 2, 1 / (2 * phi))
    even = [p for p in itertools.permutations(range(4))
            if sum(1 for a in range(4) for b in range(a + 1, 4) if p[a] > p[b]) % 2 == 0]
    for p in even:
        for signs in itertools.product((1, -1), repeat=3):
            v = [base[0], signs[0] * base[1], signs[1] * base[2], signs[2] * base[3]]
            qs.add(tuple(round(v[p[k]], 12) for k in range(4)))
    assert len(qs) == 120, len(qs)
    mats = []
    seen = set()
    for w, x, y, z in sorted(qs):
        key = tuple(round(c, 9) for c in ((w, x, y, z) if (w, x, y, z) > (0, 0, 0, 0) else (-w, -x, -y, -z)))
        if key in seen:
            continue
        seen.add(key)
        mats.append([
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ])
    assert len(mats) == 60, len(mats)
    # The identity first.
    mats.sort(key=lambda m: -(m[0][0] + m[1][1] + m[2][2]))
    return mats


def atoms(n, seed=1):
    """N atoms in a 60 Å blob centred 140 Å from the origin (a capsid shell)."""
    rng = random.Random(seed)
    for i in range(n):
        r = 30 * rng.random() ** (1 / 3)
        t = math.acos(2 * rng.random() - 1)
        p = 2 * math.pi * rng.random()
        yield (i, 100 + r * math.sin(t) * math.cos(p), 90 + r * math.sin(t) * math.sin(p),
               40 + r * math.cos(t))


def main():
    n = int(sys.argv[1])
    path = sys.argv[2]
    cif = sys.argv[sys.argv.index("--cif") + 1] if "--cif" in sys.argv else None
    mats = icosahedral_rotations()
    with open(path, "w") as f:
        f.write("HEADER    SYNTHETIC ICOSAHEDRAL CAPSID\n")
        f.write("REMARK 350 BIOMOLECULE: 1\nREMARK 350 APPLY THE FOLLOWING TO CHAINS: A\n")
        for k, m in enumerate(mats, 1):
            for i in range(3):
                f.write("REMARK 350   BIOMT%d%4d%10.6f%10.6f%10.6f%15.5f\n"
                        % (i + 1, k, m[i][0], m[i][1], m[i][2], 0.0))
        for i, x, y, z in atoms(n):
            res = i // 8 + 1
            f.write("ATOM  %5d  CA  ALA A%4d    %8.3f%8.3f%8.3f  1.00 20.00           C\n"
                    % ((i + 1) % 100000, res % 10000, x, y, z))
        f.write("END\n")
    if cif:
        with open(cif, "w") as f:
            f.write("data_CAPSID\n#\nloop_\n_pdbx_struct_assembly_gen.assembly_id\n"
                    "_pdbx_struct_assembly_gen.oper_expression\n_pdbx_struct_assembly_gen.asym_id_list\n"
                    "1 '(1-60)' A\n#\nloop_\n_pdbx_struct_oper_list.id\n")
            for i in range(1, 4):
                for j in range(1, 4):
                    f.write("_pdbx_struct_oper_list.matrix[%d][%d]\n" % (i, j))
                f.write("_pdbx_struct_oper_list.vector[%d]\n" % i)
            for k, m in enumerate(mats, 1):
                f.write("%d " % k + " ".join("%.6f %.6f %.6f 0.0" % tuple(m[i]) for i in range(3)) + "\n")
            f.write("#\nloop_\n_atom_site.group_PDB\n_atom_site.id\n_atom_site.type_symbol\n"
                    "_atom_site.label_atom_id\n_atom_site.label_comp_id\n_atom_site.label_asym_id\n"
                    "_atom_site.label_seq_id\n_atom_site.Cartn_x\n_atom_site.Cartn_y\n_atom_site.Cartn_z\n"
                    "_atom_site.occupancy\n_atom_site.B_iso_or_equiv\n_atom_site.auth_seq_id\n"
                    "_atom_site.auth_asym_id\n_atom_site.pdbx_PDB_model_num\n")
            for i, x, y, z in atoms(n):
                res = i // 8 + 1
                f.write("ATOM %d C CA ALA A %d %.3f %.3f %.3f 1.00 20.00 %d A 1\n" % (i + 1, res, x, y, z, res))
            f.write("#\n")


if __name__ == "__main__":
    main()
