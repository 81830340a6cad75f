//! Space groups against gemmi: every one of the 564 settings' operators
//! (rotcore expands the Hall symbol; gemmi's own expansion is in
//! `data/spacegroups.txt`, written by `data/spacegroups.py`), and gemmi's
//! `find_spacegroup_by_name` answer for ~2,700 spellings. Also the
//! "into the cell" arithmetic of `UnitCell`.

mod common;

use common::vec_seed;
use proptest::prelude::*;
use rotcore::{SettingPreference, SpaceGroup, SymOp, SymOpGroup, SymmetryError, UnitCell, Vec3};

const DATA: &str = include_str!("data/spacegroups.txt");

/// One `S` line: a setting as gemmi has it.
struct Setting<'a> {
    number: u8,
    ccp4: u16,
    hm: &'a str,
    ext: Option<char>,
    qualifier: &'a str,
    hall: &'a str,
    /// gemmi's operators, sym_ops × cen_ops, reduced modulo the lattice.
    ops: Vec<SymOp>,
}

fn settings() -> Vec<Setting<'static>> {
    DATA.lines()
        .filter_map(|l| l.strip_prefix("S|"))
        .map(|l| {
            let f: Vec<&str> = l.split('|').collect();
            let sym: Vec<SymOp> = f[6].split(' ').map(|t| t.parse().unwrap()).collect();
            let mut ops = Vec::new();
            for c in f[7].split(';') {
                let c: Vec<i32> = c.split(',').map(|v| v.parse().unwrap()).collect();
                let centring = SymOp::IDENTITY.with_translation_24ths([c[0], c[1], c[2]]);
                ops.extend(sym.iter().map(|s| (centring * *s).reduced()));
            }
            Setting {
                number: f[0].parse().unwrap(),
                ccp4: f[1].parse().unwrap(),
                hm: f[2],
                ext: f[3].chars().next(),
                qualifier: f[4],
                hall: f[5],
                ops,
            }
        })
        .collect()
}

/// The same operators modulo the lattice (both reduced, no duplicates).
fn assert_same_ops(ours: &SymOpGroup, gemmi: &[SymOp], what: &str) {
    let mut distinct = gemmi.to_vec();
    distinct.sort_by_key(|o| (o.rotation(), o.translation_24ths()));
    distinct.dedup();
    assert_eq!(
        distinct.len(),
        gemmi.len(),
        "{what}: gemmi lists duplicates"
    );
    assert_eq!(ours.order(), gemmi.len(), "{what}: order");
    for op in gemmi {
        assert!(ours.contains(op), "{what}: {op} missing");
    }
}

#[test]
fn every_setting_has_gemmis_operators() {
    let table = settings();
    assert_eq!(table.len(), 564);
    assert_eq!(SpaceGroup::settings().count(), table.len());
    let mut numbers = [false; 231];
    for (sg, g) in SpaceGroup::settings().zip(&table) {
        let what = format!("{sg} ({})", g.hall);
        assert_eq!(
            (sg.number(), sg.ccp4_number(), sg.hm(), sg.extension()),
            (g.number, g.ccp4, g.hm, g.ext),
            "{what}"
        );
        assert_eq!((sg.qualifier(), sg.hall()), (g.qualifier, g.hall), "{what}");
        let ops = sg.operators();
        assert_same_ops(&ops, &g.ops, &what);
        // A group: closed under composition modulo the lattice.
        SymOpGroup::<192>::try_from_ops(ops.ops()).unwrap();
        assert!(ops.ops()[0].is_identity());
        numbers[usize::from(g.number)] = true;
    }
    assert!(numbers[1..].iter().all(|&seen| seen), "all 230 groups");
}

