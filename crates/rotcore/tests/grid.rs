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
