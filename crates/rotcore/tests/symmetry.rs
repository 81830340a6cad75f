//! Symmetry operators against International Tables Vol. A: every general
//! position of one space group per crystal system (plus P 31 2 1,
//! P 61 2 2, I 41/a, F d -3 m, R -3 in hexagonal axes), written down from the
//! tables. For each: the triplet round-trips, the closure has the tabulated
//! order, the classification agrees with what follows from R and t by hand
//! (type from trace and determinant, axis in the null space of Rp − I, w
//! from the sum Σ Rᵏ t, the element fixed by (R, t − w)), op · op⁻¹ = 1,
//! and the Cartesian form is orthogonal for a cell of the system.

#![allow(clippy::needless_range_loop)] // indices pair parts of one operator

use rotcore::{
    CartesianOp, CrystalSystem, Element, Fraction, RotationType, Sense, SymOp, SymOpGroup,
    SymmetryError, UnitCell, Vec3,
};

struct Group {
    name: &'static str,
    /// Centring vectors (besides 0,0,0).
    centring: &'static [&'static str],
    /// The coordinate triplets of the general position, ITA order.
    ops: &'static [&'static str],
    /// Order modulo integer translations (multiplicity of the general position).
    order: usize,
    point_group: &'static str,
    system: CrystalSystem,
    cell: [f64; 6],
}

const P_1BAR: Group = Group {
    name: "P -1",
    centring: &[],
    ops: &["x,y,z", "-x,-y,-z"],
    order: 2,
    point_group: "-1",
    system: CrystalSystem::Triclinic,
    cell: [31.2, 41.7, 52.3, 77.1, 83.4, 69.9],
};

const P_21C: Group = Group {
    name: "P 1 21/c 1",
    centring: &[],
    ops: &["x,y,z", "-x,y+1/2,-z+1/2", "-x,-y,-z", "x,-y+1/2,z+1/2"],
    order: 4,
    point_group: "2/m",
    system: CrystalSystem::Monoclinic,
    cell: [40.0, 50.0, 60.0, 90.0, 103.5, 90.0],
};

const PNMA: Group = Group {
    name: "P n m a",
    centring: &[],
    ops: &[
        "x,y,z",
        "-x+1/2,-y,z+1/2",
        "-x,y+1/2,-z",
        "x+1/2,-y+1/2,-z+1/2",
        "-x,-y,-z",
        "x+1/2,y,-z+1/2",
        "x,-y+1/2,z",
        "-x+1/2,y+1/2,z+1/2",
    ],
    order: 8,
    point_group: "mmm",
    system: CrystalSystem::Orthorhombic,
    cell: [10.0, 20.0, 30.0, 90.0, 90.0, 90.0],
};

const P212121: Group = Group {
    name: "P 21 21 21",
    centring: &[],
    ops: &[
        "x,y,z",
        "-x+1/2,-y,z+1/2",
        "-x,y+1/2,-z+1/2",
        "x+1/2,-y+1/2,-z",
    ],
    order: 4,
    point_group: "222",
    system: CrystalSystem::Orthorhombic,
    cell: [51.2, 62.3, 73.4, 90.0, 90.0, 90.0],
};

const I41A: Group = Group {
    name: "I 41/a (origin choice 2)",
    centring: &["x+1/2,y+1/2,z+1/2"],
    ops: &[
        "x,y,z",
        "-x+1/2,-y,z+1/2",
        "-y+3/4,x+1/4,z+1/4",
        "y+3/4,-x+3/4,z+3/4",
        "-x,-y,-z",
        "x+1/2,y,-z+1/2",
        "y+1/4,-x+3/4,-z+3/4",
        "-y+1/4,x+1/4,-z+1/4",
    ],
    order: 16,
    point_group: "4/m",
    system: CrystalSystem::Tetragonal,
    cell: [60.0, 60.0, 90.0, 90.0, 90.0, 90.0],
};

const P3121: Group = Group {
    name: "P 31 2 1",
    centring: &[],
    ops: &[
        "x,y,z",
        "-y,x-y,z+1/3",
        "-x+y,-x,z+2/3",
        "y,x,-z",
        "x-y,-y,-z+2/3",
        "-x,-x+y,-z+1/3",
    ],
    order: 6,
    point_group: "32",
    system: CrystalSystem::Trigonal,
    cell: [65.0, 65.0, 80.0, 90.0, 90.0, 120.0],
};

const R3BAR: Group = Group {
    name: "R -3 (hexagonal axes)",
    centring: &["x+2/3,y+1/3,z+1/3", "x+1/3,y+2/3,z+2/3"],
    ops: &[
        "x,y,z",
        "-y,x-y,z",
        "-x+y,-x,z",
        "-x,-y,-z",
        "y,-x+y,-z",
        "x-y,x,-z",
    ],
    order: 18,
    point_group: "-3",
    system: CrystalSystem::Trigonal,
    cell: [100.0, 100.0, 45.0, 90.0, 90.0, 120.0],
};

const P6122: Group = Group {
    name: "P 61 2 2",
    centring: &[],
    ops: &[
        "x,y,z",
        "-y,x-y,z+1/3",
        "-x+y,-x,z+2/3",
        "-x,-y,z+1/2",
        "y,-x+y,z+5/6",
        "x-y,x,z+1/6",
        "y,x,-z+1/3",
        "x-y,-y,-z",
        "-x,-x+y,-z+2/3",
        "-y,-x,-z+5/6",
        "-x+y,y,-z+1/2",
        "x,x-y,-z+1/6",
    ],
    order: 12,
    point_group: "622",
    system: CrystalSystem::Hexagonal,
    cell: [90.0, 90.0, 120.0, 90.0, 90.0, 120.0],
};

const FD3M: Group = Group {
    name: "F d -3 m (origin choice 2)",
    centring: &["x,y+1/2,z+1/2", "x+1/2,y,z+1/2", "x+1/2,y+1/2,z"],
    ops: &[
        "x,y,z",
        "-x+3/4,-y+1/4,z+1/2",
        "-x+1/4,y+1/2,-z+3/4",
        "x+1/2,-y+3/4,-z+1/4",
        "z,x,y",
        "z+1/2,-x+3/4,-y+1/4",
        "-z+3/4,-x+1/4,y+1/2",
        "-z+1/4,x+1/2,-y+3/4",
        "y,z,x",
        "-y+1/4,z+1/2,-x+3/4",
        "y+1/2,-z+3/4,-x+1/4",
        "-y+3/4,-z+1/4,x+1/2",
        "y+3/4,x+1/4,-z+1/2",
        "-y,-x,-z",
        "y+1/4,-x+1/2,z+3/4",
        "-y+1/2,x+3/4,z+1/4",
        "x+3/4,z+1/4,-y+1/2",
        "-x+1/2,z+3/4,y+1/4",
        "-x,-z,-y",
        "x+1/4,-z+1/2,y+3/4",
        "z+3/4,y+1/4,-x+1/2",
        "z+1/4,-y+1/2,x+3/4",
        "-z+1/2,y+3/4,x+1/4",
        "-z,-y,-x",
        "-x,-y,-z",
        "x+1/4,y+3/4,-z+1/2",
        "x+3/4,-y+1/2,z+1/4",
        "-x+1/2,y+1/4,z+3/4",
        "-z,-x,-y",
        "-z+1/2,x+1/4,y+3/4",
        "z+1/4,x+3/4,-y+1/2",
        "z+3/4,-x+1/2,y+1/4",
        "-y,-z,-x",
        "y+3/4,-z+1/2,x+1/4",
        "-y+1/2,z+1/4,x+3/4",
        "y+1/4,z+3/4,-x+1/2",
        "-y+1/4,-x+3/4,z+1/2",
        "y,x,z",
        "-y+3/4,x+1/2,-z+1/4",
        "y+1/2,-x+1/4,-z+3/4",
        "-x+1/4,-z+3/4,y+1/2",
        "x+1/2,-z+1/4,-y+3/4",
        "x,z,y",
        "-x+3/4,z+1/2,-y+1/4",
        "-z+1/4,-y+3/4,x+1/2",
        "-z+3/4,y+1/2,-x+1/4",
        "z+1/2,-y+1/4,-x+3/4",
        "z,y,x",
    ],
    order: 192,
    point_group: "m-3m",
    system: CrystalSystem::Cubic,
    cell: [110.0, 110.0, 110.0, 90.0, 90.0, 90.0],
};

const GROUPS: [&Group; 9] = [
    &P_1BAR, &P_21C, &PNMA, &P212121, &I41A, &P3121, &R3BAR, &P6122, &FD3M,
];

fn op(s: &str) -> SymOp {
    s.parse().unwrap_or_else(|e| panic!("{s}: {e}"))
}

/// The listed operators times the centring vectors.
fn full_list(g: &Group) -> Vec<SymOp> {
    let mut v = Vec::new();
    for c in std::iter::once("x,y,z").chain(g.centring.iter().copied()) {
        for s in g.ops {
            v.push((op(c) * op(s)).reduced());
        }
    }
    v
}

type M = [[i64; 3]; 3];

