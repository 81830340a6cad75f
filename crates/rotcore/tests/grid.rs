//! The Hopf-fibration grid: size, structure, and its stated covering radius
//! checked against uniform random rotations (every one must lie within the
//! radius of a grid point).
//!
//! The nearest-point search is exact within a bound `b`: the Hopf map
//! SO(3) → S² shortens distances (the sphere angle between the projections
//! of two rotations is at most the rotation angle between them), so every
//! grid point within `b` of a rotation belongs to a sphere pixel within `b`
//! of the rotation's projection, and only those pixels' fibres are searched.

use rotcore::{HopfGrid, Quaternion, RotationMetric, Vec3};

use testkit::SplitMix64 as SplitMix;

/// The grid's points, and each sphere pixel's centre as a unit vector.
struct Points {
    q: Vec<[f64; 4]>,
    centres: Vec<Vec3<f64>>,
    m: usize,
}

/// The Hopf projection of a rotation onto S² (the image of Z under the
/// grid's convention: cos θ = ρ² + λ² − μ² − ν², φ = arg(μ + iν) − arg(ρ + iλ)).
fn project(q: &[f64; 4]) -> Vec3<f64> {
    let (l, m, n, r) = (q[0], q[1], q[2], q[3]);
    let z = r * r + l * l - m * m - n * n;
    let phi = n.atan2(m) - l.atan2(r);
    let s = (1.0 - z * z).max(0.0).sqrt();
    Vec3::new(s * phi.cos(), s * phi.sin(), z)
}

impl Points {
    fn new(g: &HopfGrid) -> Self {
        let q: Vec<[f64; 4]> = g.iter::<f64>().map(|q| q.to_array()).collect();
        let m = g.circle_points();
        let centres = (0..g.sphere_points()).map(|p| project(&q[p * m])).collect();
        Self { q, centres, m }
    }

    /// Smallest angle from `x` to a grid point, when one lies within `bound`.
    fn nearest(&self, x: &[f64; 4], bound: f64, skip: Option<usize>) -> Option<f64> {
        let px = project(x);
        let cos_b = bound.min(std::f64::consts::PI).cos();
        let mut best = 0.0f64;
        for (p, c) in self.centres.iter().enumerate() {
            if c.dot(px) < cos_b - 1e-12 {
                continue;
            }
            for (k, g) in self.q[p * self.m..(p + 1) * self.m].iter().enumerate() {
                if skip == Some(p * self.m + k) {
                    continue;
                }
                let d = (0..4).map(|i| g[i] * x[i]).sum::<f64>().abs();
                best = best.max(d);
            }
        }
        let angle = 2.0 * best.min(1.0).acos();
        (best > 0.0 && angle <= bound).then_some(angle)
    }
}

fn random_q(g: &mut SplitMix) -> [f64; 4] {
    Quaternion::<f64>::from_uniforms(g.next_f64(), g.next_f64(), g.next_f64()).to_array()
}

#[test]
fn grid_sizes_and_points() {
    for level in 0..=HopfGrid::MAX_LEVEL {
        let g = HopfGrid::new(level).unwrap();
        assert_eq!(g.len(), 72 << (3 * level));
        assert_eq!(g.len(), g.sphere_points() * g.circle_points());
    }
    assert!(HopfGrid::new(HopfGrid::MAX_LEVEL + 1).is_none());
    // Distinct rotations (no point given twice, up to the sign of q), with
    // the sphere pixels of equal area: the projections are the HEALPix
    // centres, whose z values average to zero.
    let g = HopfGrid::new(1).unwrap();
    let pts = Points::new(&g);
    for (i, a) in pts.q.iter().enumerate() {
        let n = pts.nearest(a, 1.0, Some(i)).unwrap();
        assert!(n > 0.1, "point {i} has a neighbour at {n}");
    }
    let mean_z: f64 = pts.centres.iter().map(|c| c.z).sum::<f64>() / pts.centres.len() as f64;
    assert!(mean_z.abs() < 1e-12);
    // f32 gives the same points to rounding.
    let q32 = g.rotation::<f32>(100).cast::<f64>();
    assert!(q32.angle_between(&g.rotation::<f64>(100)) < 1e-6);
}

