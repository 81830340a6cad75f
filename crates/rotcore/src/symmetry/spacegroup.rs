//! Space groups by symbol: the 564 settings that cctbx and gemmi read
//! (`symmetry/sgtable.rs`), looked up by Hermann–Mauguin symbol (full or
//! short, any spacing and case, `:1`/`:2` origin choices, `:H`/`:R` axes,
//! the ITA 2002 `e` glides, the IT 1952 cubic `m3`), by Hall symbol or by
//! number, with their operators expanded from the Hall symbol
//! (`symmetry/hall.rs`). No allocation.
//!
//! The H-M rules are gemmi's `find_spacegroup_by_name` (checked against it
//! for every setting and many spellings in `tests/spacegroups.rs`): a bare
//! symbol means origin choice 1 and hexagonal axes, a monoclinic short
//! symbol (`P 21/c`) the unique-axis-b setting (`B 2` is `B 1 1 2`, as in the
//! PDB), a number the reference setting. Beyond gemmi, full symbols of
//! orthorhombic and higher groups (`P 21/b 21/c 21/a`, `P 4/m 2/m 2/m`) are
//! read by reducing them to the short symbol.

use crate::symmetry::sgtable::SETTINGS;
use crate::{Real, SymOpGroup, SymmetryError, UnitCell};
use core::fmt;

/// One tabulated setting.
pub(crate) struct Entry {
    pub(crate) number: u8,
    pub(crate) ccp4: u16,
    pub(crate) hm: &'static str,
    /// `b'1'`, `b'2'`, `b'H'`, `b'R'` or 0.
    pub(crate) ext: u8,
    pub(crate) qualifier: &'static str,
    pub(crate) hall: &'static str,
}

/// Other spellings: the `e` symbols of ITA (2002) for the groups 39, 41,
/// 64, 67, 68 (gemmi and sgtbx keep the older names), and a PDB spelling.
/// (alias, its extension, the tabulated H-M symbol, its extension)
const ALIASES: [(&str, u8, &str, u8); 28] = [
    ("A e m 2", 0, "A b m 2", 0),
    ("B m e 2", 0, "B m a 2", 0),
    ("B 2 e m", 0, "B 2 c m", 0),
    ("C 2 m e", 0, "C 2 m b", 0),
    ("C m 2 e", 0, "C m 2 a", 0),
    ("A e 2 m", 0, "A c 2 m", 0),
    ("A e a 2", 0, "A b a 2", 0),
    ("B b e 2", 0, "B b a 2", 0),
    ("B 2 e b", 0, "B 2 c b", 0),
    ("C 2 c e", 0, "C 2 c b", 0),
    ("C c 2 e", 0, "C c 2 a", 0),
    ("A e 2 a", 0, "A c 2 a", 0),
    ("C m c e", 0, "C m c a", 0),
    ("C c m e", 0, "C c m b", 0),
    ("A e m a", 0, "A b m a", 0),
    ("A e a m", 0, "A c a m", 0),
    ("B b e m", 0, "B b c m", 0),
    ("B m e b", 0, "B m a b", 0),
    ("C m m e", 0, "C m m a", 0),
    ("A e m m", 0, "A b m m", 0),
    ("B m e m", 0, "B m c m", 0),
    ("C c c e", b'1', "C c c a", b'1'),
    ("C c c e", b'2', "C c c a", b'2'),
    ("A e a a", b'1', "A b a a", b'1'),
    ("A e a a", b'2', "A b a a", b'2'),
    ("B b e b", b'1', "B b c b", b'1'),
    ("B b e b", b'2', "B b c b", b'2'),
    ("P 21 21 2a", 0, "P 21212(a)", 0),
];

/// Which setting a symbol without `:1`/`:2` or `:H`/`:R` means where ITA
/// has two. The default is gemmi's and cctbx's: origin choice 1,
/// hexagonal axes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SettingPreference {
    /// Origin choice 2 (a centre of symmetry at the origin).
    pub origin_choice_2: bool,
    /// Rhombohedral axes for the R groups.
    pub rhombohedral_axes: bool,
}