fn rot(o: &SymOp) -> M {
    o.rotation().map(|r| r.map(i64::from))
}
fn mul(a: &M, b: &M) -> M {
    let mut m = [[0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            m[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    m
}
fn mulv(a: &M, v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| (0..3).map(|k| a[i][k] as f64 * v[k]).sum())
}
fn det(m: &M) -> i64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}
const ID: M = [[1, 0, 0], [0, 1, 0], [0, 0, 1]];

fn fv(f: [Fraction; 3]) -> [f64; 3] {
    f.map(Fraction::to_f64)
}

#[test]
fn every_listed_triplet_round_trips() {
    for g in GROUPS {
        for s in g.ops.iter().chain(g.centring) {
            let o = op(s);
            assert_eq!(o.to_string(), *s, "{}", g.name);
            // Upper case, spaces, translation first; and the (R|t) form.
            let shouty = s.to_uppercase().replace(',', " , ");
            assert_eq!(op(&shouty), o, "{}: {shouty}", g.name);
            assert_eq!(op(&o.seitz().to_string()), o, "{}", g.name);
            let m = o.to_matrix4::<f64>();
            let flat: Vec<String> = m.m.iter().flatten().map(|v| format!("{v}")).collect();
            assert_eq!(op(&flat.join(" ")), o, "{}: 4x4", g.name);
        }
    }
}

#[test]
fn closure_gives_the_tabulated_order_and_point_group() {
    for g in GROUPS {
        let list = full_list(g);
        let grp =
            SymOpGroup::<192>::try_from_ops(&list).unwrap_or_else(|e| panic!("{}: {e}", g.name));
        assert_eq!(grp.order(), g.order, "{}", g.name);
        // Generated from the listed operators and centrings: the same set.
        let gens: Vec<SymOp> = g.ops.iter().chain(g.centring).map(|s| op(s)).collect();
        let closed = SymOpGroup::<192>::generate(&gens).unwrap();
        assert_eq!(closed.order(), g.order, "{}", g.name);
        assert!(list.iter().all(|o| closed.contains(o)), "{}", g.name);
        assert_eq!(closed.centring_translations().count(), 1 + g.centring.len());
        let pg = closed.point_group();
        assert_eq!(pg.order(), g.ops.len(), "{}", g.name);
        assert_eq!(pg.name(), Some(g.point_group), "{}", g.name);
        assert_eq!(pg.crystal_system(), Some(g.system), "{}", g.name);
        assert_eq!(
            closed.is_centrosymmetric(),
            g.point_group.starts_with('-')
                || g.point_group.contains('/')
                || g.point_group.starts_with('m'),
            "{}",
            g.name
        );
    }
}

#[test]
fn a_bound_below_the_order_is_an_error() {
    let gens: Vec<SymOp> = FD3M.ops.iter().map(|s| op(s)).collect();
    assert_eq!(
        SymOpGroup::<192>::generate_with_limit(&gens, 100).unwrap_err(),
        SymmetryError::TooLarge { limit: 100 }
    );
    // A translation that is not a lattice vector generates an infinite set
    // unless it has finite order modulo the lattice: 1/24 steps give 24.
    let g = SymOpGroup::<192>::generate(&[op("x+1/24,y,z")]).unwrap();
    assert_eq!(g.order(), 24);
}

#[test]
fn subsets_that_are_not_groups_are_refused() {
    let ops: Vec<SymOp> = P6122.ops[..5].iter().map(|s| op(s)).collect();
    assert!(matches!(
        SymOpGroup::<192>::try_from_ops(&ops),
        Err(SymmetryError::NotClosed { .. })
    ));
    assert_eq!(
        SymOpGroup::<192>::try_from_ops(&[]).unwrap_err(),
        SymmetryError::Empty
    );
}

/// Type from the table of (det, trace), written out independently here.
fn expected_type(d: i64, tr: i64) -> RotationType {
    match (d, tr) {
        (1, 3) => RotationType::One,
        (1, -1) => RotationType::Two,
        (1, 0) => RotationType::Three,
        (1, 1) => RotationType::Four,
        (1, 2) => RotationType::Six,
        (-1, -3) => RotationType::Inversion,
        (-1, 1) => RotationType::Mirror,
        (-1, 0) => RotationType::MinusThree,
        (-1, -1) => RotationType::MinusFour,
        (-1, -2) => RotationType::MinusSix,
        _ => panic!("not crystallographic"),
    }
}

#[test]
fn classification_follows_from_r_and_t() {
    for g in GROUPS {
        for o in full_list(g) {
            let info = o.classify();
            let r = rot(&o);
            let d = det(&r);
            let tr = r[0][0] + r[1][1] + r[2][2];
            assert_eq!(info.rotation_type, expected_type(d, tr), "{} {o}", g.name);
            let n = info.rotation_type.order();
            // Rⁿ = I and no smaller power is.
            let mut p = ID;
            for k in 1..=n {
                p = mul(&p, &r);
                assert_eq!(p == ID, k == n, "{} {o}: R^{k}", g.name);
            }
            // Axis: Rp u = u, primitive, first nonzero positive.
            let u = info.axis.map(i64::from);
            if n > 2 || matches!(info.rotation_type, RotationType::Two | RotationType::Mirror) {
                assert_ne!(u, [0; 3], "{} {o}", g.name);
                let rpu: Vec<i64> = (0..3)
                    .map(|i| d * (0..3).map(|k| r[i][k] * u[k]).sum::<i64>())
                    .collect();
                assert_eq!(rpu, u.to_vec(), "{} {o}: axis", g.name);
                let gcd = u.iter().fold(0i64, |a, &b| num_gcd(a, b.abs()));
                assert_eq!(gcd, 1, "{} {o}", g.name);
                assert!(u.iter().find(|c| **c != 0).is_some_and(|c| *c > 0));
            } else {
                assert_eq!(u, [0; 3]);
            }
            // Sense: sign of det[u, x, Rp x] with x off the axis, here the
            // cross product of u with a basis vector.
            if matches!(n, 3 | 4 | 6) {
                let e = if u[0] == 0 && u[1] == 0 {
                    [1, 0, 0]
                } else {
                    [0, 0, 1]
                };
                let x = cross(u, e);
                let rpx: [i64; 3] =
                    [0, 1, 2].map(|i| d * (0..3).map(|k| r[i][k] * x[k]).sum::<i64>());
                let s: i64 = cross(x, rpx).iter().zip(u).map(|(a, b)| a * b).sum();
                let want = if s > 0 {
                    Sense::Positive
                } else {
                    Sense::Negative
                };
                assert_eq!(info.sense, Some(want), "{} {o}", g.name);
            } else {
                assert_eq!(info.sense, None);
            }
            // w = (1/n) Σ Rᵏ t in floating point.
            let t = o.translation_f64();
            let mut sum = [0.0; 3];
            let mut p = ID;
            for _ in 0..n {
                let v = mulv(&p, t);
                for i in 0..3 {
                    sum[i] += v[i];
                }
                p = mul(&p, &r);
            }
            let w = fv(info.intrinsic);
            for i in 0..3 {
                assert!(
                    (w[i] - sum[i] / f64::from(n)).abs() < 1e-12,
                    "{} {o}: w",
                    g.name
                );
                assert!((fv(info.location)[i] - (t[i] - w[i])).abs() < 1e-12);
            }
            // (R, t)ⁿ is the pure translation n·w.
            let pw = o.pow(n as i32);
            assert!(pw.is_translation());
            for (tp, wi) in pw.translation_f64().iter().zip(w) {
                assert!((tp - f64::from(n) * wi).abs() < 1e-12);
            }
            // The element is fixed by (R, t − w).
            let loc = fv(info.location);
            let fixed = |x: [f64; 3]| {
                let y = mulv(&r, x);
                (0..3).all(|i| (y[i] + loc[i] - x[i]).abs() < 1e-12)
            };
            match info.element {
                Element::None => assert!(o.is_translation()),
                Element::Point(p) => assert!(fixed(fv(p))),
                Element::Line { point, direction } => {
                    // Every point of the axis is fixed.
                    let p = fv(point);
                    let q = [0, 1, 2].map(|i| p[i] + 0.37 * f64::from(direction[i]));
                    assert!(fixed(p) && fixed(q), "{} {o}: {}", g.name, info.symbol());
                    assert!(info.rotation_type.is_proper());
                    assert_eq!(direction, info.axis);
                }
                Element::LineAndPoint { point, direction } => {
                    // Only the inversion point is fixed; the axis runs through it.
                    assert!(fixed(fv(point)), "{} {o}: {}", g.name, info.symbol());
                    assert!(!info.rotation_type.is_proper());
                    assert_eq!(direction, info.axis);
                }
                Element::Plane { normal, offset } => {
                    // Three points of the plane (two directions in it).
                    let h = normal.map(f64::from);
                    let k = (0..3).rev().find(|&i| normal[i] != 0).unwrap();
                    let mut base = [0.0; 3];
                    base[k] = offset.to_f64() / h[k];
                    assert!(fixed(base), "{} {o}", g.name);
                    for j in (0..3).filter(|&j| j != k) {
                        let mut p = base;
                        p[j] += 0.41;
                        p[k] -= 0.41 * h[j] / h[k];
                        assert!(fixed(p), "{} {o}: {}", g.name, info.symbol());
                    }
                }
            }
            // Composition with the inverse is the identity (exactly, not
            // only modulo the lattice), both ways.
            assert!((o * o.inverse()).is_identity());
            assert!((o.inverse() * o).is_identity());
            assert!(o.pow(-1) == o.inverse());
        }
    }
}

fn num_gcd(a: i64, b: i64) -> i64 {
    if b == 0 {
        a
    } else {
        num_gcd(b, a % b)
    }
}
fn cross(a: [i64; 3], b: [i64; 3]) -> [i64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// ITA symbols worked out by hand from R and t (see the derivation notes in
/// each line: w from the sum, the element from (I − R) x = t − w).
#[test]
fn symbols_match_hand_derivations() {
    let cases = [
        // P 31 2 1
        ("-y,x-y,z+1/3", "3+(0,0,1/3) 0,0,z"),
        ("-x+y,-x,z+2/3", "3-(0,0,2/3) 0,0,z"),
        ("y,x,-z", "2 x,x,0"),
        ("x-y,-y,-z+2/3", "2 x,0,1/3"),
        ("-x,-x+y,-z+1/3", "2 0,y,1/6"),
        // P 61 2 2
        ("-x,-y,z+1/2", "2(0,0,1/2) 0,0,z"),
        ("y,-x+y,z+5/6", "6-(0,0,5/6) 0,0,z"),
        ("x-y,x,z+1/6", "6+(0,0,1/6) 0,0,z"),
        ("y,x,-z+1/3", "2 x,x,1/6"),
        ("x-y,-y,-z", "2 x,0,0"),
        ("-x,-x+y,-z+2/3", "2 0,y,1/3"),
        ("-y,-x,-z+5/6", "2 x,-x,5/12"),
        ("-x+y,y,-z+1/2", "2 x,2x,1/4"),
        ("x,x-y,-z+1/6", "2 2x,x,1/12"),
        // P n m a
        ("-x+1/2,-y,z+1/2", "2(0,0,1/2) 1/4,0,z"),
        ("-x,y+1/2,-z", "2(0,1/2,0) 0,y,0"),
        ("x+1/2,-y+1/2,-z+1/2", "2(1/2,0,0) x,1/4,1/4"),
        ("-x,-y,-z", "-1 0,0,0"),
        ("x+1/2,y,-z+1/2", "a x,y,1/4"),
        ("x,-y+1/2,z", "m x,1/4,z"),
        ("-x+1/2,y+1/2,z+1/2", "n(0,1/2,1/2) 1/4,y,z"),
        // P 21/c
        ("-x,y+1/2,-z+1/2", "2(0,1/2,0) 0,y,1/4"),
        ("x,-y+1/2,z+1/2", "c x,1/4,z"),
        // I 41/a (origin 2)
        ("-y+3/4,x+1/4,z+1/4", "4+(0,0,1/4) 1/4,1/2,z"),
        ("x+1/2,y,-z+1/2", "a x,y,1/4"),
        ("x+1/2,y+1/2,z+1/2", "t(1/2,1/2,1/2)"),
        // R -3
        ("y,-x+y,-z", "-3+ 0,0,z; 0,0,0"),
        ("x-y,x,-z", "-3- 0,0,z; 0,0,0"),
        ("-y+2/3,x-y+1/3,z+1/3", "3+(0,0,1/3) 1/3,1/3,z"),
        // F d -3 m (origin 2)
        ("z,x,y", "3+ x,x,x"),
        ("-y,-x,-z", "2 x,-x,0"),
        ("y,x,z", "m x,x,z"),
        ("-x+3/4,-y+1/4,z+1/2", "2(0,0,1/2) 3/8,1/8,z"),
        ("y+3/4,x+1/4,-z+1/2", "2(1/2,1/2,0) x,x-1/4,1/4"),
        ("x+1/4,y+3/4,-z+1/2", "d(1/4,3/4,0) x,y,1/4"),
        ("y+1/4,-x+1/2,z+3/4", "4-(0,0,3/4) 3/8,1/8,z"),
        ("-z,-x,-y", "-3+ x,x,x; 0,0,0"),
        ("-y+3/4,x+1/2,-z+1/4", "-4- 1/8,5/8,z; 1/8,5/8,1/8"),
        ("x,y,z", "1"),
    ];
    for (s, want) in cases {
        assert_eq!(op(s).classify().symbol().to_string(), want, "{s}");
    }
}

/// Operators written in a sheared (non-reduced) basis, where an axis or a plane normal has
/// no ±1 component, and a line whose constant follows a positive variable term. Each symbol
/// is worked out by hand below; the element's representative point is the one whose pivot
/// coordinate (the first nonzero of the direction) is 0, as ITA writes `2x,x,1/12`.
#[test]
fn symbols_in_a_sheared_basis_match_hand_derivations() {
    let cases = [
        // (-y, -x, -z) + (1/2, 1/2, 1/2): w = (t + R t)/2 = 0; fixed points (s, 1/2 - s, 1/4).
        ("-y+1/2,-x+1/2,-z+1/2", "2 x,-x+1/2,1/4"),
        // Axis (2, 1, 0), t = (0, 1/24, 0), w = 0: z = 0 and 2y = x + 1/24, so the points
        // (2s, s + 1/48, 0).
        ("x,x-y+1/24,-z", "2 2x,x+1/48,0"),
        // A mirror with normal (2, -5, 0): -x + 5y = x, so y = 2x/5.
        ("-x+5y,y,z", "m x,2/5x,z"),
        // The same with t = (0, 1/24, 0): w = (t + R t)/2 = (5/48, 1/24, 0), t - w =
        // (-5/48, 0, 0); -x + 5y - 5/48 = x gives y = 2x/5 + 1/48.
        ("-x+5y,y+1/24,z", "g(5/48,1/24,0) x,2/5x+1/48,z"),
        // -3 about (4, 1, 1) (its sense is the classifier's, checked against R in
        // classification_follows_from_r_and_t): the centre p = (5/24, -1/12, 1/12) is fixed (R p + t = p), and
        // the line through it with x = 0 is p - (5/96)(4, 1, 1) = (0, -13/96, 1/32).
        (
            "-3x-y+9z,-z,-x+3z+1/24",
            "-3- 4x,x-13/96,x+1/32; 5/24,-1/12,1/12",
        ),
    ];
    for (s, want) in cases {
        assert_eq!(op(s).classify().symbol().to_string(), want, "{s}");
    }
}

#[test]
fn cartesian_forms_are_orthogonal_for_the_cell() {
    for g in GROUPS {
        let [a, b, c, al, be, ga] = g.cell;
        let cell = UnitCell::try_new(a, b, c, al, be, ga).unwrap();
        // O⁻¹ O = I and the columns of O have the edge lengths.
        let o = cell.orthogonalisation();
        let prod = cell.fractionalisation().mul_mat(o);
        assert!(prod.max_abs_diff(&rotcore::Matrix3::IDENTITY) < 1e-13);
        for (j, len) in [a, b, c].iter().enumerate() {
            assert!((o.col(j).norm() - len).abs() < 1e-10);
        }
        // Angle between b and c is α, etc.
        let ang = |i: usize, j: usize| o.col(i).dot(o.col(j)) / (o.col(i).norm() * o.col(j).norm());
        assert!((ang(1, 2) - al.to_radians().cos()).abs() < 1e-12);
        assert!((ang(0, 2) - be.to_radians().cos()).abs() < 1e-12);
        assert!((ang(0, 1) - ga.to_radians().cos()).abs() < 1e-12);
        for s in full_list(g) {
            let co = cell
                .cartesian_op(&s)
                .unwrap_or_else(|e| panic!("{} {s}: {e}", g.name));
            assert!(
                co.matrix.orthogonality_deviation() < 1e-12,
                "{} {s}",
                g.name
            );
            assert!((co.matrix.determinant() - f64::from(s.determinant())).abs() < 1e-12);
            // Same point through fractional coordinates.
            let p = Vec3::new(3.1, -7.2, 11.5);
            let f = cell.to_fractional(p);
            let f2 = s.apply([f.x, f.y, f.z]);
            let want = cell.to_cartesian(Vec3::new(f2[0], f2[1], f2[2]));
            assert!((co.transform_point(p) - want).norm() < 1e-10);
            // Back to the fractional operator.
            assert_eq!(cell.fractional_op(&co.matrix, co.translation).unwrap(), s);
            // Proper operators become rigid transforms; improper ones refuse.
            match co.to_rigid() {
                Ok(rt) => {
                    assert!(s.is_proper());
                    assert!((rt.transform_point(p) - want).norm() < 1e-10);
                }
                Err(e) => {
                    assert!(!s.is_proper());
                    assert_eq!(e, SymmetryError::Improper);
                }
            }
        }
        // Composition: `c1.after(&c2)` maps p to c1(c2(p)) and is the
        // Cartesian form of the product s1 · s2.
        let ops = full_list(g);
        let p = Vec3::new(3.1, -7.2, 11.5);
        for (s1, s2) in ops.iter().zip(ops.iter().cycle().skip(1)) {
            let (c1, c2) = (
                cell.cartesian_op(s1).unwrap(),
                cell.cartesian_op(s2).unwrap(),
            );
            let both = c1.after(&c2);
            let want = c1.transform_point(c2.transform_point(p));
            assert!((both.transform_point(p) - want).norm() < 1e-10, "{s1} {s2}");
            let prod = cell.cartesian_op(&s1.after(s2)).unwrap();
            assert!(both.matrix.max_abs_diff(&prod.matrix) < 1e-12, "{s1} {s2}");
            assert!(
                (both.translation - prod.translation).norm() < 1e-10,
                "{s1} {s2}"
            );
        }
    }
}

#[test]
fn operators_of_another_system_are_not_isometries_of_the_cell() {
    let ortho = UnitCell::try_new(10.0, 20.0, 30.0, 90.0, 90.0, 90.0).unwrap();
    let hex = UnitCell::try_new(50.0, 50.0, 70.0, 90.0, 90.0, 120.0).unwrap();
    for s in ["-y,x,z", "z,x,y"] {
        assert!(matches!(
            ortho.cartesian_op(&op(s)),
            Err(SymmetryError::NotIsometry { .. })
        ));
    }
    assert!(matches!(
        hex.cartesian_op(&op("-y,x,z")),
        Err(SymmetryError::NotIsometry { .. })
    ));
    assert!(hex.cartesian_op(&op("-y,x-y,z")).is_ok());
}

#[test]
fn bad_cells_are_refused() {
    for p in [
        [0.0, 1.0, 1.0, 90.0, 90.0, 90.0],
        [1.0, 1.0, f64::NAN, 90.0, 90.0, 90.0],
        [1.0, 1.0, 1.0, 180.0, 90.0, 90.0],
        [1.0, 1.0, 1.0, 120.0, 120.0, 120.0],
    ] {
        assert!(matches!(
            UnitCell::try_new(p[0], p[1], p[2], p[3], p[4], p[5]),
            Err(SymmetryError::Cell { .. })
        ));
    }
}

#[test]
fn bad_operator_text_gives_typed_errors() {
    let syntax = |s: &str, pos: usize| match SymOp::parse(s) {
        Err(SymmetryError::Syntax { position, .. }) => assert_eq!(position, pos, "{s}"),
        other => panic!("{s}: {other:?}"),
    };
    syntax("x,y", 3);
    syntax("x,y,z,x", 6);
    syntax("x,,z", 2);
    syntax("x,y+q,z", 4);
    syntax("x y,y,z", 2);
    syntax("x,y,z+1/", 8);
    assert_eq!(
        SymOp::parse("x,y,z+1/5"),
        Err(SymmetryError::Translation { value: 0.2 })
    );
    assert!(matches!(
        SymOp::parse("x,y,z+0.33"),
        Err(SymmetryError::Translation { .. })
    ));
    assert_eq!(
        SymOp::parse("x,y,z+0.3333").unwrap().to_string(),
        "x,y,z+1/3"
    );
    assert_eq!(
        SymOp::parse("2x,y,z"),
        Err(SymmetryError::Determinant { determinant: 2 })
    );
    assert_eq!(
        SymOp::parse("x,y,x"),
        Err(SymmetryError::Determinant { determinant: 0 })
    );
    assert!(matches!(
        SymOp::parse("x+y,y,z"),
        Err(SymmetryError::InfiniteOrder { .. })
    ));
    assert!(matches!(
        SymOp::parse("1/2x,y,z"),
        Err(SymmetryError::NonIntegerRotation { .. })
    ));
    assert_eq!(
        SymOp::parse("1 0 0 0  0 1 0 0  0 0 1 0  0 0 1 1"),
        Err(SymmetryError::BottomRow)
    );
    assert!(matches!(
        SymOp::parse("0.5 0 0 0 0 1 0 0 0 0 1 0"),
        Err(SymmetryError::NonIntegerRotation { .. })
    ));
    assert!(SymOp::parse("").is_err());
    assert!(SymOp::parse("(1 0 0; 0 1 0; 0 0 1 | 0 0)").is_err());
}

#[test]
fn other_spellings_read_the_same() {
    let want = op("-x+1/2,y,-z+1/4");
    for s in [
        "1/2-x, y, 1/4-z",
        "-X+1/2,+Y,-Z+0.25",
        " -x + 1/2 , y , -z + 6/24 ",
        "(-1 0 0; 0 1 0; 0 0 -1 | 1/2 0 1/4)",
        "{-x,y,-z | 1/2,0,1/4}",
        "[[-1,0,0,0.5],[0,1,0,0],[0,0,-1,0.25],[0,0,0,1]]",
        "-1 0 0 1/2 0 1 0 0 0 0 -1 1/4",
        "-1*x+1/2,y,-1*z+1/4",
        "(-1 +0 0; 0 +1 0; 0 0 -1 | +1/2 0 +0.25)",
        "-1 0 0 +1/2 +0 +1 +0 0 0 0 -1 +1/4",
        "[ + 1/2 - x , y , - z + 1/4 ]",
    ] {
        assert_eq!(op(s), want, "{s}");
    }
    // Triplet coefficients: exact integers only (no tolerance, unlike the
    // numeric forms), summed over repeated terms, entries up to 1000 as in
    // the matrix form; a '*' needs a variable after it.
    assert_eq!(op("x,1000x-y,z"), op("1 0 0 0 1000 -1 0 0 0 0 1 0"));
    assert_eq!(op("x,600x+400x-y,z"), op("x,1000x-y,z"));
    assert_eq!(op("x,y,1.0z"), SymOp::IDENTITY);
    for bad in [
        "x,1001x-y,z",
        "x,600x+401x-y,z",
        "x,y,1.0000001z",
        "x,y,0.9999999z",
    ] {
        assert!(
            matches!(
                SymOp::parse(bad),
                Err(SymmetryError::NonIntegerRotation { .. })
            ),
            "{bad}: {:?}",
            SymOp::parse(bad)
        );
    }
    for bad in ["x,y,z+1/2*", "x,y,2*", "x,y,z*1/2"] {
        assert!(
            matches!(SymOp::parse(bad), Err(SymmetryError::Syntax { .. })),
            "{bad}: {:?}",
            SymOp::parse(bad)
        );
    }
    // Numerators up to 10⁹ are read, so 10⁹/10⁹ is 1; one more is too long.
    assert_eq!(op("x,y,z+1000000000/1000000000"), op("x,y,z+1"));
    assert_eq!(
        op("1000000000/1000000000 0 0 0 0 1 0 0 0 0 1 0"),
        SymOp::IDENTITY
    );
    assert!(matches!(
        SymOp::parse("x,y,z+1000000001/1000000001"),
        Err(SymmetryError::Syntax { position: 6, .. })
    ));
}

#[test]
fn reduction_power_and_lattice_parts() {
    let o = op("-y+1,x-y-2,z+4/3");
    assert_eq!(o.reduced().to_string(), "-y,x-y,z+1/3");
    assert_eq!(o.lattice_part(), [1, -2, 1]);
    assert!(o.eq_mod_lattice(&op("-y,x-y,z+1/3")));
    let s = op("-y,x-y,z+1/3");
    assert_eq!(s.pow(3).to_string(), "x,y,z+1");
    assert_eq!(s.pow(-2), s.inverse() * s.inverse());
    assert_eq!(s.pow(0), SymOp::IDENTITY);
    assert!(s.pow(3).is_lattice_translation() && !s.pow(3).is_identity());
    assert_eq!(s.rotation_order(), 3);
}

// ---- Laws of the operator algebra on every listed operator ----------------

/// Every operator of every listed group, each also shifted by a lattice
/// vector (so that translations outside [0, 1) are exercised).
fn pool() -> Vec<SymOp> {
    let mut v = Vec::new();
    for (k, g) in GROUPS.iter().enumerate() {
        for (i, o) in full_list(g).into_iter().enumerate() {
            let shift = [(i + k) % 3, (i * 7 + k) % 5, (i * 3) % 4].map(|s| 24 * (s as i32 - 2));
            let t = o.translation_24ths();
            v.push(o);
            v.push(o.with_translation_24ths([0, 1, 2].map(|j| t[j] + shift[j])));
        }
    }
    v
}

/// (R x + t) evaluated here in f64 from the integer parts.
fn apply_ref(o: &SymOp, p: [f64; 3]) -> [f64; 3] {
    let r = mulv(&rot(o), p);
    let t = o.translation_24ths();
    [0, 1, 2].map(|i| r[i] + f64::from(t[i]) / 24.0)
}

/// The matrix–column text `(r r r; r r r; r r r | t t t)` written here.
fn seitz_text(o: &SymOp) -> String {
    let rows: Vec<String> = o
        .rotation()
        .iter()
        .map(|r| format!("{} {} {}", r[0], r[1], r[2]))
        .collect();
    let t: Vec<String> = o
        .translation_24ths()
        .iter()
        .map(|&v| {
            let g = num_gcd(i64::from(v), 24).abs();
            let (n, d) = (i64::from(v) / g, 24 / g);
            if d == 1 {
                n.to_string()
            } else {
                format!("{n}/{d}")
            }
        })
        .collect();
    format!("({} | {})", rows.join("; "), t.join(" "))
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(256))]

    /// op · op⁻¹ = op⁻¹ · op = 1, associativity, `then`/`after`/`*`
    /// agree, powers are repeated products, reduction keeps the operator
    /// modulo the lattice, and the accessors agree with the integer parts.
    #[test]
    fn group_laws_hold_for_every_listed_operator(
        i in 0usize..2000, j in 0usize..2000, k in 0usize..2000, e in -7i32..8,
    ) {
        let p = pool();
        let (a, b, c) = (p[i % p.len()], p[j % p.len()], p[k % p.len()]);
        proptest::prop_assert!((a * a.inverse()).is_identity(), "{a}");
        proptest::prop_assert!((a.inverse() * a).is_identity(), "{a}");
        proptest::prop_assert_eq!(a.inverse().inverse(), a);
        proptest::prop_assert_eq!((a * b) * c, a * (b * c));
        proptest::prop_assert_eq!(a.then(&b), b * a);
        proptest::prop_assert_eq!(a.after(&b), a * b);
        proptest::prop_assert_eq!((a * b).inverse(), b.inverse() * a.inverse());
        // The product against the integer matrices and columns.
        let ab = a * b;
        proptest::prop_assert_eq!(rot(&ab), mul(&rot(&a), &rot(&b)));
        let x = [0.1, -0.37, 0.71];
        let want = apply_ref(&a, apply_ref(&b, x));
        let got = ab.apply(x);
        for q in 0..3 {
            proptest::prop_assert!((got[q] - want[q]).abs() < 1e-12);
        }
        // Powers.
        let mut acc = SymOp::IDENTITY;
        for _ in 0..e.unsigned_abs() {
            acc = if e < 0 { a.inverse() * acc } else { a * acc };
        }
        proptest::prop_assert_eq!(a.pow(e), acc);
        proptest::prop_assert_eq!(a.pow(e) * a.pow(-e), SymOp::IDENTITY);
        let n = a.rotation_order();
        proptest::prop_assert!(a.pow(n as i32).is_translation(), "{a}^{n}");
        for m in 1..n {
            proptest::prop_assert!(!a.pow(m as i32).is_translation(), "{a}^{m}");
        }
        // det, trace, properness, recomputed from R.
        let d = det(&rot(&a));
        proptest::prop_assert_eq!(i64::from(a.determinant()), d);
        proptest::prop_assert_eq!(i64::from(a.trace()), rot(&a)[0][0] + rot(&a)[1][1] + rot(&a)[2][2]);
        proptest::prop_assert_eq!(a.is_proper(), d == 1);
        // Reduction and the lattice part: t = reduced(t) + 24 · lattice.
        let r = a.reduced();
        let (t, tr, l) = (a.translation_24ths(), r.translation_24ths(), a.lattice_part());
        for q in 0..3 {
            proptest::prop_assert!((0..24).contains(&tr[q]));
            proptest::prop_assert_eq!(t[q], tr[q] + 24 * l[q]);
        }
        proptest::prop_assert_eq!(r.rotation(), a.rotation());
        proptest::prop_assert!(a.eq_mod_lattice(&r) && r.eq_mod_lattice(&a));
        proptest::prop_assert_eq!(a.eq_mod_lattice(&b), a.reduced() == b.reduced());
        // Translation accessors.
        for q in 0..3 {
            let f = a.translation()[q];
            proptest::prop_assert_eq!(f.numerator() * 24, i64::from(t[q]) * f.denominator());
            proptest::prop_assert_eq!(a.translation_f64()[q], f64::from(t[q]) / 24.0);
        }
        // The Seitz matrix and `apply` against R x + t.
        let m4 = a.to_matrix4::<f64>();
        let y = apply_ref(&a, x);
        for q in 0..3 {
            let row = m4.m[q];
            let v = row[0] * x[0] + row[1] * x[1] + row[2] * x[2] + row[3];
            proptest::prop_assert!((v - y[q]).abs() < 1e-12);
            proptest::prop_assert!((a.apply(x)[q] - y[q]).abs() < 1e-12);
            proptest::prop_assert!((f64::from(a.apply([0.1f32, -0.37, 0.71])[q]) - y[q]).abs() < 1e-5);
        }
        proptest::prop_assert_eq!(m4.m[3], [0.0, 0.0, 0.0, 1.0]);
        // Lattice translations: exactly R = I with an integer t.
        let lattice = rot(&a) == ID && t.iter().all(|v| v % 24 == 0);
        proptest::prop_assert_eq!(a.is_lattice_translation(), lattice);
        proptest::prop_assert_eq!(a.is_translation(), rot(&a) == ID);
        proptest::prop_assert_eq!(a.is_identity(), rot(&a) == ID && t == [0; 3]);
        // Text: the triplet and the (R|t) pair, exactly and read back.
        proptest::prop_assert_eq!(a.seitz().to_string(), seitz_text(&a));
        proptest::prop_assert_eq!(op(&a.seitz().to_string()), a);
        proptest::prop_assert_eq!(op(&a.to_string()), a);
        // The classification's type from (det, trace).
        let info = a.classify();
        proptest::prop_assert_eq!(info.rotation_type, expected_type(d, rot(&a)[0][0] + rot(&a)[1][1] + rot(&a)[2][2]));
        proptest::prop_assert_eq!(info.rotation_type.order(), n);
        proptest::prop_assert_eq!(info.rotation_type.is_proper(), d == 1);
    }
}

