//! Groups of symmetry operators modulo lattice translations: closure of a
//! set of generators (with a size bound), the group test, the point group
//! and its crystal class. Fixed-capacity storage, no allocation.

use crate::{RotationType, SymOp, SymmetryError};

/// The largest order of a space group modulo integer translations
/// (`F m -3 m`: 48 point operations × 4 centring vectors).
pub const MAX_SPACE_GROUP_ORDER: usize = 192;
/// The largest finite group of integer 3×3 matrices (`m -3 m`).
pub const MAX_POINT_GROUP_ORDER: usize = 48;

/// A finite group of operators modulo the integer lattice, at most `N` of
/// them (translations reduced to [0, 1); the identity first).
///
/// ```
/// use rotcore::{SymOp, SymOpGroup};
/// // P 31 2 1 from its two generators.
/// let gens = ["-y,x-y,z+1/3", "y,x,-z"].map(|s| s.parse::<SymOp>().unwrap());
/// let g = SymOpGroup::<192>::generate(&gens).unwrap();
/// assert_eq!(g.order(), 6);
/// assert!(g.contains(&"-x,-x+y,-z+1/3".parse().unwrap()));
/// let pg = g.point_group();
/// assert_eq!((pg.order(), pg.name()), (6, Some("32")));
/// ```
#[derive(Clone, Debug)]
pub struct SymOpGroup<const N: usize = MAX_SPACE_GROUP_ORDER> {
    ops: [SymOp; N],
    len: usize,
}

impl<const N: usize> SymOpGroup<N> {
    /// The trivial group {x,y,z}.
    #[must_use]
    pub const fn trivial() -> Self {
        Self {
            ops: [SymOp::IDENTITY; N],
            len: if N > 0 { 1 } else { 0 },
        }
    }

    /// Closes `generators` under composition modulo lattice translations.
    ///
    /// # Errors
    /// [`SymmetryError::TooLarge`] when the closure exceeds `N` operators
    /// (an infinite or non-crystallographic set, or `N` too small).
    pub fn generate(generators: &[SymOp]) -> Result<Self, SymmetryError> {
        Self::generate_with_limit(generators, N)
    }

    /// As [`SymOpGroup::generate`] with a bound `limit ≤ N`.
    ///
    /// # Errors
    /// As [`SymOpGroup::generate`].
    pub fn generate_with_limit(generators: &[SymOp], limit: usize) -> Result<Self, SymmetryError> {
        let limit = limit.min(N);
        let mut g = Self::trivial();
        if limit == 0 {
            return Err(SymmetryError::TooLarge { limit });
        }
        let too_large = SymmetryError::TooLarge { limit };
        for s in generators {
            g.insert(s.reduced(), limit).ok_or(too_large)?;
        }
        // Right-multiplying every element by every generator reaches the
        // whole (finite) group.
        let mut i = 0;
        while i < g.len {
            for s in generators {
                let p = (g.ops[i] * *s).reduced();
                g.insert(p, limit).ok_or(too_large)?;
            }
            i += 1;
        }
        Ok(g)
    }

    /// Adds a reduced operator if absent; `None` when full.
    fn insert(&mut self, op: SymOp, limit: usize) -> Option<()> {
        if self.ops[..self.len].contains(&op) {
            return Some(());
        }
        if self.len >= limit {
            return None;
        }
        self.ops[self.len] = op;
        self.len += 1;
        Some(())
    }

    /// Takes a complete list of operators and checks that it is a group
    /// modulo lattice translations: it contains the identity and every
    /// product. Duplicates (modulo the lattice) are dropped.
    ///
    /// # Errors
    /// [`SymmetryError::Empty`], [`SymmetryError::TooLarge`] (more than `N`
    /// distinct operators), or [`SymmetryError::NotClosed`] with the indices
    /// (into `ops`) of a product that is missing. (A finite closed set holds
    /// the identity, so no separate test is needed.)
    ///
    /// ```
    /// use rotcore::{SymOp, SymOpGroup, SymmetryError};
    /// let ops = ["x,y,z", "-x,-y,z", "-x,y+1/2,-z"].map(|s| s.parse::<SymOp>().unwrap());
    /// let e = SymOpGroup::<192>::try_from_ops(&ops).unwrap_err();
    /// assert!(matches!(e, SymmetryError::NotClosed { .. }));
    /// ```
    pub fn try_from_ops(ops: &[SymOp]) -> Result<Self, SymmetryError> {
        if ops.is_empty() {
            return Err(SymmetryError::Empty);
        }
        let mut g = Self {
            ops: [SymOp::IDENTITY; N],
            len: 0,
        };
        for op in ops {
            g.insert(op.reduced(), N)
                .ok_or(SymmetryError::TooLarge { limit: N })?;
        }
        for (i, a) in ops.iter().enumerate() {
            for (j, b) in ops.iter().enumerate() {
                if !g.contains(&(*a * *b)) {
                    return Err(SymmetryError::NotClosed {
                        first: i,
                        second: j,
                    });
                }
            }
        }
        // Closed and finite, so the identity (aᵏ) is in it; put it first.
        if let Some(k) = g.ops[..g.len].iter().position(SymOp::is_identity) {
            g.ops.swap(0, k);
        }
        Ok(g)
    }