fn check_covering(level: u32, samples: usize) {
    let g = HopfGrid::new(level).unwrap();
    let r: f64 = g.covering_radius();
    let pts = Points::new(&g);
    let mut rng = SplitMix(0xC0FFEE + u64::from(level));
    let mut worst = 0.0f64;
    for _ in 0..samples {
        let x = random_q(&mut rng);
        let d = pts.nearest(&x, r, None);
        assert!(
            d.is_some(),
            "level {level}: a rotation is farther than {r} from every point"
        );
        worst = worst.max(d.unwrap());
    }
    // The stated radius is not loose either: the worst sample comes close.
    assert!(
        worst > 0.8 * r,
        "level {level}: worst {worst} vs stated {r}"
    );
    let sep: f64 = g.min_separation();
    let mut min_sep = f64::INFINITY;
    for (i, a) in pts.q.iter().enumerate().step_by(7) {
        if let Some(d) = pts.nearest(a, 2.0 * r, Some(i)) {
            min_sep = min_sep.min(d);
        }
    }
    assert!(
        min_sep >= sep * (1.0 - 1e-9),
        "level {level}: separation {min_sep} < {sep}"
    );
}

#[test]
fn covering_radius_holds_levels_0_to_2() {
    check_covering(0, 100_000);
    check_covering(1, 100_000);
    check_covering(2, 20_000);
}

#[test]
fn covering_radius_holds_levels_3_and_4() {
    check_covering(3, 20_000);
    check_covering(4, 5_000);
}

#[test]
fn covering_radius_chooses_the_level() {
    for level in 0..=HopfGrid::MAX_LEVEL {
        let g = HopfGrid::new(level).unwrap();
        let r: f64 = g.covering_radius();
        assert_eq!(HopfGrid::with_covering_radius(r), Some(g));
        assert_eq!(
            HopfGrid::with_covering_radius(r * 0.999),
            HopfGrid::new(level + 1)
        );
        if level > 0 {
            assert_eq!(
                HopfGrid::with_covering_radius(r * 2.05).unwrap().level(),
                level - 1
            );
        }
    }
}

/// Measures the covering radius and separation of each level (run with
/// `--ignored --nocapture`; the results, with 2 % margin, are the tables of
/// `grid.rs`).
#[test]
#[ignore]
fn measure_grids() {
    for level in 0..=HopfGrid::MAX_LEVEL {
        let g = HopfGrid::new(level).unwrap();
        let pts = Points::new(&g);
        let bound = 1.6 / f64::from(1u32 << level);
        let mut rng = SplitMix(1 + u64::from(level));
        let n = 1_000_000 >> level.min(3);
        let mut found: Vec<(f64, [f64; 4])> = (0..n)
            .map(|_| {
                let x = random_q(&mut rng);
                (
                    pts.nearest(&x, bound, None)
                        .expect("within the search bound"),
                    x,
                )
            })
            .collect();
        found.sort_by(|a, b| b.0.partial_cmp(&a.0).unwrap());
        let mut worst = found[0].0;
        for (d0, x0) in found.iter().take(100) {
            let (mut d, mut x) = (*d0, Quaternion::try_from_array(*x0).unwrap());
            let mut step = 0.02 / f64::from(1u32 << level);
            while step > 1e-9 {
                let mut improved = false;
                for _ in 0..20 {
                    let v = Vec3::new(
                        rng.next_f64() - 0.5,
                        rng.next_f64() - 0.5,
                        rng.next_f64() - 0.5,
                    );
                    let y = x * Quaternion::exp(v.try_normalize().unwrap() * step);
                    let e = pts.nearest(&y.to_array(), bound, None).unwrap();
                    if e > d {
                        (d, x, improved) = (e, y, true);
                    }
                }
                if !improved {
                    step *= 0.5;
                }
            }
            worst = worst.max(d);
        }
        let mut sep = f64::INFINITY;
        for (i, a) in pts.q.iter().enumerate() {
            if let Some(d) = pts.nearest(a, bound, Some(i)) {
                sep = sep.min(d);
            }
        }
        println!(
            "level {level}: {} points, covering radius {worst:.6} ({:.3}°), separation {sep:.6}",
            g.len(),
            worst.to_degrees()
        );
    }
}

