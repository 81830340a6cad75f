//! Test support for the `rot` workspace (dev-only, not published).
//!
//! One copy of each helper the tests and benchmarks of every crate share:
//! the deterministic generator ([`SplitMix64`]), a fresh temporary
//! directory per test ([`tmpdir`]), the runner of a binary with piped
//! standard streams ([`run`]), and the minimal PDB/mmCIF coordinate readers
//! the end-to-end tests check `rot`'s output with ([`pdb_atoms`],
//! [`cif_atoms`]). Those readers are independent of the project's own: they
//! know only the columns of the formats, so they can catch the project's
//! readers and writers disagreeing with the formats.
//!
//! The superposition reference, [`kabsch`], is nalgebra's SVD (re-exported
//! as [`nalgebra`]), independent of rotcore's QCP and Jacobi solvers.
//!
//! It does not depend on the workspace's crates, so every one of them can
//! use it as a dev-dependency (rotcore included, without a cycle); helpers
//! that build the project's types from its numbers stay beside the tests
//! that use them.

pub use nalgebra;

use nalgebra::{Matrix3, Vector3};
use std::io::Write;
use std::path::PathBuf;
use std::process::{Command, Stdio};

/// The rotation matrix of the unit quaternion `[x, y, z, w]` (scalar last), written out
/// from its components: the reference the tests compare the project's conversions with.
///
/// ```
/// let h = 0.5f64.sqrt();
/// let r = testkit::quaternion_matrix([0.0, 0.0, h, h]); // 90° about z
/// assert!((r[0][1] + 1.0).abs() < 1e-15 && (r[1][0] - 1.0).abs() < 1e-15);
/// ```
#[must_use]
pub fn quaternion_matrix([x, y, z, w]: [f64; 4]) -> [[f64; 3]; 3] {
    [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - z * w),
            2.0 * (x * z + y * w),
        ],
        [
            2.0 * (x * y + z * w),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - x * w),
        ],
        [
            2.0 * (x * z - y * w),
            2.0 * (y * z + x * w),
            1.0 - 2.0 * (x * x + y * y),
        ],
    ]
}

/// SplitMix64 (Steele, Lea & Flood, "Fast splittable pseudorandom number
/// generators", OOPSLA 2014): a 64-bit state advanced by the golden-ratio
/// increment and scrambled; a fixed, documented stream for test data.
///
/// ```
/// let mut g = testkit::SplitMix64(7);
/// let u = g.next_f64();
/// assert!((0.0..1.0).contains(&u));
/// assert_eq!(testkit::SplitMix64(7).next_f64(), u);
/// ```
#[derive(Clone, Debug)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    /// The next 64 bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1), from the top 53 bits.
    #[allow(clippy::cast_precision_loss)]
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [−1, 1).
    pub fn unit(&mut self) -> f64 {
        2.0 * self.next_f64() - 1.0
    }

    /// Uniform in [−r, r).
    pub fn range(&mut self, r: f64) -> f64 {
        self.unit() * r
    }

    /// Uniform in `0..n` (0 when `n` is 0; the modulo bias is below 2⁻⁵⁰
    /// for the sizes tests use).
    #[allow(clippy::cast_possible_truncation)]
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n.max(1) as u64) as usize
    }

    /// A point with each coordinate uniform in [−r, r).
    pub fn point(&mut self, r: f64) -> [f64; 3] {
        [self.range(r), self.range(r), self.range(r)]
    }

    /// A unit quaternion (any component order: four numbers of unit
    /// norm), uniformly spread: four numbers in [−1, 1) normalised, those
    /// of norm below 0.1 drawn again.
    pub fn unit_quaternion(&mut self) -> [f64; 4] {
        loop {
            let q = [self.unit(), self.unit(), self.unit(), self.unit()];
            let n = q.iter().map(|x| x * x).sum::<f64>().sqrt();
            if n > 0.1 {
                return q.map(|x| x / n);
            }
        }
    }
}

/// A new empty directory `rot-test-NAME-PID` under the system's temporary
/// directory (removed first if a previous run left it). Test binaries are
/// separate processes, so `name` needs to be unique only within one.
///
/// ```
/// let d = testkit::tmpdir("doc");
/// assert!(d.is_dir() && std::fs::read_dir(&d).unwrap().next().is_none());
/// ```
pub fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rot-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temporary directory");
    d
}