/// A space group in one setting: one of the 564 tabulated settings (the
/// set of cctbx and gemmi), with its number, symbols and operators.
///
/// ```
/// use rotcore::{SpaceGroup, SymOp};
/// let sg = SpaceGroup::from_symbol("P 21/c").unwrap();
/// assert_eq!((sg.number(), sg.hm(), sg.hall()), (14, "P 1 21/c 1", "-P 2ybc"));
/// let ops = sg.operators();
/// assert_eq!(ops.order(), 4);
/// assert!(ops.contains(&"-x,y+1/2,-z+1/2".parse::<SymOp>().unwrap()));
/// // The same group by full symbol, by Hall symbol and by number.
/// for s in ["P 1 21/c 1", "P121/c1", "Hall: -P 2ybc", "-P 2ybc", "14"] {
///     assert_eq!(SpaceGroup::from_symbol(s).unwrap(), sg);
/// }
/// // Two origin choices: the bare symbol is origin choice 1.
/// let fd3m = SpaceGroup::from_symbol("F d -3 m").unwrap();
/// assert_eq!((fd3m.extension(), fd3m.to_string().as_str()), (Some('1'), "F d -3 m:1"));
/// assert_eq!(SpaceGroup::from_symbol("Fd-3m:2").unwrap().hall(), "-F 4vw 2vw 3");
/// // R groups: hexagonal axes unless asked.
/// assert_eq!(SpaceGroup::from_symbol("R 3").unwrap().to_string(), "R 3:H");
/// assert_eq!(SpaceGroup::from_symbol("R 3 :R").unwrap().hall(), "P 3*");
/// assert!(SpaceGroup::from_symbol("P 5").is_err());
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SpaceGroup {
    index: u16,
}

impl SpaceGroup {
    /// Looks up a symbol: an H-M symbol (see the module rules), a number
    /// (1–230: the reference setting; CCP4 numbers such as 1003 too; 0 is
    /// `P 1`, as in gemmi), or a Hall symbol (tried last; `Hall:` in front
    /// forces it, which matters where the two read differently: H-M `P 2` is
    /// `P 1 2 1`, Hall `P 2` is `P 1 1 2`). Bare symbols mean origin choice
    /// 1 and hexagonal axes ([`SettingPreference::default`]).
    ///
    /// # Errors
    /// [`SymmetryError::UnknownSpaceGroup`].
    pub fn from_symbol(symbol: &str) -> Result<Self, SymmetryError> {
        Self::from_symbol_with(symbol, SettingPreference::default())
    }

    /// As [`SpaceGroup::from_symbol`], a bare symbol of a group with two
    /// settings read as `preference` says.
    ///
    /// ```
    /// use rotcore::{SettingPreference, SpaceGroup};
    /// let p = SettingPreference { origin_choice_2: true, rhombohedral_axes: true };
    /// assert_eq!(SpaceGroup::from_symbol_with("P n n n", p).unwrap().to_string(), "P n n n:2");
    /// assert_eq!(SpaceGroup::from_symbol_with("R -3 c", p).unwrap().to_string(), "R -3 c:R");
    /// ```
    ///
    /// # Errors
    /// [`SymmetryError::UnknownSpaceGroup`].
    pub fn from_symbol_with(
        symbol: &str,
        preference: SettingPreference,
    ) -> Result<Self, SymmetryError> {
        let s = symbol.trim();
        if let Some(hall) = strip_prefix_ignore_case(s, "hall:") {
            return Self::from_hall(hall);
        }
        if s.starts_with(|c: char| c.is_ascii_digit()) {
            return find_number(s).ok_or(SymmetryError::UnknownSpaceGroup);
        }
        find_hm(s, preference)
            .or_else(|| find_full_symbol(s, preference))
            .or_else(|| Self::from_hall(s).ok())
            .ok_or(SymmetryError::UnknownSpaceGroup)
    }