/// HEALPix ring-scheme pixel centres (Górski et al. 2005, §4), written out
/// ring by ring: ring i = 1 … 4N − 1 from the north pole, pixels numbered
/// west to east in increasing φ. Returns (z = cos θ, φ) for every pixel.
fn healpix_centres(n: usize) -> Vec<(f64, f64)> {
    let nf = n as f64;
    let mut out = Vec::with_capacity(12 * n * n);
    for ring in 1..4 * n {
        let (count, z, phi0, dphi) = if ring < n {
            let i = ring as f64;
            let dphi = std::f64::consts::FRAC_PI_2 / i;
            (4 * ring, 1.0 - i * i / (3.0 * nf * nf), 0.5 * dphi, dphi)
        } else if ring <= 3 * n {
            // Rings N, N + 2, … start half a pixel east of φ = 0.
            let s = if (ring - n).is_multiple_of(2) {
                0.5
            } else {
                0.0
            };
            let dphi = std::f64::consts::FRAC_PI_2 / nf;
            (
                4 * n,
                (4.0 * nf - 2.0 * ring as f64) / (3.0 * nf),
                s * dphi,
                dphi,
            )
        } else {
            let i = (4 * n - ring) as f64;
            let dphi = std::f64::consts::FRAC_PI_2 / i;
            (
                4 * (4 * n - ring),
                i * i / (3.0 * nf * nf) - 1.0,
                0.5 * dphi,
                dphi,
            )
        };
        out.extend((0..count).map(|j| (z, phi0 + j as f64 * dphi)));
    }
    out
}

/// The documented construction, point by point: Hopf coordinates (θ, φ)
/// of the HEALPix centres and fibre angles ψ = (k + ½) 2π / (6N), each point
/// a unit quaternion, the points in index order (pixel-major).
#[test]
fn points_are_the_documented_hopf_coordinates() {
    for level in 0..=3 {
        let g = HopfGrid::new(level).unwrap();
        let n = 1usize << level;
        assert_eq!(g.level(), level);
        assert_eq!(g.n_side(), n);
        assert_eq!(g.sphere_points(), 12 * n * n);
        assert_eq!(g.circle_points(), 6 * n);
        assert!(!g.is_empty());
        let centres = healpix_centres(n);
        assert_eq!(centres.len(), g.sphere_points());
        let m = g.circle_points();
        let mut count = 0;
        for (i, q) in g.iter::<f64>().enumerate() {
            assert_eq!(q, g.rotation::<f64>(i));
            let (z, phi) = centres[i / m];
            let psi =
                (i % m) as f64 * std::f64::consts::TAU / m as f64 + std::f64::consts::PI / m as f64;
            let theta = z.clamp(-1.0, 1.0).acos();
            let (c, s) = ((theta / 2.0).cos(), (theta / 2.0).sin());
            let want = [
                c * (psi / 2.0).sin(),
                s * (phi + psi / 2.0).cos(),
                s * (phi + psi / 2.0).sin(),
                c * (psi / 2.0).cos(),
            ];
            let a = q.to_array();
            let norm: f64 = a.iter().map(|x| x * x).sum();
            assert!(
                (norm - 1.0).abs() < 4.0 * f64::EPSILON,
                "point {i} norm² {norm}"
            );
            for k in 0..4 {
                assert!(
                    (a[k] - want[k]).abs() < 1e-13,
                    "level {level} point {i}: {a:?} vs {want:?}"
                );
            }
            count += 1;
        }
        assert_eq!(count, g.len());
    }
}

#[test]
fn every_point_of_every_level_is_a_unit_quaternion() {
    for level in 0..=HopfGrid::MAX_LEVEL {
        let g = HopfGrid::new(level).unwrap();
        for q in g.iter::<f32>() {
            let a = q.to_array().map(f64::from);
            let norm: f64 = a.iter().map(|x| x * x).sum();
            assert!((norm - 1.0).abs() < 4.0 * f64::from(f32::EPSILON));
        }
        assert_eq!(g.iter::<f32>().count(), g.len());
    }
}

#[test]
#[should_panic(expected = "out of range")]
fn rotation_past_the_end_panics() {
    let g = HopfGrid::new(0).unwrap();
    let _ = g.rotation::<f64>(g.len());
}