/// Runs `cmd` with `stdin` on a pipe and its output captured; returns
/// (exit status, or −1 for a signal; stdout; stderr).
///
/// The input is written from a thread, so that a large input cannot
/// deadlock against a full stdout pipe. A child that stops reading early
/// (a usage error, a bad line it refuses before the rest) closes the pipe:
/// that broken pipe is the child's choice, not a test failure; any other
/// write error is.
///
/// ```
/// let mut cmd = std::process::Command::new("cat");
/// let (code, out, _) = testkit::run(&mut cmd, b"hi");
/// assert_eq!((code, out.as_slice()), (0, &b"hi"[..]));
/// ```
pub fn run(cmd: &mut Command, stdin: &[u8]) -> (i32, Vec<u8>, Vec<u8>) {
    let mut child = cmd
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    let mut input = child.stdin.take().expect("piped");
    let data = stdin.to_vec();
    let writer = std::thread::spawn(move || match input.write_all(&data) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e),
        _ => Ok(()),
    });
    let out = child.wait_with_output().expect("the binary finishes");
    writer.join().expect("stdin writer").expect("stdin written");
    (out.status.code().unwrap_or(-1), out.stdout, out.stderr)
}

/// Bytes as text, invalid UTF-8 replaced.
pub fn lossy(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// (chain, position) of every `ATOM  `/`HETATM` record of a PDB text, read
/// from the fixed columns (22 and 31–54).
///
/// ```
/// let l = "ATOM      1  N   ALA A   1      11.104   6.134  -6.504  1.00  0.00           N";
/// assert_eq!(testkit::pdb_atoms(l), [("A".to_owned(), [11.104, 6.134, -6.504])]);
/// ```
pub fn pdb_atoms(text: &str) -> Vec<(String, [f64; 3])> {
    text.lines()
        .filter(|l| l.starts_with("ATOM  ") || l.starts_with("HETATM"))
        .map(|l| {
            let f = |a: usize, b: usize| l[a..b].trim().parse::<f64>().unwrap();
            (l[21..22].to_owned(), [f(30, 38), f(38, 46), f(46, 54)])
        })
        .collect()
}

/// (auth_asym_id, label_asym_id, position) of each row of the first
/// `_atom_site` loop of an mmCIF text with whitespace-separated values (as
/// `rot` writes them: no quoted values with spaces).
///
/// ```
/// let t = "loop_\n_atom_site.label_asym_id\n_atom_site.auth_asym_id\n\
///          _atom_site.Cartn_x\n_atom_site.Cartn_y\n_atom_site.Cartn_z\nB A 1 2 3\n#\n";
/// assert_eq!(testkit::cif_atoms(t), [("A".into(), "B".into(), [1.0, 2.0, 3.0])]);
/// ```
pub fn cif_atoms(text: &str) -> Vec<(String, String, [f64; 3])> {
    let (tags, rows) = atom_site_loop(text);
    let col = |n: &str| {
        tags.iter()
            .position(|t| t == &format!("_atom_site.{n}"))
            .unwrap_or_else(|| panic!("no _atom_site.{n}"))
    };
    let (x, y, z, a, lb) = (
        col("Cartn_x"),
        col("Cartn_y"),
        col("Cartn_z"),
        col("auth_asym_id"),
        col("label_asym_id"),
    );
    rows.iter()
        .map(|r| {
            (
                r[a].clone(),
                r[lb].clone(),
                [
                    r[x].parse().unwrap(),
                    r[y].parse().unwrap(),
                    r[z].parse().unwrap(),
                ],
            )
        })
        .collect()
}

/// The tags and rows (split at whitespace) of the first `_atom_site` loop.
fn atom_site_loop(text: &str) -> (Vec<String>, Vec<Vec<String>>) {
    let mut tags = Vec::new();
    let mut rows = Vec::new();
    let mut in_loop = false;
    for l in text.lines() {
        if l.starts_with("_atom_site.") {
            tags.push(l.trim().to_owned());
            in_loop = true;
        } else if in_loop
            && !l.trim().is_empty()
            && !l.starts_with('#')
            && !l.starts_with('_')
            && !l.starts_with("loop_")
        {
            rows.push(l.split_whitespace().map(str::to_owned).collect::<Vec<_>>());
        } else if in_loop && !tags.is_empty() && !rows.is_empty() {
            break;
        }
    }
    (tags, rows)
}

/// The reference least-squares fit of `moving` onto `fixed` (weights `w`,
/// default 1): Kabsch through nalgebra's SVD in f64 (centroids,
/// H = Σ w x̃ ỹᵀ = U Σ Vᵀ, R = V diag(1, 1, sign det(V Uᵀ)) Uᵀ,
/// t = ȳ − R x̄); returns (R, t, the RMSD evaluated point by point).
///
/// ```
/// let p = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 3.0]];
/// let q = p.map(|[x, y, z]| [-y + 5.0, x, z]); // 90° about z, then shifted
/// let (r, t, rmsd) = testkit::kabsch(&p, &q, None);
/// assert!((r[(0, 1)] + 1.0).abs() < 1e-12 && (t[0] - 5.0).abs() < 1e-12 && rmsd < 1e-12);
/// ```
pub fn kabsch(
    moving: &[[f64; 3]],
    fixed: &[[f64; 3]],
    weights: Option<&[f64]>,
) -> (Matrix3<f64>, Vector3<f64>, f64) {
    let w = |i: usize| weights.map_or(1.0, |w| w[i]);
    let total: f64 = (0..moving.len()).map(w).sum();
    let v = |p: &[f64; 3]| Vector3::new(p[0], p[1], p[2]);
    let cx = moving
        .iter()
        .enumerate()
        .fold(Vector3::zeros(), |a, (i, p)| a + v(p) * w(i))
        / total;
    let cy = fixed
        .iter()
        .enumerate()
        .fold(Vector3::zeros(), |a, (i, p)| a + v(p) * w(i))
        / total;
    let mut h = Matrix3::zeros();
    for i in 0..moving.len() {
        h += (v(&moving[i]) - cx) * (v(&fixed[i]) - cy).transpose() * w(i);
    }
    let svd = h.svd(true, true);
    let (u, vt) = (svd.u.unwrap(), svd.v_t.unwrap());
    let d = (vt.transpose() * u.transpose()).determinant().signum();
    let r = vt.transpose() * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * u.transpose();
    let t = cy - r * cx;
    (r, t, ref_rmsd(&r, &t, moving, fixed, weights))
}

/// The weighted RMSD of `R moving + t` against `fixed`, point by point.
pub fn ref_rmsd(
    r: &Matrix3<f64>,
    t: &Vector3<f64>,
    moving: &[[f64; 3]],
    fixed: &[[f64; 3]],
    weights: Option<&[f64]>,
) -> f64 {
    let w = |i: usize| weights.map_or(1.0, |w| w[i]);
    let v = |p: &[f64; 3]| Vector3::new(p[0], p[1], p[2]);
    let (mut s, mut total) = (0.0, 0.0);
    for i in 0..moving.len() {
        s += w(i) * (r * v(&moving[i]) + t - v(&fixed[i])).norm_squared();
        total += w(i);
    }
    (s / total).sqrt()
}

/// The eigenvalues, ascending, of the centred scatter matrix
/// Σ (x − x̄)(x − x̄)ᵀ of `points` (nalgebra's symmetric eigen-solver): the
/// spreads along the principal axes; the two smaller sum to the spread off
/// the best line.
///
/// ```
/// let e = testkit::scatter_eigenvalues(&[[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.5, 0.0], [0.0, -0.5, 0.0]]);
/// assert!(e[0].abs() < 1e-12 && (e[1] - 0.5).abs() < 1e-12 && (e[2] - 2.0).abs() < 1e-12);
/// ```
#[must_use]
pub fn scatter_eigenvalues(points: &[[f64; 3]]) -> [f64; 3] {
    #[allow(clippy::cast_precision_loss)]
    let n = points.len() as f64;
    let c = points
        .iter()
        .fold(Vector3::zeros(), |s, x| s + Vector3::from(*x))
        / n;
    let scatter = points.iter().fold(Matrix3::zeros(), |s, x| {
        let d = Vector3::from(*x) - c;
        s + d * d.transpose()
    });
    let e = scatter.symmetric_eigenvalues();
    let mut e = [e[0], e[1], e[2]];
    e.sort_by(f64::total_cmp);
    e
}