    /// As [`SpaceGroup::from_symbol`] for a crystal with this cell: a bare
    /// R symbol means rhombohedral axes when γ < 1.125 α (gemmi's rule, so a
    /// PDB `R 3` with a = b = c, α = β = γ reads as `R 3:R`).
    ///
    /// ```
    /// use rotcore::{SpaceGroup, UnitCell};
    /// let rhombohedral = UnitCell::try_new(50.0_f64, 50.0, 50.0, 80.0, 80.0, 80.0).unwrap();
    /// assert_eq!(SpaceGroup::from_symbol_for_cell("R 3", &rhombohedral).unwrap().hall(), "P 3*");
    /// let hexagonal = UnitCell::try_new(50.0_f64, 50.0, 70.0, 90.0, 90.0, 120.0).unwrap();
    /// assert_eq!(SpaceGroup::from_symbol_for_cell("R 3", &hexagonal).unwrap().hall(), "R 3");
    /// ```
    ///
    /// # Errors
    /// [`SymmetryError::UnknownSpaceGroup`].
    pub fn from_symbol_for_cell<T: Real>(
        symbol: &str,
        cell: &UnitCell<T>,
    ) -> Result<Self, SymmetryError> {
        let [alpha, _, gamma] = cell.angles().map(Real::to_f64);
        let preference = SettingPreference {
            origin_choice_2: false,
            rhombohedral_axes: gamma < 1.125 * alpha,
        };
        Self::from_symbol_with(symbol, preference)
    }

    /// The tabulated setting of a Hall symbol: by its spelling (spacing and
    /// `=`/`^` for `"`/`'` aside), else by its operators.
    ///
    /// ```
    /// use rotcore::SpaceGroup;
    /// assert_eq!(SpaceGroup::from_hall("P 2yb").unwrap().hm(), "P 1 21 1");
    /// // Another spelling of P 61 2 2's operators.
    /// assert_eq!(SpaceGroup::from_hall("P 61 2 (0 0 -1)").unwrap().hm(), "P 61 2 2");
    /// ```
    ///
    /// # Errors
    /// [`SymmetryError::Hall`] for text that is not a Hall symbol,
    /// [`SymmetryError::UnknownSpaceGroup`] for a group in no tabulated
    /// setting (use [`SymOpGroup::from_hall`] for its operators).
    pub fn from_hall(hall: &str) -> Result<Self, SymmetryError> {
        if let Some(i) = SETTINGS.iter().position(|e| same_hall(e.hall, hall)) {
            return Ok(Self::at(i));
        }
        let group = SymOpGroup::<192>::from_hall(hall)?;
        let lattice = lattice_letter(hall);
        SETTINGS
            .iter()
            .enumerate()
            .filter(|(_, e)| lattice_letter(e.hall) == lattice)
            .find(|(i, _)| same_group(&Self::at(*i).operators(), &group))
            .map(|(i, _)| Self::at(i))
            .ok_or(SymmetryError::UnknownSpaceGroup)
    }

    /// The reference setting of space group `number` (1–230).
    ///
    /// ```
    /// use rotcore::SpaceGroup;
    /// assert_eq!(SpaceGroup::from_number(19).unwrap().hm(), "P 21 21 21");
    /// assert!(SpaceGroup::from_number(231).is_err());
    /// ```
    ///
    /// # Errors
    /// [`SymmetryError::UnknownSpaceGroup`] outside 1–230.
    pub fn from_number(number: u32) -> Result<Self, SymmetryError> {
        SETTINGS
            .iter()
            .position(|e| u32::from(e.number) == number)
            .map(Self::at)
            .ok_or(SymmetryError::UnknownSpaceGroup)
    }

    /// Every tabulated setting, in the table's order (gemmi's and sgtbx's:
    /// by number, the reference setting first).
    pub fn settings() -> impl Iterator<Item = Self> {
        (0..SETTINGS.len()).map(Self::at)
    }