#[test]
fn rotation_types_have_their_symbol_values() {
    use RotationType::*;
    for (t, value, order, det, trace) in [
        (One, 1, 1, 1, 3),
        (Two, 2, 2, 1, -1),
        (Three, 3, 3, 1, 0),
        (Four, 4, 4, 1, 1),
        (Six, 6, 6, 1, 2),
        (Inversion, -1, 2, -1, -3),
        (Mirror, -2, 2, -1, 1),
        (MinusThree, -3, 6, -1, 0),
        (MinusFour, -4, 4, -1, -1),
        (MinusSix, -6, 6, -1, -2),
    ] {
        assert_eq!(t.value(), value, "{t:?}");
        assert_eq!(t.order(), order, "{t:?}");
        assert_eq!(t.is_proper(), value > 0, "{t:?}");
        assert_eq!(RotationType::from_det_trace(det, trace), Some(t));
    }
    for (d, tr) in [(1, -2), (1, -3), (-1, 2), (-1, 3), (0, 3), (2, 0), (1, 4)] {
        assert_eq!(RotationType::from_det_trace(d, tr), None, "({d}, {tr})");
    }
    assert_eq!(Sense::Positive.as_str(), "+");
    assert_eq!(Sense::Negative.as_str(), "-");
}

#[test]
fn lattice_translation_needs_the_identity_rotation_and_integers() {
    assert!(op("x+1,y-2,z").is_lattice_translation());
    assert!(SymOp::IDENTITY.is_lattice_translation());
    // A rotation with an integer translation, a centring vector, a
    // rotation with no translation: not lattice translations.
    assert!(!op("-x+1,-y,z").is_lattice_translation());
    assert!(!op("x+1/2,y+1/2,z").is_lattice_translation());
    assert!(!op("-x,-y,z").is_lattice_translation());
    assert!(!op("x,y,z+1/3").is_lattice_translation());
    assert!(op("x+1/2,y+1/2,z").is_translation());
    assert!(!op("-x,-y,z").is_translation());
}