    /// The operators (translations in [0, 1), identity first).
    #[must_use]
    pub fn ops(&self) -> &[SymOp] {
        &self.ops[..self.len]
    }
    /// The number of operators modulo the lattice.
    #[must_use]
    pub const fn order(&self) -> usize {
        self.len
    }
    /// Whether `op` is in the group modulo lattice translations.
    #[must_use]
    pub fn contains(&self, op: &SymOp) -> bool {
        self.ops().contains(&op.reduced())
    }
    /// The pure translations (`R = I`): the identity and the centring
    /// vectors (1 for P, 2 for I and C, 3 for R in hexagonal axes, 4 for F).
    pub fn centring_translations(&self) -> impl Iterator<Item = &SymOp> {
        self.ops().iter().filter(|o| o.is_translation())
    }
    /// Whether the group contains an inversion (`−I`, any translation).
    #[must_use]
    pub fn is_centrosymmetric(&self) -> bool {
        self.ops()
            .iter()
            .any(|o| o.rotation() == [[-1, 0, 0], [0, -1, 0], [0, 0, -1]])
    }
    /// The point group: the distinct rotation parts.
    #[must_use]
    pub fn point_group(&self) -> PointGroup {
        let mut pg = PointGroup {
            rotations: [[[0; 3]; 3]; MAX_POINT_GROUP_ORDER],
            len: 0,
        };
        for op in self.ops() {
            let r = op.rotation();
            if !pg.rotations().contains(&r) && pg.len < MAX_POINT_GROUP_ORDER {
                pg.rotations[pg.len] = r;
                pg.len += 1;
            }
        }
        pg
    }
}

/// The seven crystal systems.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CrystalSystem {
    /// 1, −1.
    Triclinic,
    /// 2, m, 2/m.
    Monoclinic,
    /// 222, mm2, mmm.
    Orthorhombic,
    /// 4, −4, 4/m, 422, 4mm, −42m, 4/mmm.
    Tetragonal,
    /// 3, −3, 32, 3m, −3m.
    Trigonal,
    /// 6, −6, 6/m, 622, 6mm, −6m2, 6/mmm.
    Hexagonal,
    /// 23, m−3, 432, −43m, m−3m.
    Cubic,
}

/// A crystallographic point group: distinct integer rotation parts.
#[derive(Clone, Copy, Debug)]
pub struct PointGroup {
    rotations: [[[i32; 3]; 3]; MAX_POINT_GROUP_ORDER],
    len: usize,
}