    fn at(index: usize) -> Self {
        #[allow(clippy::cast_possible_truncation)]
        Self {
            index: index as u16,
        }
    }
    fn entry(&self) -> &'static Entry {
        &SETTINGS[usize::from(self.index)]
    }

    /// The ITA space-group number, 1–230.
    #[must_use]
    pub fn number(&self) -> u8 {
        self.entry().number
    }
    /// The CCP4 number (the ITA number for the reference settings, e.g.
    /// 1003 for `P 1 1 2`), 0 where CCP4 has none.
    #[must_use]
    pub fn ccp4_number(&self) -> u16 {
        self.entry().ccp4
    }
    /// The H-M symbol as gemmi and sgtbx write it (`P 1 21/c 1`,
    /// `P 21 21 21`, `F d -3 m`), without the extension.
    #[must_use]
    pub fn hm(&self) -> &'static str {
        self.entry().hm
    }
    /// The extension: `'1'`/`'2'` (origin choice), `'H'`/`'R'` (axes), or
    /// `None`.
    #[must_use]
    pub fn extension(&self) -> Option<char> {
        let e = self.entry().ext;
        (e != 0).then_some(char::from(e))
    }
    /// The setting's qualifier: the unique axis and cell choice of
    /// monoclinic groups (`b1`, `c2`, …), the axis permutation of
    /// orthorhombic ones (`ba-c`, …), empty for the rest.
    #[must_use]
    pub fn qualifier(&self) -> &'static str {
        self.entry().qualifier
    }
    /// The Hall symbol (`"` for the face diagonal a+b).
    #[must_use]
    pub fn hall(&self) -> &'static str {
        self.entry().hall
    }
    /// Every operator modulo lattice translations (centring translations
    /// included; identity first), expanded from the Hall symbol.
    #[must_use]
    #[allow(clippy::missing_panics_doc)]
    pub fn operators(&self) -> SymOpGroup {
        // Every tabulated Hall symbol is read and closed in the tests.
        SymOpGroup::from_hall(self.hall()).expect("tabulated Hall symbols are valid")
    }
}

/// The extended H-M symbol: `P 1 21/c 1`, `F d -3 m:1`, `R 3:H`.
impl fmt::Display for SpaceGroup {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.hm())?;
        match self.extension() {
            Some(e) => write!(f, ":{e}"),
            None => Ok(()),
        }
    }
}

fn strip_prefix_ignore_case<'a>(s: &'a str, prefix: &str) -> Option<&'a str> {
    let head = s.get(..prefix.len())?;
    head.eq_ignore_ascii_case(prefix)
        .then(|| s[prefix.len()..].trim())
}

/// A number: the setting with that CCP4 number (the reference setting for
/// 1–230); 0 is `P 1` (gemmi's reading).
fn find_number(s: &str) -> Option<SpaceGroup> {
    let n: u32 = s.parse().ok()?;
    if n == 0 {
        return Some(SpaceGroup::at(0));
    }
    SETTINGS
        .iter()
        .position(|e| u32::from(e.ccp4) == n)
        .map(SpaceGroup::at)
}

/// An H-M query in gemmi's normal form: the lattice letter upper case (`H`
/// read as `R`), the rest lower case, the extension after `:` (or a final
/// `h`/`r`) upper case.
struct HmQuery<'a> {
    lattice: u8,
    /// The symbol after the lattice letter, lower case, trimmed.
    rest: &'a [u8],
    ext: Option<u8>,
}

/// The longest symbol read (the longest tabulated one has 16 bytes).
const MAX_SYMBOL: usize = 48;

fn hm_query<'a>(s: &str, buf: &'a mut [u8; MAX_SYMBOL]) -> Option<HmQuery<'a>> {
    let b = s.as_bytes();
    let (&first, tail) = b.split_first()?;
    if tail.len() > MAX_SYMBOL || !first.is_ascii_alphabetic() {
        return None;
    }
    let lattice = match first.to_ascii_uppercase() {
        b'H' => b'R',
        l => l,
    };
    let (symbol, ext) = match tail.iter().position(|&c| c == b':') {
        Some(i) => {
            let e = tail[i + 1..].trim_ascii();
            let [e] = e else { return None };
            (&tail[..i], Some(e.to_ascii_uppercase()))
        }
        None => (tail, None),
    };
    let rest = &mut buf[..symbol.len()];
    rest.copy_from_slice(symbol);
    rest.make_ascii_lowercase();
    let mut rest: &[u8] = rest.trim_ascii();
    let mut ext = ext;
    if ext.is_none() {
        if let Some((&last @ (b'h' | b'r'), head)) = rest.split_last() {
            ext = Some(last.to_ascii_uppercase());
            rest = head.trim_ascii();
        }
    }
    Some(HmQuery { lattice, rest, ext })
}