#[test]
fn hall_symbols_resolve_to_their_operators() {
    for g in settings() {
        let by_hall = SpaceGroup::from_hall(g.hall).unwrap();
        // The (first) setting spelt with that Hall symbol, not only one
        // with its operators (a few settings share a Hall symbol: `C m c a`
        // and `C m c e`).
        let spelt = SpaceGroup::settings().find(|s| s.hall() == g.hall).unwrap();
        assert_eq!(by_hall, spelt, "{}", g.hall);
        assert_same_ops(&by_hall.operators(), &g.ops, g.hall);
        let forced = SpaceGroup::from_symbol(&format!("Hall: {}", g.hall)).unwrap();
        assert_eq!(forced, by_hall);
        // Other spellings: `=` for `"`, doubled spaces.
        let respelt = g.hall.replace('"', "=").replace(' ', "  ");
        assert_eq!(SpaceGroup::from_hall(&respelt).unwrap(), by_hall);
    }
}

/// Each text is refused as a Hall symbol (`SymmetryError::Hall`).
fn assert_not_hall(texts: &[&str]) {
    for bad in texts {
        assert!(
            matches!(
                SymOpGroup::<192>::from_hall(bad),
                Err(SymmetryError::Hall { .. })
            ),
            "{bad}"
        );
    }
}

#[test]
fn hall_symbols_not_tabulated_are_matched_by_operators() {
    // P 61 2 2 with the origin moved along c by 1/12 twice over.
    let sg = SpaceGroup::from_hall("P 61 2 (0 0 -1)").unwrap();
    assert_eq!(sg.to_string(), "P 61 2 2");
    // The reference P 21/c written with the inversion last.
    assert_eq!(
        SpaceGroup::from_hall("P 2ybc -1").unwrap().hm(),
        "P 1 21/c 1"
    );
    assert!(matches!(
        SpaceGroup::from_hall("P 7"),
        Err(SymmetryError::Hall { position: 2, .. })
    ));
    assert!(matches!(
        SpaceGroup::from_hall("Q 2"),
        Err(SymmetryError::Hall { position: 0, .. })
    ));
    assert!(SpaceGroup::from_hall("P 2 (0 0 1").is_err());
    assert!(SpaceGroup::from_hall("P").is_err());
    // The byte offset points at the offending character: after a minus
    // sign, and inside a matrix symbol.
    for (text, position) in [
        ("P -5", 3),
        ("P 2k", 3),
        ("-P -3q", 5),
        ("P 4 2 -7", 7),
        ("P 2 (0 0 1", 10),
        ("P 2 (0 0)", 5),
    ] {
        let got = SpaceGroup::from_hall(text);
        assert!(
            matches!(got, Err(SymmetryError::Hall { position: p, .. }) if p == position),
            "{text}: {got:?}"
        );
    }
}

/// A onefold is the identity whatever axis it names, `'`, `"` and `*`
/// included: the group is the one without it. Other orders along those
/// axes are refused unless 2 (`'`, `"`) or 3 (`*`).
#[test]
fn a_onefold_about_any_axis_is_the_identity() {
    for (with, without) in [
        ("P 2 1'", "P 2"),
        ("P 3 1\"", "P 3"),
        ("P 4 1*", "P 4"),
        ("-P 2 1x", "-P 2"),
    ] {
        let a = SymOpGroup::<192>::from_hall(with).unwrap();
        let b = SymOpGroup::<192>::from_hall(without).unwrap();
        assert_eq!(a.ops(), b.ops(), "{with}");
    }
    // Only twofolds lie along ' and ", only threefolds along *.
    assert_not_hall(&["P 2 4'", "P 2 3\"", "P 4 6'", "P 2*", "P 4*", "P 2 2 6*"]);
}