#[test]
fn seitz_pairs_print_exactly() {
    assert_eq!(
        op("-y,x-y,z+1/3").seitz().to_string(),
        "(0 -1 0; 1 -1 0; 0 0 1 | 0 0 1/3)"
    );
    assert_eq!(
        op("x-1/2,-z+5/4,y").seitz().to_string(),
        "(1 0 0; 0 0 -1; 0 1 0 | -1/2 5/4 0)"
    );
    assert_eq!(
        SymOp::IDENTITY.seitz().to_string(),
        "(1 0 0; 0 1 0; 0 0 1 | 0 0 0)"
    );
    assert_eq!(op("x,2x-y,-z+1").to_string(), "x,2x-y,-z+1");
    assert_eq!(op("-x,-y,-z").to_string(), "-x,-y,-z");
    assert_eq!(op("x,y,z-1/4").to_string(), "x,y,z-1/4");
    assert_eq!(SymOp::default(), SymOp::IDENTITY);
    assert_eq!(SymOp::IDENTITY.to_string(), "x,y,z");
}

/// Decimal translations are read as the nearest multiple of 1/24 when
/// within 5e-4 of it (text with four decimals or more), else refused; the
/// same for the numbers of a Seitz matrix; rotation entries within 1e-6 of
/// an integer.
#[test]
fn decimal_tolerances_at_their_edges() {
    let third = "x,y,z+1/3";
    for ok in [
        "x,y,z+0.3333",
        "x,y,z+0.3338",
        "x,y,z+0.3329",
        "x,y,z+0.333333",
    ] {
        assert_eq!(op(ok).to_string(), third, "{ok}");
    }
    for bad in ["x,y,z+0.3339", "x,y,z+0.3327", "x,y,z+0.33"] {
        assert!(
            matches!(SymOp::parse(bad), Err(SymmetryError::Translation { .. })),
            "{bad}"
        );
    }
    let seitz = |t: f64, r: f64| {
        SymOp::try_from_seitz([
            [r, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, t],
            [0.0, 0.0, 0.0, 1.0],
        ])
    };
    let t = 1.0 / 3.0;
    assert_eq!(seitz(t + 4.9e-4, 1.0).unwrap().to_string(), third);
    assert_eq!(seitz(t - 4.9e-4, 1.0).unwrap().to_string(), third);
    assert!(matches!(
        seitz(t + 5.1e-4, 1.0),
        Err(SymmetryError::Translation { .. })
    ));
    assert!(matches!(
        seitz(t - 5.1e-4, 1.0),
        Err(SymmetryError::Translation { .. })
    ));
    assert!(matches!(
        seitz(f64::NAN, 1.0),
        Err(SymmetryError::Translation { .. })
    ));
    assert!(matches!(
        seitz(1e12, 1.0),
        Err(SymmetryError::Translation { .. })
    ));
    // The bound that keeps the 24ths well inside i32: fewer than 10⁹ of
    // them are read, 10⁹ (either sign) refused.
    assert_eq!(
        seitz((1e9 - 1.0) / 24.0, 1.0).unwrap().translation_24ths(),
        [0, 0, 999_999_999]
    );
    for t in [1e9 / 24.0, -1e9 / 24.0] {
        assert!(
            matches!(seitz(t, 1.0), Err(SymmetryError::Translation { .. })),
            "{t}"
        );
    }
    assert_eq!(seitz(0.0, 1.0 + 0.9e-6).unwrap(), SymOp::IDENTITY);
    assert_eq!(seitz(0.0, 1.0 - 0.9e-6).unwrap(), SymOp::IDENTITY);
    assert!(matches!(
        seitz(0.0, 1.0 + 1.1e-6),
        Err(SymmetryError::NonIntegerRotation { .. })
    ));
    assert!(matches!(
        seitz(0.0, f64::INFINITY),
        Err(SymmetryError::NonIntegerRotation { .. })
    ));
    // Text entries likewise.
    assert_eq!(op("1.0000009 0 0 0 0 1 0 0 0 0 1 0"), SymOp::IDENTITY);
    assert!(matches!(
        SymOp::parse("1.0000011 0 0 0 0 1 0 0 0 0 1 0"),
        Err(SymmetryError::NonIntegerRotation { .. })
    ));
    // Entries up to 1000 are read (a mirror with a large shear), 1001 not.
    let big = |e: i32| SymOp::try_from_parts([[1, 0, 0], [e, -1, 0], [0, 0, 1]], [0; 3]);
    let m = big(1000).unwrap();
    assert!((m * m).is_identity());
    assert_eq!(op("1 0 0 0 1000 -1 0 0 0 0 1 0"), m);
    assert!(matches!(
        big(1001),
        Err(SymmetryError::InfiniteOrder { .. })
    ));
    assert!(matches!(
        SymOp::parse("1 0 0 0 1001 -1 0 0 0 0 1 0"),
        Err(SymmetryError::NonIntegerRotation { .. } | SymmetryError::InfiniteOrder { .. })
    ));
    // Fractions must be multiples of 1/24 exactly.
    assert!(SymOp::try_new(
        ID.map(|r| r.map(|e| e as i32)),
        [Fraction::new(1, 5), Fraction::ZERO, Fraction::ZERO]
    )
    .is_err());
    assert_eq!(
        SymOp::try_new(
            ID.map(|r| r.map(|e| e as i32)),
            [
                Fraction::new(1, 8),
                Fraction::new(-5, 6),
                Fraction::new(7, 3)
            ]
        )
        .unwrap()
        .translation_24ths(),
        [3, -20, 56]
    );
}