/// Counts of the types −6, −4, −3, m, −1, 1, 2, 3, 4, 6 for each of the 32
/// crystal classes (ITA Table 10.1.2.2); the counts identify the class.
const CLASSES: [(&str, CrystalSystem, [u8; 10]); 32] = {
    use CrystalSystem::{
        Cubic, Hexagonal, Monoclinic, Orthorhombic, Tetragonal, Triclinic, Trigonal,
    };
    [
        ("1", Triclinic, [0, 0, 0, 0, 0, 1, 0, 0, 0, 0]),
        ("-1", Triclinic, [0, 0, 0, 0, 1, 1, 0, 0, 0, 0]),
        ("2", Monoclinic, [0, 0, 0, 0, 0, 1, 1, 0, 0, 0]),
        ("m", Monoclinic, [0, 0, 0, 1, 0, 1, 0, 0, 0, 0]),
        ("2/m", Monoclinic, [0, 0, 0, 1, 1, 1, 1, 0, 0, 0]),
        ("222", Orthorhombic, [0, 0, 0, 0, 0, 1, 3, 0, 0, 0]),
        ("mm2", Orthorhombic, [0, 0, 0, 2, 0, 1, 1, 0, 0, 0]),
        ("mmm", Orthorhombic, [0, 0, 0, 3, 1, 1, 3, 0, 0, 0]),
        ("4", Tetragonal, [0, 0, 0, 0, 0, 1, 1, 0, 2, 0]),
        ("-4", Tetragonal, [0, 2, 0, 0, 0, 1, 1, 0, 0, 0]),
        ("4/m", Tetragonal, [0, 2, 0, 1, 1, 1, 1, 0, 2, 0]),
        ("422", Tetragonal, [0, 0, 0, 0, 0, 1, 5, 0, 2, 0]),
        ("4mm", Tetragonal, [0, 0, 0, 4, 0, 1, 1, 0, 2, 0]),
        ("-42m", Tetragonal, [0, 2, 0, 2, 0, 1, 3, 0, 0, 0]),
        ("4/mmm", Tetragonal, [0, 2, 0, 5, 1, 1, 5, 0, 2, 0]),
        ("3", Trigonal, [0, 0, 0, 0, 0, 1, 0, 2, 0, 0]),
        ("-3", Trigonal, [0, 0, 2, 0, 1, 1, 0, 2, 0, 0]),
        ("32", Trigonal, [0, 0, 0, 0, 0, 1, 3, 2, 0, 0]),
        ("3m", Trigonal, [0, 0, 0, 3, 0, 1, 0, 2, 0, 0]),
        ("-3m", Trigonal, [0, 0, 2, 3, 1, 1, 3, 2, 0, 0]),
        ("6", Hexagonal, [0, 0, 0, 0, 0, 1, 1, 2, 0, 2]),
        ("-6", Hexagonal, [2, 0, 0, 1, 0, 1, 0, 2, 0, 0]),
        ("6/m", Hexagonal, [2, 0, 2, 1, 1, 1, 1, 2, 0, 2]),
        ("622", Hexagonal, [0, 0, 0, 0, 0, 1, 7, 2, 0, 2]),
        ("6mm", Hexagonal, [0, 0, 0, 6, 0, 1, 1, 2, 0, 2]),
        ("-6m2", Hexagonal, [2, 0, 0, 4, 0, 1, 3, 2, 0, 0]),
        ("6/mmm", Hexagonal, [2, 0, 2, 7, 1, 1, 7, 2, 0, 2]),
        ("23", Cubic, [0, 0, 0, 0, 0, 1, 3, 8, 0, 0]),
        ("m-3", Cubic, [0, 0, 8, 3, 1, 1, 3, 8, 0, 0]),
        ("432", Cubic, [0, 0, 0, 0, 0, 1, 9, 8, 6, 0]),
        ("-43m", Cubic, [0, 6, 0, 6, 0, 1, 3, 8, 0, 0]),
        ("m-3m", Cubic, [0, 6, 8, 9, 1, 1, 9, 8, 6, 0]),
    ]
};

impl PointGroup {
    /// The rotation parts (the identity first when it came from a group).
    #[must_use]
    pub fn rotations(&self) -> &[[[i32; 3]; 3]] {
        &self.rotations[..self.len]
    }
    /// The order (1 to 48).
    #[must_use]
    pub const fn order(&self) -> usize {
        self.len
    }
    /// How many rotation parts of each type, in the order −6, −4, −3, m,
    /// −1, 1, 2, 3, 4, 6.
    #[must_use]
    pub fn type_counts(&self) -> [u8; 10] {
        let mut c = [0u8; 10];
        for r in self.rotations() {
            let d = crate::symmetry::symop::det(r);
            let k = match RotationType::from_det_trace(d, crate::symmetry::symop::trace(r)) {
                Some(RotationType::MinusSix) => 0,
                Some(RotationType::MinusFour) => 1,
                Some(RotationType::MinusThree) => 2,
                Some(RotationType::Mirror) => 3,
                Some(RotationType::Inversion) => 4,
                Some(RotationType::One) => 5,
                Some(RotationType::Two) => 6,
                Some(RotationType::Three) => 7,
                Some(RotationType::Four) => 8,
                Some(RotationType::Six) => 9,
                None => continue,
            };
            c[k] = c[k].saturating_add(1);
        }
        c
    }
    /// The Hermann–Mauguin symbol of the crystal class (`"4/mmm"`,
    /// `"m-3m"`, …), `None` if the rotation parts do not form one of the 32.
    #[must_use]
    pub fn name(&self) -> Option<&'static str> {
        self.class().map(|c| c.0)
    }
    /// The crystal system of the class.
    #[must_use]
    pub fn crystal_system(&self) -> Option<CrystalSystem> {
        self.class().map(|c| c.1)
    }
    /// Every `PointGroup` is the image of a closed [`SymOpGroup`] (the only
    /// constructor is [`SymOpGroup::point_group`]), so it is a finite group
    /// of integer matrices, and its type counts identify its class.
    fn class(&self) -> Option<(&'static str, CrystalSystem)> {
        let counts = self.type_counts();
        CLASSES.iter().find(|c| c.2 == counts).map(|c| (c.0, c.1))
    }
}