#[test]
fn symbols_resolve_as_gemmis_find_spacegroup_by_name() {
    let all: Vec<SpaceGroup> = SpaceGroup::settings().collect();
    let mut checked = 0;
    for line in DATA.lines().filter_map(|l| l.strip_prefix("Q|")) {
        let f: Vec<&str> = line.split('|').collect();
        let (query, alpha, gamma): (&str, f64, f64) =
            (f[0], f[1].parse().unwrap(), f[2].parse().unwrap());
        let expected: i64 = f[3].parse().unwrap();
        let found = if alpha == 0.0 {
            SpaceGroup::from_symbol(query)
        } else {
            let cell = UnitCell::try_new(50.0, 50.0, 50.0, alpha, alpha, gamma).unwrap();
            SpaceGroup::from_symbol_for_cell(query, &cell)
        };
        match usize::try_from(expected) {
            Ok(i) => assert_eq!(found, Ok(all[i]), "{query:?} ({alpha}, {gamma})"),
            // Beyond gemmi: full symbols (checked below) and Hall symbols.
            Err(_) if query.contains('/') => {}
            Err(_) => assert_eq!(found, Err(SymmetryError::UnknownSpaceGroup), "{query:?}"),
        }
        checked += 1;
    }
    assert!(checked > 2000, "{checked} queries");
}

#[test]
fn every_extended_symbol_names_its_setting() {
    for sg in SpaceGroup::settings() {
        assert_eq!(SpaceGroup::from_symbol(&sg.to_string()), Ok(sg), "{sg}");
    }
}

#[test]
fn bare_symbols_mean_origin_choice_1_and_hexagonal_axes() {
    for sg in SpaceGroup::settings() {
        if let Some(e @ ('1' | 'H')) = sg.extension() {
            assert_eq!(SpaceGroup::from_symbol(sg.hm()).unwrap(), sg, "{sg} ({e})");
        }
    }
}

#[test]
fn full_symbols_reduce_to_the_short_ones() {
    // ITA Vol. A, Table 4.3.2.1 (full → short).
    for (full, short) in [
        ("P 21/b 21/c 21/a", "P b c a"),
        ("P 2/m 2/m 2/m", "P m m m"),
        ("P 21/m 21/m 2/n", "P m m n:1"),
        ("C 2/m 2/c 21/a", "C m c a"),
        ("P 4/m 2/m 2/m", "P 4/m m m"),
        ("I 41/a 2/m 2/d", "I 41/a m d:1"),
        ("P 6/m 2/c 2/c", "P 6/m c c"),
        ("P 63/m 2/m 2/c", "P 63/m m c"),
        ("P -3 2/m 1", "P -3 m 1"),
        ("R -3 2/c", "R -3 c:H"),
        ("F 4/m -3 2/m", "F m -3 m"),
        ("F 41/d -3 2/m", "F d -3 m:1"),
        ("I 41/a -3 2/d", "I a -3 d"),
    ] {
        let sg = SpaceGroup::from_symbol(full).unwrap();
        assert_eq!(sg.to_string(), short, "{full}");
        assert_eq!(sg, SpaceGroup::from_symbol(short).unwrap());
    }
}

#[test]
fn numbers_give_the_reference_setting() {
    let table = settings();
    for n in 1..=230_u32 {
        let sg = SpaceGroup::from_number(n).unwrap();
        let first = table.iter().position(|g| u32::from(g.number) == n).unwrap();
        assert_eq!(sg, SpaceGroup::settings().nth(first).unwrap());
        assert_eq!(SpaceGroup::from_symbol(&n.to_string()), Ok(sg));
    }
    assert!(SpaceGroup::from_number(0).is_err());
    assert!(SpaceGroup::from_number(231).is_err());
}

fn triclinic() -> UnitCell<f64> {
    UnitCell::try_new(31.0, 47.0, 53.0, 71.0, 83.0, 101.0).unwrap()
}

proptest! {
    /// `p + shift_into_cell(p)` has fractional coordinates in [0, 1), and
    /// the shift is a whole lattice vector.
    #[test]
    fn shift_into_cell_lands_in_the_cell(p in vec_seed(500.0)) {
        let cell = triclinic();
        let p = Vec3::new(p[0], p[1], p[2]);
        let n = cell.lattice_translation_into_cell(p).unwrap();
        for v in [n.x, n.y, n.z] {
            prop_assert_eq!(v, v.round());
        }
        // The reference: floor of the fractional coordinates, in f64.
        let f = cell.to_fractional(p);
        prop_assert_eq!(n, Vec3::new(-f.x.floor(), -f.y.floor(), -f.z.floor()));
        let moved = cell.to_fractional(p + cell.shift_into_cell(p).unwrap());
        for v in [moved.x, moved.y, moved.z] {
            prop_assert!((-1e-9..1.0 + 1e-9).contains(&v), "{}", v);
        }
    }
}