/// The text forms keep the bounds of the numeric constructors: a
/// rotation entry that is not an integer is refused in the `(R|t)` form as
/// in the Seitz form (not rounded to the nearest integer), and a decimal
/// translation is read exactly when `try_from_seitz` reads the same value,
/// at the edge of its 10⁹ 24ths too.
#[test]
fn text_and_numeric_forms_share_their_bounds() {
    for r in ["0.6", "1.4", "-0.5", "1.5", "-1.0002"] {
        for s in [
            format!("({r} 0 0; 0 1 0; 0 0 1 | 0 0 0)"),
            format!("{r} 0 0 0 0 1 0 0 0 0 1 0"),
        ] {
            assert!(
                matches!(
                    SymOp::parse(&s),
                    Err(SymmetryError::NonIntegerRotation { .. })
                ),
                "{s}: {:?}",
                SymOp::parse(&s)
            );
        }
    }
    // Decimals past the fifteenth are skipped: a long tail reads as the
    // number's first fifteen decimals (24ths counted here by hand).
    for (s, z) in [
        ("x,y,z+0.33333333333333333333333333", 8),
        ("x,y,z+0.125000000000000999999999999", 3),
        ("x,y,z+1000.1250000000000001", 24_003),
        ("x,y,z-2.7500000000000000000000001", -66),
    ] {
        assert_eq!(op(s).translation_24ths(), [0, 0, z], "{s}");
    }
    // A long integer part with a long tail: the decimals that count
    // shrink so the exact sum fits (it overflowed: a panic in debug, a
    // wrapped value in the error in release).
    for (s, z) in [
        ("x,y,z+100000.500000000000000001", 2_400_012),
        ("x,y,z-1000000.25000000000000000001", -24_000_006),
        ("x,y,z+41666666.6250000000000000001", 999_999_999),
    ] {
        assert_eq!(op(s).translation_24ths(), [0, 0, z], "{s}");
    }
    for s in [
        "x,y,z+100000.123456789012345",
        "x,y,z+999999999.123456789012345",
    ] {
        let want: f64 = s[6..].parse().unwrap();
        match SymOp::parse(s) {
            Err(SymmetryError::Translation { value }) => {
                assert!((value - want).abs() < 1e-6 * want, "{s}: {value}");
            }
            other => panic!("{s}: {other:?}"),
        }
    }
    let seitz_z = |t: f64| {
        SymOp::try_from_seitz([
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, t],
            [0.0, 0.0, 0.0, 1.0],
        ])
    };
    for (text, twenty_fourths) in [
        ("41666666.625", Some(999_999_999)),
        ("41666666.6249", Some(999_999_999)),
        ("41666666.6666667", None),
        ("41666666.66662", None),
        ("41666666.7083333", None),
    ] {
        let v: f64 = text.parse().unwrap();
        let reference = seitz_z(v).ok().map(|o| o.translation_24ths()[2]);
        assert_eq!(reference, twenty_fourths, "try_from_seitz({text})");
        for s in [
            format!("x,y,z+{text}"),
            format!("(x,y,z | 0 0 {text})"),
            format!("1 0 0 0 0 1 0 0 0 0 1 {text}"),
        ] {
            let got = SymOp::parse(&s).map(|o| o.translation_24ths()[2]);
            match twenty_fourths {
                Some(n) => assert_eq!(got, Ok(n), "{s}"),
                None => assert!(
                    matches!(got, Err(SymmetryError::Translation { .. })),
                    "{s}: {got:?}"
                ),
            }
        }
    }
}