/// Separation by brute force over every pair of points (levels 0–2): the
/// smallest angle equals the stated one (4 decimals), so no two points
/// coincide; and the covering radius by brute force over all points for
/// random rotations, then a local ascent from the worst: the largest
/// nearest-point angle found lies within the stated radius and within its
/// 2 % margin of it.
#[test]
fn separation_and_covering_by_brute_force() {
    for level in 0..=2 {
        let g = HopfGrid::new(level).unwrap();
        let q: Vec<[f64; 4]> = g.iter::<f64>().map(|q| q.to_array()).collect();
        let angle = |a: &[f64; 4], b: &[f64; 4]| {
            let d: f64 = (0..4).map(|i| a[i] * b[i]).sum();
            2.0 * d.abs().min(1.0).acos()
        };
        let mut best = 0.0f64;
        for (i, a) in q.iter().enumerate() {
            for b in &q[i + 1..] {
                let d: f64 = (0..4).map(|k| a[k] * b[k]).sum();
                best = best.max(d.abs());
            }
        }
        let sep = 2.0 * best.min(1.0).acos();
        let stated: f64 = g.min_separation();
        assert!(
            (sep - stated).abs() < 1e-4,
            "level {level}: separation {sep} vs {stated}"
        );
        let f32_stated: f32 = g.min_separation();
        assert!((f64::from(f32_stated) - stated).abs() < 1e-6);
        if level > 1 {
            continue;
        }
        // Covering radius: nearest point over all points.
        let nearest = |x: &[f64; 4]| q.iter().map(|p| angle(p, x)).fold(f64::INFINITY, f64::min);
        let r: f64 = g.covering_radius();
        let mut rng = SplitMix(0x5EED + u64::from(level));
        let mut found: Vec<(f64, [f64; 4])> = (0..20_000)
            .map(|_| {
                let x = random_q(&mut rng);
                (nearest(&x), x)
            })
            .collect();
        found.sort_by(|a, b| b.0.total_cmp(&a.0));
        let mut worst = 0.0f64;
        for (d0, x0) in found.iter().take(5) {
            let (mut d, mut x) = (*d0, Quaternion::try_from_array(*x0).unwrap());
            let mut step = 0.02;
            while step > 1e-7 {
                let mut improved = false;
                for axis in [Vec3::X, Vec3::Y, Vec3::Z, -Vec3::X, -Vec3::Y, -Vec3::Z] {
                    let y = x * Quaternion::exp(axis * step);
                    let e = nearest(&y.to_array());
                    if e > d {
                        (d, x, improved) = (e, y, true);
                    }
                }
                if !improved {
                    step *= 0.5;
                }
            }
            worst = worst.max(d);
        }
        assert!(worst <= r, "level {level}: {worst} > stated {r}");
        assert!(
            worst >= r / 1.02 - 2e-3,
            "level {level}: {worst} ≪ stated {r}"
        );
    }
}

#[test]
fn with_covering_radius_edges() {
    // Any angle at least level 0's radius gives level 0; below the finest
    // level's radius there is none; f32 angles choose the same levels.
    assert_eq!(HopfGrid::with_covering_radius(3.0_f64), HopfGrid::new(0));
    assert_eq!(HopfGrid::with_covering_radius(0.0_f64), None);
    assert_eq!(HopfGrid::with_covering_radius(0.06_f64), None);
    assert_eq!(HopfGrid::with_covering_radius(0.3_f32), HopfGrid::new(2));
    assert_eq!(HopfGrid::with_covering_radius(f64::NAN), None);
    for level in 0..=HopfGrid::MAX_LEVEL {
        let g = HopfGrid::new(level).unwrap();
        let r64: f64 = g.covering_radius();
        let r32: f32 = g.covering_radius();
        assert!((f64::from(r32) - r64).abs() < 1e-6);
        assert!(r64 > 0.0);
        if level > 0 {
            let coarser: f64 = HopfGrid::new(level - 1).unwrap().covering_radius();
            assert!(
                (coarser / r64 - 2.0).abs() < 0.03,
                "level {level} halves the radius"
            );
        }
    }
}