#[test]
fn shift_into_cell_refuses_non_finite_points() {
    let cell = triclinic();
    for p in [
        Vec3::new(f64::NAN, 0.0, 0.0),
        Vec3::new(0.0, f64::INFINITY, 0.0),
    ] {
        assert!(cell.lattice_translation_into_cell(p).is_none());
        assert!(cell.shift_into_cell(p).is_none());
    }
    // f32 cells too.
    let c32 = UnitCell::try_new(10.0_f32, 10.0, 10.0, 90.0, 90.0, 90.0).unwrap();
    assert_eq!(
        c32.lattice_translation_into_cell(Vec3::new(-0.5, 10.0, 25.0)),
        Some(Vec3::new(1.0, -1.0, -2.0))
    );
}

proptest! {
    /// Any text, and text made of symbol characters, gives a setting or an
    /// error, never a panic; a found setting's symbol reads back to it.
    #[test]
    fn any_text_is_read_or_refused(
        text in any::<String>(),
        symbol in "[-PABCIRFHpa-z0-9 /:'\"*()=^]{0,24}",
    ) {
        for s in [text.as_str(), symbol.as_str()] {
            if let Ok(sg) = SpaceGroup::from_symbol(s) {
                let again = SpaceGroup::from_symbol(&sg.to_string()).unwrap();
                let (a, b) = (again.operators(), sg.operators());
                prop_assert_eq!(a.ops(), b.ops());
            }
            let _ = SpaceGroup::from_hall(s);
            let _ = SymOpGroup::<192>::from_hall(s);
        }
    }
}

/// `'` and `"` after an x or a y axis (ITB Table A1.4.2.5: the face
/// diagonals b − c, b + c after x and c − a, c + a after y), and the S and T
/// lattices of Table A1.4.2.2 (rhombohedral centrings in their other
/// settings): none of the tabulated Hall symbols uses them.
#[test]
fn diagonal_axes_after_x_and_y_and_the_s_and_t_lattices() {
    let op = |s: &str| s.parse::<SymOp>().unwrap();
    for (hall, has) in [
        ("P 2x 2'", "-x,-z,-y"),
        ("P 2x 2\"", "-x,z,y"),
        ("P 2y 2'", "-z,-y,-x"),
        ("P 2y 2\"", "z,-y,x"),
        ("S 1", "x+1/3,y+1/3,z+2/3"),
        ("S 1", "x+2/3,y+2/3,z+1/3"),
        ("T 1", "x+1/3,y+2/3,z+1/3"),
        ("T 1", "x+2/3,y+1/3,z+2/3"),
    ] {
        let g = SymOpGroup::<192>::from_hall(hall).unwrap();
        assert!(g.contains(&op(has)), "{hall} lacks {has}");
    }
    assert_eq!(SymOpGroup::<192>::from_hall("P 2x 2'").unwrap().order(), 4);
    assert_eq!(SymOpGroup::<192>::from_hall("S 1").unwrap().order(), 3);
    assert_eq!(SymOpGroup::<192>::from_hall("T 3").unwrap().order(), 9);
}