#[test]
fn trivial_and_empty_groups() {
    let g = SymOpGroup::<192>::trivial();
    assert_eq!(g.order(), 1);
    assert_eq!(g.ops(), &[SymOp::IDENTITY]);
    assert!(g.contains(&op("x+1,y,z-3")));
    assert!(!g.contains(&op("-x,y,z")));
    assert_eq!(SymOpGroup::<0>::trivial().order(), 0);
    let e = SymOpGroup::<192>::generate(&[]).unwrap();
    assert_eq!(e.ops(), &[SymOp::IDENTITY]);
    assert!(!e.is_centrosymmetric());
    assert_eq!(e.point_group().order(), 1);
    assert_eq!(e.point_group().name(), Some("1"));
    assert_eq!(
        SymOpGroup::<192>::generate_with_limit(&[], 0).unwrap_err(),
        SymmetryError::TooLarge { limit: 0 }
    );
    assert_eq!(
        SymOpGroup::<192>::try_from_ops(&[]).unwrap_err(),
        SymmetryError::Empty
    );
    // A limit above N is N.
    assert!(SymOpGroup::<2>::generate_with_limit(&[op("-x,-y,-z")], 100).is_ok());
    assert!(SymOpGroup::<2>::generate_with_limit(&[op("-x,-y,z"), op("x,-y,-z")], 100).is_err());
}

#[test]
fn the_identity_comes_first() {
    for g in GROUPS {
        let mut ops = full_list(g);
        ops.reverse();
        let from_ops = SymOpGroup::<192>::try_from_ops(&ops).unwrap();
        assert!(from_ops.ops()[0].is_identity(), "{}", g.name);
        assert_eq!(from_ops.order(), ops.len(), "{}", g.name);
        let generated = SymOpGroup::<192>::generate(&ops[..ops.len().min(4)]).unwrap();
        assert!(generated.ops()[0].is_identity(), "{}", g.name);
        // Every element is reduced and listed once.
        let all = generated.ops();
        for (i, a) in all.iter().enumerate() {
            assert_eq!(*a, a.reduced());
            assert!(!all[..i].contains(a));
        }
    }
}

#[test]
fn centrosymmetry_is_an_inversion_rotation_part() {
    let group = |gens: &[&str]| {
        SymOpGroup::<192>::generate(&gens.iter().map(|s| op(s)).collect::<Vec<_>>()).unwrap()
    };
    assert!(group(&["-x,-y,-z"]).is_centrosymmetric());
    // The inversion centre off the origin still counts.
    assert!(group(&["-x+1/2,-y,-z+1/4"]).is_centrosymmetric());
    assert!(group(&["-x,y+1/2,-z+1/2", "-x,-y,-z"]).is_centrosymmetric());
    assert!(!group(&["-x+1/2,-y,z+1/2", "-x,y+1/2,-z+1/2"]).is_centrosymmetric());
    // -4 contains no inversion; its square is a 2-fold.
    assert!(!group(&["y,-x,-z"]).is_centrosymmetric());
    assert!(!group(&["x,y,-z"]).is_centrosymmetric());
    // Every listed group: centrosymmetric exactly when −1 is in its point group.
    for g in GROUPS {
        let s = SymOpGroup::<192>::try_from_ops(&full_list(g)).unwrap();
        let inv = [[-1, 0, 0], [0, -1, 0], [0, 0, -1]];
        assert_eq!(
            s.is_centrosymmetric(),
            s.point_group().rotations().contains(&inv),
            "{}",
            g.name
        );
        let centring = s.centring_translations().count();
        assert_eq!(centring, g.centring.len() + 1, "{}", g.name);
    }
}