/// Whether `query` equals the symbol `hm` after its lattice letter, spaces
/// ignored; a `3` also matches a `-3` in second place (IT 1952's `P m 3`).
fn same_symbol(query: &[u8], hm: &[u8]) -> bool {
    let (mut a, mut b) = (0, 2);
    loop {
        while a < query.len() && query[a] == b' ' {
            a += 1;
        }
        while b < hm.len() && hm[b] == b' ' {
            b += 1;
        }
        match (query.get(a), hm.get(b)) {
            (None, None) => return true,
            (Some(x), Some(y)) if x == y => {}
            (Some(b'3'), Some(b'-')) if b == 4 && hm.get(5) == Some(&b'3') => b += 1,
            _ => return false,
        }
        a += 1;
        b += 1;
    }
}

/// The monoclinic short symbol of a setting `L 1 X 1` (`X`), or of `B 1 1 X`
/// (`X`, the PDB's `B 2`).
fn monoclinic_short(hm: &str, lattice: u8) -> Option<&str> {
    let b = hm.as_bytes();
    if b.get(2..4) != Some(b"1 ") {
        return None;
    }
    if b.get(4) != Some(&b'1') {
        return hm[4..].split(' ').next();
    }
    (lattice == b'B' && b.get(5) == Some(&b' ') && b.get(6) != Some(&b'1')).then(|| &hm[6..])
}

/// gemmi's H-M lookup: the first setting whose symbol matches (a
/// monoclinic short symbol matching its unique-axis-b setting), then the
/// aliases.
fn find_hm(s: &str, preference: SettingPreference) -> Option<SpaceGroup> {
    let mut buf = [0; MAX_SYMBOL];
    let q = hm_query(s, &mut buf)?;
    let first = *q.rest.first()?;
    for (i, e) in SETTINGS.iter().enumerate() {
        let hm = e.hm.as_bytes();
        if hm[0] != q.lattice {
            continue;
        }
        if hm.get(2) == Some(&first) {
            if !same_symbol(q.rest, hm) {
                continue;
            }
            match q.ext {
                None => return Some(SpaceGroup::at(i + preferred_offset(e.ext, preference))),
                Some(x) if x == e.ext => return Some(SpaceGroup::at(i)),
                Some(_) => {}
            }
        } else if q.ext.is_none()
            && monoclinic_short(e.hm, q.lattice).is_some_and(|m| m.as_bytes() == q.rest)
        {
            return Some(SpaceGroup::at(i));
        }
    }
    find_alias(&q)
}

/// 1 to step from origin choice 1 to 2 or from hexagonal to rhombohedral
/// axes (the table lists the second right after the first).
fn preferred_offset(ext: u8, preference: SettingPreference) -> usize {
    usize::from(
        (ext == b'1' && preference.origin_choice_2)
            || (ext == b'H' && preference.rhombohedral_axes),
    )
}

fn find_alias(q: &HmQuery<'_>) -> Option<SpaceGroup> {
    let mut alias = [0; MAX_SYMBOL];
    let (_, _, hm, ext) = ALIASES.iter().find(|(name, ext, _, _)| {
        let a = &mut alias[..name.len()];
        a.copy_from_slice(name.as_bytes());
        a[2..].make_ascii_lowercase();
        a[0] == q.lattice && same_symbol(q.rest, a) && q.ext.is_none_or(|x| x == *ext)
    })?;
    SETTINGS
        .iter()
        .position(|e| e.hm == *hm && e.ext == *ext)
        .map(SpaceGroup::at)
}

