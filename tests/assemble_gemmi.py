"""gemmi as the independent reader of `rot assemble`'s mmCIF output.

    python3 assemble_gemmi.py INPUT ASSEMBLY_ID OUTPUT

Checks, with gemmi reading both files:
* the atoms of OUTPUT are those of gemmi's own make_assembly of INPUT's
  assembly ASSEMBLY_ID (same count; the same atoms, matched by residue,
  atom name and position within half a unit of the last written decimal);
* OUTPUT is consistent: every label_asym_id of _atom_site has one
  _struct_asym row, the schemes, _struct_conn and _atom_site_anisotrop
  name only chains and atoms that exist, and OUTPUT's assembly 1 (made by
  gemmi) is OUTPUT itself.
Prints `ok ATOMS CHAINS` or the first problem (exit 1).
"""
import sys

import gemmi


def atoms(model):
    out = []
    for ch in model:
        for res in ch:
            for a in res:
                out.append((res.name, str(res.seqid.num) + res.seqid.icode.strip(),
                            a.name, a.altloc, a.pos.x, a.pos.y, a.pos.z))
    return out


def same_atoms(a, b, tol, what):
    if len(a) != len(b):
        sys.exit(f"{what}: {len(a)} atoms vs {len(b)}")
    key = lambda t: (t[0], t[1], t[2], t[3], round(t[4], 1), round(t[5], 1), round(t[6], 1))
    for x, y in zip(sorted(a, key=key), sorted(b, key=key)):
        if x[:4] != y[:4] or max(abs(x[i] - y[i]) for i in (4, 5, 6)) > tol:
            sys.exit(f"{what}: {x} vs {y}")


def column(block, tag):
    return [gemmi.cif.as_string(v) for v in block.find_values(tag)]


def main():
    src, asm_id, out = sys.argv[1:4]
    ref = gemmi.read_structure(src)
    ref.setup_entities()
    assembly = next(a for a in ref.assemblies if a.name == asm_id)
    how = gemmi.HowToNameCopiedChain.AddNumber
    expected = gemmi.make_assembly(assembly, ref[0], how)
    got = gemmi.read_structure(out)
    # Three decimals written: half of 0.001, plus the rounding of the matrices.
    same_atoms(atoms(expected), atoms(got[0]), 5.1e-4, "assembly vs gemmi's")

    block = gemmi.cif.read(out).sole_block()
    labels = set(column(block, "_atom_site.label_asym_id"))
    asyms = column(block, "_struct_asym.id")
    if sorted(asyms) != sorted(labels):
        sys.exit(f"_struct_asym {sorted(asyms)} vs _atom_site {sorted(labels)}")
    auths = set(column(block, "_atom_site.auth_asym_id"))
    for tag in ["_pdbx_poly_seq_scheme.asym_id", "_pdbx_nonpoly_scheme.asym_id",
                "_struct_conn.ptnr1_label_asym_id", "_struct_conn.ptnr2_label_asym_id",
                "_atom_site_anisotrop.pdbx_label_asym_id"]:
        extra = set(column(block, tag)) - labels
        if extra:
            sys.exit(f"{tag} names chains not in _atom_site: {sorted(extra)}")
    for tag in ["_pdbx_poly_seq_scheme.pdb_strand_id", "_pdbx_nonpoly_scheme.pdb_strand_id",
                "_atom_site_anisotrop.pdbx_auth_asym_id"]:
        extra = set(column(block, tag)) - auths
        if extra:
            sys.exit(f"{tag} names chains not in _atom_site: {sorted(extra)}")
    strands = {s for v in column(block, "_entity_poly.pdbx_strand_id") for s in v.split(",")}
    if strands - auths:
        sys.exit(f"_entity_poly.pdbx_strand_id names {sorted(strands - auths)}")
    ids = set(column(block, "_atom_site.id"))
    aniso = column(block, "_atom_site_anisotrop.id")
    if not set(aniso) <= ids or len(aniso) != len(set(aniso)):
        sys.exit("_atom_site_anisotrop ids are not distinct atoms of _atom_site")
    conn = column(block, "_struct_conn.id")
    if len(conn) != len(set(conn)):
        sys.exit("_struct_conn ids repeat")
    # The output is its own assembly 1.
    if [a.name for a in got.assemblies] != ["1"]:
        sys.exit(f"assemblies {[a.name for a in got.assemblies]}")
    again = gemmi.make_assembly(got.assemblies[0], got[0], how)
    same_atoms(atoms(got[0]), atoms(again), 1e-9, "output vs its assembly 1")
    print("ok", len(atoms(got[0])), len(got[0]))


main()