#[test]
fn operator_and_group_errors_say_what_is_wrong() {
    let text = |e: SymmetryError| e.to_string();
    assert_eq!(
        text(SymOp::parse("x,y").unwrap_err()),
        "cannot read the operator at byte 3: ".to_owned()
            + match SymOp::parse("x,y").unwrap_err() {
                SymmetryError::Syntax { reason, .. } => reason,
                _ => unreachable!(),
            }
    );
    assert_eq!(
        text(SymOp::parse("x,y,z+1/5").unwrap_err()),
        "translation 0.2 is not a multiple of 1/24"
    );
    assert_eq!(
        text(SymOp::parse("2x,y,z").unwrap_err()),
        "rotation part has determinant 2; a symmetry operator needs +1 or -1"
    );
    assert_eq!(
        text(SymOp::parse("x+y,y,z").unwrap_err()),
        "rotation part (trace 3, determinant 1) has infinite order; it is not a crystallographic rotation"
    );
    // A missing denominator and a zero one are told apart, each at the
    // byte where the denominator should be.
    let syntax = |s: &str| match SymOp::parse(s) {
        Err(SymmetryError::Syntax { position, reason }) => (position, reason),
        other => panic!("{s}: {other:?}"),
    };
    assert_eq!(syntax("x,y,z+1/"), (8, "expected a denominator after '/'"));
    assert_eq!(
        syntax("x,y,z+1/ q"),
        (9, "expected a denominator after '/'")
    );
    assert_eq!(syntax("x,y,z+1/0"), (8, "zero denominator"));
    assert!(text(SymmetryError::NonIntegerRotation { value: 0.5 })
        .starts_with("rotation part entry 0.5 is not an integer"));
    assert_eq!(
        text(SymmetryError::BottomRow),
        "the last row of a 4x4 Seitz matrix must be 0 0 0 1"
    );
    assert_eq!(
        text(SymmetryError::TooLarge { limit: 4 }),
        "the operators generate more than 4 operators modulo lattice translations"
    );
    assert_eq!(
        text(SymmetryError::NotClosed {
            first: 1,
            second: 2
        }),
        "not a group: the product of operators 1 and 2 is not in the set"
    );
    assert_eq!(text(SymmetryError::Empty), "no operators");
    assert!(text(SymmetryError::Improper).starts_with("operator is improper"));
    assert_eq!(
        text(SymmetryError::Cell {
            reason: "a is zero"
        }),
        "invalid unit cell: a is zero"
    );
    assert!(text(SymmetryError::NotIsometry {
        deviation: 0.5,
        tolerance: 1e-6
    })
    .contains("deviates from orthogonal by 5e-1 (tolerance 1e-6)"));
}

/// A point on a lattice plane (an integer fractional coordinate, exact
/// here: a power-of-two edge along x) moves by minus that integer, so it
/// lands on the face at 0, not at 1.
#[test]
fn points_on_lattice_planes_land_on_the_cell_face_at_zero() {
    let cell = UnitCell::try_new(8.0, 16.0, 32.0, 90.0, 90.0, 90.0).unwrap();
    for k in -3i32..=3 {
        let p = Vec3::new(8.0 * f64::from(k), 0.0, 0.0);
        let n = cell.lattice_translation_into_cell(p).unwrap();
        assert_eq!(n, Vec3::new(-f64::from(k), 0.0, 0.0), "{k}");
        let f = cell.to_fractional(p + cell.shift_into_cell(p).unwrap());
        assert_eq!(f, Vec3::ZERO, "{k}");
    }
}

#[test]
fn cell_volume_parameters_and_tolerances() {
    for g in GROUPS {
        let [a, b, c, al, be, ga] = g.cell;
        let cell = UnitCell::try_new(a, b, c, al, be, ga).unwrap();
        assert_eq!(cell.lengths(), [a, b, c]);
        assert_eq!(cell.angles(), [al, be, ga]);
        let (ca, cb, cg) = (
            al.to_radians().cos(),
            be.to_radians().cos(),
            ga.to_radians().cos(),
        );
        let v = a * b * c * (1.0 - ca * ca - cb * cb - cg * cg + 2.0 * ca * cb * cg).sqrt();
        assert!((cell.volume() - v).abs() < 1e-9 * v, "{}", g.name);
        // V = det O (the triple product of the edges).
        assert!((cell.orthogonalisation().determinant() - v).abs() < 1e-9 * v);
    }
    assert_eq!(UnitCell::<f64>::isometry_tolerance(), 1e-3);
    let cell = UnitCell::try_new(40.0f64, 50.0, 60.0, 90.0, 90.0, 90.0).unwrap();
    let two = rotcore::Matrix3::from_rows([[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]]);
    let want = op("-x,-y,z+1/2");
    // O⁻¹ M O integer within 1e-3, O⁻¹ t within 1e-3 of a multiple of 1/24.
    let with = |e: f64, dt: f64| {
        let mut m = two;
        m.m[0][1] = e * 40.0 / 50.0; // (O⁻¹ M O)₀₁ = e
        cell.fractional_op(&m, Vec3::new(0.0, 0.0, 30.0 + dt * 60.0))
    };
    assert_eq!(with(0.0, 0.0).unwrap(), want);
    assert_eq!(with(0.9e-3, 0.9e-3).unwrap(), want);
    assert!(matches!(
        with(1.1e-3, 0.0),
        Err(SymmetryError::NonIntegerRotation { .. })
    ));
    assert!(matches!(
        with(0.0, 1.1e-3),
        Err(SymmetryError::Translation { .. })
    ));
    assert!(matches!(
        with(f64::NAN, 0.0),
        Err(SymmetryError::NonIntegerRotation { .. })
    ));
    // The isometry tolerance: a 3-fold of hexagonal axes is not an isometry
    // of this orthorhombic cell; with a tolerance above its deviation it is
    // accepted, and a NaN tolerance accepts nothing.
    let three = op("-y,x-y,z");
    let dev = match cell.cartesian_op(&three) {
        Err(SymmetryError::NotIsometry {
            deviation,
            tolerance,
        }) => {
            assert_eq!(tolerance, 1e-3);
            deviation
        }
        other => panic!("{other:?}"),
    };
    assert!(cell
        .cartesian_op_with_tolerance(&three, dev * 1.001)
        .is_ok());
    assert!(cell
        .cartesian_op_with_tolerance(&three, dev * 0.999)
        .is_err());
    assert!(cell
        .cartesian_op_with_tolerance(&SymOp::IDENTITY, f64::NAN)
        .is_err());
    // Each refused cell says why.
    let reason = |p: [f64; 6]| match UnitCell::try_new(p[0], p[1], p[2], p[3], p[4], p[5]) {
        Err(SymmetryError::Cell { reason }) => reason,
        other => panic!("{p:?}: {other:?}"),
    };
    assert_eq!(
        reason([f64::NAN, 1.0, 1.0, 90.0, 90.0, 90.0]),
        "a parameter is NaN or infinite"
    );
    assert_eq!(
        reason([1.0, 0.0, 1.0, 90.0, 90.0, 90.0]),
        "edge lengths must be positive"
    );
    assert_eq!(
        reason([1.0, 1.0, 1.0, 90.0, 180.0, 90.0]),
        "angles must lie strictly between 0 and 180 degrees"
    );
    assert_eq!(
        reason([1.0, 1.0, 1.0, 0.0, 90.0, 90.0]),
        "angles must lie strictly between 0 and 180 degrees"
    );
    assert_eq!(
        reason([1.0, 1.0, 1.0, 120.0, 120.0, 120.0]),
        "the angles close no cell (volume zero or imaginary)"
    );
    // Just inside: 119.9° three times is a (flat but valid) cell.
    assert!(UnitCell::try_new(1.0, 1.0, 1.0, 119.9f64, 119.9, 119.9).is_ok());
}

// ---- Fraction against integer arithmetic done here -----------------------