/// A full H-M symbol of an orthorhombic or higher group reduced to its
/// short symbol: `X/y` becomes `y`, except in first place for the
/// tetragonal, trigonal and hexagonal groups (`P 4/m 2/m 2/m` → `P 4/m m m`,
/// `P 21/b 21/c 21/a` → `P b c a`, `F 4/m -3 2/m` → `F m -3 m`).
fn find_full_symbol(s: &str, preference: SettingPreference) -> Option<SpaceGroup> {
    if !s.contains('/') {
        return None;
    }
    for keep_first in [true, false] {
        let mut buf = [0u8; MAX_SYMBOL];
        let mut len = 0;
        for (k, word) in s.split_ascii_whitespace().enumerate() {
            let short = match word.split_once('/') {
                Some((_, glide)) if !(keep_first && k == 1) => glide,
                _ => word,
            };
            let end = len + short.len() + 1;
            buf.get_mut(len..end)?[..short.len()].copy_from_slice(short.as_bytes());
            buf[end - 1] = b' ';
            len = end;
        }
        let short = core::str::from_utf8(&buf[..len]).ok()?;
        if let Some(sg) = find_hm(short.trim_end(), preference) {
            return Some(sg);
        }
    }
    None
}

/// Hall symbols equal up to spacing and the `=`/`^` spellings of `"`/`'`.
fn same_hall(a: &str, b: &str) -> bool {
    let norm = |c: u8| match c {
        b'=' => b'"',
        b'^' => b'\'',
        c => c,
    };
    let mut x = a.split_ascii_whitespace();
    let mut y = b.split_ascii_whitespace();
    loop {
        match (x.next(), y.next()) {
            (None, None) => return true,
            (Some(p), Some(q)) => {
                if p.len() != q.len() || !p.bytes().zip(q.bytes()).all(|(c, d)| norm(c) == norm(d))
                {
                    return false;
                }
            }
            _ => return false,
        }
    }
}

/// The centring letter of a Hall symbol (upper case), a group invariant.
fn lattice_letter(hall: &str) -> Option<u8> {
    hall.trim_start()
        .trim_start_matches('-')
        .bytes()
        .next()
        .map(|c| c.to_ascii_uppercase())
}

/// Two groups with the same operators modulo the lattice.
fn same_group(a: &SymOpGroup, b: &SymOpGroup) -> bool {
    a.order() == b.order() && a.ops().iter().all(|op| b.contains(op))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The spelled-lookup shortcut of `from_hall` (the search by operators
    /// finds the same setting, 27 times slower, so no public result shows
    /// it): equal up to spacing and the `=`/`^` spellings, nothing else.
    #[test]
    fn same_hall_ignores_spacing_and_the_other_spellings_only() {
        for (a, b) in [
            ("P 2", "P  2"),
            (" -P 2ybc", "-P   2ybc "),
            ("P 3 2\"", "P 3 2="),
            ("P 3* 2'", "P 3*   2^"),
        ] {
            assert!(same_hall(a, b), "{a:?} {b:?}");
        }
        for (a, b) in [
            ("P 2", "P 21"),
            ("P 2 2", "P 2"),
            ("P 2", "P 2 2"),
            ("P 2x", "P 2y"),
            ("P 3 2\"", "P 3 2'"),
            ("-P 2", "P 2"),
        ] {
            assert!(!same_hall(a, b), "{a:?} {b:?}");
        }
        assert!(same_hall("", "  "));
    }

    /// The centring letter `from_hall`'s search by operators filters on.
    #[test]
    fn lattice_letter_is_the_upper_case_centring() {
        assert_eq!(lattice_letter("P 2"), Some(b'P'));
        assert_eq!(lattice_letter("-C 2yc"), Some(b'C'));
        assert_eq!(lattice_letter("  -r 3"), Some(b'R'));
        assert_eq!(lattice_letter("f 4 2 3"), Some(b'F'));
        assert_eq!(lattice_letter(""), None);
    }

    #[test]
    fn every_tabulated_hall_symbol_reads_and_closes() {
        for sg in SpaceGroup::settings() {
            let g = SymOpGroup::<192>::from_hall(sg.hall()).unwrap();
            assert!(SymOpGroup::<192>::try_from_ops(g.ops()).is_ok(), "{sg}");
        }
    }
}