/// A matrix symbol's characters after the order: one screw digit right
/// after it and below it, one axis, then translations; `z`, `'` (or `^`)
/// and `"` (or `=`) as ITB writes them. Anything else is refused.
#[test]
fn matrix_symbols_take_one_screw_and_one_axis() {
    let op = |s: &str| s.parse::<SymOp>().unwrap();
    let g = |s: &str| SymOpGroup::<192>::from_hall(s).unwrap();
    assert_eq!(g("P 2z").ops(), g("P 2").ops());
    assert_eq!(g("P 4z 2x").ops(), g("P 4 2").ops());
    assert!(g("P 3 2'").contains(&op("-y,-x,-z")));
    assert_eq!(g("P 3 2^").ops(), g("P 3 2'").ops());
    assert!(g("P 3 2\"").contains(&op("y,x,-z")));
    assert_eq!(g("P 3 2=").ops(), g("P 3 2\"").ops());
    assert!(g("P 61").contains(&op("x-y,x,z+1/6")));
    assert!(g("P 65").contains(&op("x-y,x,z+5/6")));
    assert_not_hall(&["P 22", "P 35", "P 44", "P 612", "P 2xy", "P 2x'", "P 31x2"]);
}

/// gemmi's rule for a bare R symbol, γ < 1.125 α means rhombohedral axes,
/// at its edge (the cells of the gemmi queries are far from it).
#[test]
fn a_bare_r_symbol_follows_the_cell_at_the_rules_edge() {
    for (alpha, gamma, hall) in [
        (100.0, 112.4, "P 3*"),
        (100.0, 112.5, "R 3"),
        (100.0, 113.0, "R 3"),
        (60.0, 67.4, "P 3*"),
        (60.0, 67.6, "R 3"),
    ] {
        let cell = UnitCell::try_new(50.0_f64, 50.0, 50.0, alpha, alpha, gamma).unwrap();
        let sg = SpaceGroup::from_symbol_for_cell("R 3", &cell).unwrap();
        assert_eq!(sg.hall(), hall, "α {alpha}, γ {gamma}");
    }
}

/// H-M queries are read up to 48 bytes after the lattice letter (the
/// longest tabulated symbol has 16), inner spaces included; longer ones
/// are no symbol.
#[test]
fn hm_queries_are_read_up_to_their_length_limit() {
    let want = SpaceGroup::from_symbol("P 21 21 21").unwrap();
    // Spaces inside the symbol (the ends are trimmed before the query).
    let padded = |len: usize| format!("P{}21 21 21", " ".repeat(len - 9));
    assert_eq!(SpaceGroup::from_symbol(&padded(49)), Ok(want));
    assert_eq!(
        SpaceGroup::from_symbol(&padded(50)),
        Err(SymmetryError::UnknownSpaceGroup)
    );
}

/// IT 1952's `3` for `-3` is read in second place only (`P m 3` is
/// `P m -3`): in first place it names no group (`P 4 3 m` is not
/// `P -4 3 m`, `P 6 m 2` is not `P -6 m 2`).
#[test]
fn a_bare_3_stands_for_minus_3_in_second_place_only() {
    assert_eq!(
        SpaceGroup::from_symbol("P m 3").unwrap().hm(),
        SpaceGroup::from_symbol("P m -3").unwrap().hm()
    );
    for query in ["P 4 3 m", "P 6 m 2", "P 3 3", "F m 3 3"] {
        assert_eq!(
            SpaceGroup::from_symbol(query),
            Err(SymmetryError::UnknownSpaceGroup),
            "{query}"
        );
    }
}

/// Origin choice 2 and rhombohedral axes are preferred only where a group
/// has them: the setting after origin choice 1 or after the hexagonal
/// axes, and no other.
#[test]
fn setting_preferences_step_only_where_a_group_has_the_choice() {
    let both = SettingPreference {
        origin_choice_2: true,
        rhombohedral_axes: true,
    };
    let with = |s: &str| SpaceGroup::from_symbol_with(s, both).unwrap();
    assert_eq!(with("F d -3 m").extension(), Some('2'));
    assert_eq!(with("P n n n").extension(), Some('2'));
    assert_eq!(with("R 3").extension(), Some('R'));
    for plain in ["P 21 21 21", "P 1", "C 1 2/c 1", "P 63/m m c", "I a -3 d"] {
        assert_eq!(
            with(plain),
            SpaceGroup::from_symbol(plain).unwrap(),
            "{plain}"
        );
    }
}