proptest::proptest! {
    /// Each operation equals the cross-multiplied integer result, in lowest
    /// terms with a positive denominator; order, floor, fract and abs as
    /// on the rationals.
    #[test]
    fn fractions_are_exact_rationals(
        a in -500i64..500, b in 1i64..60, c in -500i64..500, d in 1i64..60, sb in proptest::bool::ANY,
    ) {
        let b = if sb { -b } else { b };
        let (x, y) = (Fraction::new(a, b), Fraction::new(c, d));
        // Lowest terms, positive denominator, the same value.
        proptest::prop_assert!(x.denominator() > 0);
        proptest::prop_assert_eq!(num_gcd(x.numerator(), x.denominator()).abs(), 1);
        proptest::prop_assert_eq!(x.numerator() * b, a * x.denominator());
        let same = |f: Fraction, n: i64, m: i64| f.numerator() * m == n * f.denominator();
        proptest::prop_assert!(same(x + y, a * d + c * b, b * d));
        proptest::prop_assert!(same(x - y, a * d - c * b, b * d));
        proptest::prop_assert!(same(x * y, a * c, b * d));
        proptest::prop_assert!(same(-x, -a, b));
        if c != 0 {
            proptest::prop_assert!(same(x / y, a * d, b * c));
        }
        // Order by cross-multiplication with positive denominators.
        let (an, bn) = if b < 0 { (-a, -b) } else { (a, b) };
        proptest::prop_assert_eq!(x.cmp(&y), (an * d).cmp(&(c * bn)));
        proptest::prop_assert_eq!(x < y, an * d < c * bn);
        // floor ≤ x < floor + 1, fract = x − floor in [0, 1).
        let fl = x.floor();
        proptest::prop_assert!(Fraction::from_integer(fl) <= x && x < Fraction::from_integer(fl + 1));
        proptest::prop_assert_eq!(x.fract(), x - Fraction::from_integer(fl));
        proptest::prop_assert!(Fraction::ZERO <= x.fract() && x.fract() < Fraction::ONE);
        proptest::prop_assert_eq!(x.abs(), if x < Fraction::ZERO { -x } else { x });
        proptest::prop_assert_eq!(x.is_zero(), a == 0);
        proptest::prop_assert_eq!(x.is_integer(), a % b == 0);
        proptest::prop_assert_eq!(x.to_f64(), an as f64 / bn as f64 * 1.0);
        proptest::prop_assert_eq!(Fraction::from(a), Fraction::new(a, 1));
    }
}

#[test]
fn fractions_print_in_lowest_terms() {
    assert_eq!(Fraction::new(6, -8).to_string(), "-3/4");
    assert_eq!(Fraction::new(-6, -8).to_string(), "3/4");
    assert_eq!(Fraction::new(10, 5).to_string(), "2");
    assert_eq!(Fraction::new(0, -7).to_string(), "0");
    assert_eq!(Fraction::new(0, -7), Fraction::ZERO);
    assert_eq!(Fraction::default(), Fraction::ZERO);
    assert_eq!(Fraction::ONE, Fraction::new(3, 3));
    assert_eq!(Fraction::new(-7, 4).floor(), -2);
    assert_eq!(Fraction::new(-7, 4).fract(), Fraction::new(1, 4));
    assert_eq!(Fraction::new(-7, 4).abs(), Fraction::new(7, 4));
}

/// Syntax errors inside brackets and after leading spaces are reported at
/// their byte in the whole text.
#[test]
fn syntax_positions_count_brackets_and_leading_spaces() {
    for s in [
        "{x,y,z | 0,0,q}",
        "  {x,y,z | 0,0,q}",
        "   (1 0 0; 0 1 0; 0 0 1 | 0 0 q)",
        "  [x,y,q]",
        "  x,y,q",
        "   1 0 0 0 0 1 0 0 0 0 1 q",
        " -x,y,-z | 0,0,q",
    ] {
        match SymOp::parse(s) {
            Err(SymmetryError::Syntax { position, .. }) => {
                assert_eq!(position, s.find('q').unwrap(), "{s}");
            }
            other => panic!("{s}: {other:?}"),
        }
    }
    // Too few translation numbers: reported just after the '|'.
    for s in ["(1 0 0; 0 1 0; 0 0 1 | 0 0)", "  {-x,y,-z | 1/2}", "x,y,z|"] {
        match SymOp::parse(s) {
            Err(SymmetryError::Syntax { position, reason }) => {
                assert_eq!(position, s.find('|').unwrap() + 1, "{s}");
                assert!(reason.contains("three translation numbers"), "{s}");
            }
            other => panic!("{s}: {other:?}"),
        }
    }
}

#[test]
fn fractional_ops_hold_their_bounds_at_the_edges() {
    // O⁻¹ M O entries are read as integers up to 1000 in size, inclusive
    // (then judged as an operator's rotation), and O⁻¹ t as up to 10⁹
    // 24ths, inclusive; past either the error names the value read.
    let cell = UnitCell::try_new(40.0f64, 50.0, 60.0, 90.0, 90.0, 90.0).unwrap();
    let identity = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let with_entry = |e: f64| {
        let mut m = identity;
        m[0][1] = e * 40.0 / 50.0; // (O⁻¹ M O)₀₁ = e
        cell.fractional_op(&rotcore::Matrix3::from_rows(m), Vec3::new(0.0, 0.0, 0.0))
    };
    // 1000 is read: the shear it makes has infinite order, as the integer
    // constructor says of the same matrix.
    let shear = [[1, 1000, 0], [0, 1, 0], [0, 0, 1]];
    assert_eq!(
        with_entry(1000.0).unwrap_err(),
        SymOp::try_from_parts(shear, [0, 0, 0]).unwrap_err()
    );
    match with_entry(1001.0) {
        Err(SymmetryError::NonIntegerRotation { value }) => {
            assert!((value - 1001.0).abs() < 1e-9, "{value}");
        }
        other => panic!("{other:?}"),
    }
    let with_24ths = |k: f64| {
        let m = rotcore::Matrix3::from_rows(identity);
        cell.fractional_op(&m, Vec3::new(0.0, 0.0, k / 24.0 * 60.0))
    };
    assert_eq!(
        with_24ths(1e9).unwrap().translation_24ths(),
        [0, 0, 1_000_000_000]
    );
    for k in [1e9 + 1.0, 3e9, -3e9] {
        match with_24ths(k) {
            Err(SymmetryError::Translation { value }) => {
                assert!(
                    (value - k / 24.0).abs() < 1e-6 * value.abs(),
                    "{k}: {value}"
                );
            }
            other => panic!("{k}: {other:?}"),
        }
    }
}

#[test]
fn a_copy_is_shifted_by_its_centroid_into_the_cell() {
    // The shift is the lattice translation that takes the centroid of the
    // moved points (computed here point by point) into [0, 1)³; no points,
    // no shift.
    let cell = UnitCell::try_new(31.2f64, 41.7, 52.3, 77.1, 83.4, 69.9).unwrap();
    let co = cell.cartesian_op(&op("-x,-y,-z+1")).unwrap();
    let pts: Vec<Vec3<f64>> = [
        [70.0, -90.0, 130.0],
        [75.5, -88.0, 128.0],
        [68.0, -95.5, 141.0],
        [80.25, -70.0, 120.5],
        [66.0, -99.0, 133.0],
    ]
    .iter()
    .map(|p| Vec3::new(p[0], p[1], p[2]))
    .collect();
    let moved: Vec<Vec3<f64>> = pts.iter().map(|p| co.transform_point(*p)).collect();
    let n = moved.len() as f64;
    let centroid = moved.iter().fold(Vec3::new(0.0, 0.0, 0.0), |s, p| s + *p) * (1.0 / n);
    let shift = cell.shift_copy_into_cell(&co, pts.iter().copied()).unwrap();
    let f = cell.to_fractional(centroid + shift);
    for k in 0..3 {
        assert!((0.0..1.0).contains(&f[k]), "{f:?}");
    }
    // The shift is a lattice translation, and not the zero one here.
    let s = cell.to_fractional(shift);
    for k in 0..3 {
        assert!((s[k] - s[k].round()).abs() < 1e-9, "{s:?}");
    }
    assert!(s.norm() > 0.5, "{s:?}");
    assert!(cell.shift_copy_into_cell(&co, std::iter::empty()).is_none());
}

/// `to_rigid` moves rigid bodies only: a singular, scaled, sheared or NaN
/// matrix is refused with its deviation max |MᵀM − I| (written out here),
/// and a rotation off by the rounding of cell parameters is projected.
#[test]
fn to_rigid_refuses_what_is_no_isometry() {
    let deviation = |m: [[f64; 3]; 3]| {
        let mut d = 0.0f64;
        for i in 0..3 {
            for j in 0..3 {
                let mtm: f64 = (0..3).map(|k| m[k][i] * m[k][j]).sum();
                d = d.max((mtm - f64::from(u8::from(i == j))).abs());
            }
        }
        d
    };
    let op = |m: [[f64; 3]; 3]| {
        CartesianOp::from_rows(core::array::from_fn(|i| [m[i][0], m[i][1], m[i][2], 1.5]))
    };
    let refused = [
        [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.0]],
        [[2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 2.0]],
        [[1.0, 0.1, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.9]],
    ];
    for m in refused {
        match op(m).to_rigid() {
            Err(SymmetryError::NotIsometry {
                deviation: d,
                tolerance,
            }) => {
                assert_eq!(tolerance, 1e-3);
                assert!((d - deviation(m)).abs() < 1e-15, "{m:?}: {d}");
                assert!(d > tolerance);
            }
            other => panic!("{m:?}: {other:?}"),
        }
    }
    let nan = [[f64::NAN, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    assert!(matches!(
        op(nan).to_rigid(),
        Err(SymmetryError::NotIsometry { .. })
    ));
    // Within the tolerance: a quarter turn about z read with 4 decimals.
    let (c, s) = (1e-4, 1.0 - 1e-4);
    let near = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]];
    assert!(deviation(near) < 1e-3);
    let rt = op(near).to_rigid().expect("an isometry to rounding");
    let p = Vec3::new(1.0, 2.0, 3.0);
    let want = Vec3::new(-2.0, 1.0, 3.0) + Vec3::new(1.5, 1.5, 1.5);
    assert!((rt.transform_point(p) - want).norm() < 1e-3);
    // An improper isometry is an isometry, but no rigid motion.
    let mirror = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]];
    assert_eq!(op(mirror).to_rigid(), Err(SymmetryError::Improper));
}
