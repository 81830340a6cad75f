//! The device jobs against their CPU references, on whatever adapter is
//! found (lavapipe in CI; with `CI` set, no adapter is a failure):
//! Auto's choice, resident coordinates (chained transforms, a caller's
//! buffer), symmetry expansion, trajectory alignment, the RMSD matrix.

use rotcore::RigidTransform;
use rotgpu::{
    affine_rows, compare, AffineRows, Bound, DeviceChoice, GpuContext, GpuError, Rotator, Workload,
};
use std::sync::OnceLock;

fn ctx() -> Option<&'static GpuContext> {
    static CTX: OnceLock<Option<GpuContext>> = OnceLock::new();
    CTX.get_or_init(|| match GpuContext::new() {
        Ok(c) => Some(c),
        Err(e) => {
            assert!(
                std::env::var_os("CI").is_none(),
                "CI is set but no adapter: {e}"
            );
            eprintln!("skipping GPU test: {e}");
            None
        }
    })
    .as_ref()
}

fn gpu() -> Option<Rotator> {
    ctx()?;
    Some(Rotator::new(DeviceChoice::Gpu).expect("an adapter was found"))
}

fn cpu() -> Rotator {
    Rotator::new(DeviceChoice::Cpu).unwrap()
}

mod common;
use common::{moved, Inputs, Rng};

#[test]
fn auto_never_picks_a_software_adapter_and_gpu_still_uses_it() {
    let Some(c) = ctx() else { return };
    let named = std::env::var_os("WGPU_ADAPTER_NAME").is_some();
    let auto = Rotator::new(DeviceChoice::Auto).unwrap();
    eprintln!("auto: {}", auto.describe());
    if c.is_software() && !named {
        // lavapipe in CI: Auto runs every job on the CPU and says why.
        assert!(auto.gpu().is_none());
        assert!(
            auto.describe().starts_with("cpu (auto:"),
            "{}",
            auto.describe()
        );
        assert!(auto.describe().contains("software"), "{}", auto.describe());
        for w in [
            Workload::Transform,
            Workload::Ensemble,
            Workload::Align,
            Workload::RmsdMatrix,
        ] {
            assert_eq!(auto.describe_for(w), "cpu");
        }
    } else if !c.is_software() {
        // A real GPU: the link-bound single transform stays on the CPU,
        // the jobs that favour the device go there.
        assert!(auto.device_for(Workload::Transform).is_none() || named);
        assert!(auto.device_for(Workload::RmsdMatrix).is_some());
    }
    let gpu = Rotator::new(DeviceChoice::Gpu).unwrap();
    assert!(gpu.device_for(Workload::Transform).is_some());
    assert!(gpu.describe().starts_with("gpu: "), "{}", gpu.describe());
}

#[test]
fn resident_chains_compose_on_the_host_and_round_trip() {
    let Some(c) = ctx() else { return };
    let mut rng = Rng(11);
    let input = rng.points(10_007, 500.0);
    let mut coords = c.upload(&input).unwrap();
    assert_eq!(coords.len(), input.len());
    // Untouched: the download is the upload, bit for bit.
    assert_eq!(coords.download().unwrap(), input);
    // Ten transforms, one pass: the composed transform's bound holds.
    let ts: Vec<_> = (0..10).map(|_| rng.rigid(20.0)).collect();
    let mut total = RigidTransform::IDENTITY;
    for t in &ts {
        coords.transform(t);
        total = RigidTransform::new(
            t.rotation * total.rotation,
            t.rotation.rotate(total.translation) + t.translation,
        );
    }
    let out = coords.download().unwrap();
    let r = compare(&input, &out, &total, Bound::Matrix);
    assert!(r.within_bound(), "{:.2} of the bound", r.max_bound_ratio);
    // Applied on the device, then transformed back by the inverse.
    coords.apply().unwrap();
    assert_eq!(coords.download().unwrap(), out);
    coords.transform(&total.inverse());
    let back = coords.download().unwrap();
    let worst = back
        .iter()
        .zip(&input)
        .flat_map(|(a, b)| (0..3).map(move |k| (a[k] - b[k]).abs()))
        .fold(0.0f32, f32::max);
    assert!(worst < 2e-3, "round trip off by {worst} Å");
    // Too many points for one binding is refused before allocating.
    let limit = c
        .limits()
        .max_storage_buffer_binding_size
        .min(c.limits().max_buffer_size);
    let n = usize::try_from(limit / 12 + 1).unwrap();
    let buf = c.device().create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size: 16,
        usage: wgpu::BufferUsages::STORAGE,
        mapped_at_creation: false,
    });
    assert!(matches!(
        c.coords_from_buffer(buf, n),
        Err(GpuError::InvalidBuffer { .. } | GpuError::TooLarge { .. })
    ));
}

#[test]
fn a_callers_buffer_is_used_without_a_copy() {
    let Some(c) = ctx() else { return };
    let mut rng = Rng(12);
    let input = rng.points(3001, 100.0);
    let buf = callers_buffer(c, &input);
    let id = buf.clone();
    let mut coords = c.coords_from_buffer(buf, input.len()).unwrap();
    assert_eq!(coords.buffer(), &id, "the caller's buffer itself");
    let t = rng.rigid(10.0);
    coords.transform(&t);
    let out = coords.download().unwrap();
    assert!(compare(&input, &out, &t, Bound::Matrix).within_bound());
    // Unusable buffers are typed errors.
    let small = c.device().create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size: 16,
        usage: wgpu::BufferUsages::STORAGE,
        mapped_at_creation: false,
    });
    assert!(matches!(
        c.coords_from_buffer(small, 100),
        Err(GpuError::InvalidBuffer { .. })
    ));
    let uniform = c.device().create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size: 1200,
        usage: wgpu::BufferUsages::UNIFORM,
        mapped_at_creation: false,
    });
    assert!(matches!(
        c.coords_from_buffer(uniform, 100),
        Err(GpuError::InvalidBuffer { .. })
    ));
}

/// Repeated passes reuse the previous pass's buffer (ping-pong) and run
/// the four-points-an-invocation kernel on padded buffers and on a
/// caller's buffer of whole quads (4096 points; through the input texture
/// on a software adapter), the blocks kernel on a caller's unpadded one:
/// each pass is held to the bound of the composed transform, and a
/// caller's buffer is never written.
#[test]
fn repeated_passes_stay_within_the_bound_and_spare_a_callers_buffer() {
    let Some(c) = ctx() else { return };
    let mut rng = Rng(13);
    for n in [1usize, 5, 4096, 4099] {
        let input = rng.points(n, 200.0);
        // Uploaded (padded) and a caller's buffer of exactly 12 n bytes.
        let theirs = callers_buffer(c, &input);
        let kept = theirs.clone();
        for mut coords in [
            c.upload(&input).unwrap(),
            c.coords_from_buffer(theirs.clone(), n).unwrap(),
        ] {
            // Each pass against its own input (the previous pass's result).
            let mut before = input.clone();
            for pass in 0..4 {
                let t = rng.rigid(15.0);
                coords.transform(&t);
                coords.apply().unwrap();
                let out = coords.download().unwrap();
                let r = compare(&before, &out, &t, Bound::Matrix);
                assert!(
                    r.within_bound(),
                    "n = {n}, pass {pass}: {:.2} of the bound",
                    r.max_bound_ratio
                );
                before = out;
            }
        }
        // The caller's buffer still holds the input.
        let after = c.coords_from_buffer(kept, n).unwrap().download().unwrap();
        assert_eq!(after, input, "a caller's buffer was written (n = {n})");
    }
}

/// A buffer of exactly 12 bytes a point as a renderer would own it,
/// filled through the queue.
fn callers_buffer(c: &GpuContext, input: &[[f32; 3]]) -> wgpu::Buffer {
    let buf = c.device().create_buffer(&wgpu::BufferDescriptor {
        label: Some("renderer atoms"),
        size: (input.len() * 12) as u64,
        usage: wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::COPY_SRC
            | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    c.queue().write_buffer(&buf, 0, bytemuck::cast_slice(input));
    buf
}

/// Operators with translations and an improper one (an inversion centre).
fn operators(rng: &mut Rng, k: usize) -> Vec<AffineRows> {
    let mut ops: Vec<AffineRows> = (0..k).map(|_| affine_rows(&rng.rigid(60.0))).collect();
    ops[0] = affine_rows(&RigidTransform::IDENTITY);
    if k > 2 {
        ops[2] = [
            [-1.0, 0.0, 0.0, 12.5],
            [0.0, -1.0, 0.0, -3.0],
            [0.0, 0.0, -1.0, 7.25],
        ];
    }
    ops
}

#[test]
fn symmetry_expansion_on_the_device_matches_the_cpu() {
    let (Some(c), Some(gpu)) = (ctx(), gpu()) else {
        return;
    };
    let mut rng = Rng(13);
    // N not a multiple of the workgroup, K operators with translations.
    let input = rng.points(1999, 40.0);
    let ops = operators(&mut rng, 60);
    let mut want = vec![[0.0f32; 3]; input.len() * ops.len()];
    cpu().expand(&input, &ops, &mut want).unwrap();
    let mut got = vec![[0.0f32; 3]; want.len()];
    gpu.expand(&input, &ops, &mut got).unwrap();
    // Resident: K·N copies kept on the device, downloaded on request.
    let resident = c.upload(&input).unwrap().expand(&ops).unwrap();
    assert_eq!(resident.len(), want.len());
    let kept = resident.download().unwrap();
    for (k, op) in ops.iter().enumerate() {
        let block = k * input.len()..(k + 1) * input.len();
        for (i, p) in input.iter().enumerate() {
            for a in 0..3 {
                let exact = op[a][3] + (0..3).map(|b| op[a][b] * f64::from(p[b])).sum::<f64>();
                let scale = op[a][3].abs()
                    + (0..3)
                        .map(|b| (op[a][b] * f64::from(p[b])).abs())
                        .sum::<f64>();
                let bound = 4.0 * f64::from(f32::EPSILON) * scale;
                for (name, v) in [("cpu", &want), ("gpu", &got), ("resident", &kept)] {
                    let e = (f64::from(v[block.start + i][a]) - exact).abs();
                    assert!(e <= bound, "{name} op {k} atom {i}: {e:e} > {bound:e}");
                }
            }
        }
    }
}

#[test]
fn trajectory_alignment_on_the_device_matches_the_cpu() {
    let (Some(c), Some(gpu)) = (ctx(), gpu()) else {
        return;
    };
    let mut rng = Rng(14);
    // A 3,000-atom protein-like chain far from the origin, and frames that
    // are it moved rigidly with 0.5 Å of noise (frame 0: exactly it, moved).
    // 3,000 atoms = one full and one partial workgroup per frame.
    let atoms = 3000;
    let reference = rng.chain(atoms, [40.0, -25.0, 60.0]);
    let frames: Vec<[f32; 3]> = (0..24)
        .flat_map(|f| {
            let t = rng.rigid(200.0);
            moved(&reference, &t, if f == 0 { 0.0 } else { 0.5 }, &mut rng)
        })
        .collect();
    let want = cpu().fit_trajectory(&frames, atoms, &reference).unwrap();
    let got = gpu.fit_trajectory(&frames, atoms, &reference).unwrap();
    assert_eq!(got.len(), want.len());
    // G/N of a frame: Σ|x̃|² + Σ|ỹ|² over N.
    let g_over_n: f64 = 2.0
        * reference
            .iter()
            .map(|p| p.iter().map(|x| f64::from(*x).powi(2)).sum::<f64>())
            .sum::<f64>()
        / atoms as f64;
    let msd_bound = 40.0 * f64::from(f32::EPSILON) * g_over_n;
    for (f, (g, w)) in got.iter().zip(&want).enumerate() {
        let dmsd = (g.rmsd * g.rmsd - w.rmsd * w.rmsd).abs();
        assert!(
            dmsd <= msd_bound + 1e-9,
            "frame {f}: msd off by {dmsd:e} (bound {msd_bound:e})"
        );
        let angle = g.transform.rotation.angle_to(&w.transform.rotation);
        assert!(angle < 1e-5, "frame {f}: rotations differ by {angle:e} rad");
        let dt = (g.transform.translation - w.transform.translation).norm();
        assert!(dt < 5e-3, "frame {f}: translations differ by {dt:e} Å");
    }
    eprintln!(
        "alignment: rmsd {:.4} Å (gpu) vs {:.4} Å (cpu), msd bound {msd_bound:.2e} Å²",
        got[5].rmsd, want[5].rmsd
    );
    // Aligned in one pass on the device: every frame lands on the reference.
    let mut aligned = frames.clone();
    let fits = gpu
        .align_trajectory(&mut aligned, atoms, &reference)
        .unwrap();
    let mut resident = c.upload(&frames).unwrap();
    let fits2 = c.align_frames(&mut resident, atoms, &reference).unwrap();
    assert_eq!(fits, fits2);
    assert_eq!(resident.download().unwrap(), aligned);
    for (f, frame) in aligned.chunks(atoms).enumerate() {
        let s: f64 = frame
            .iter()
            .zip(&reference)
            .map(|(a, b)| {
                (0..3)
                    .map(|k| (f64::from(a[k]) - f64::from(b[k])).powi(2))
                    .sum::<f64>()
            })
            .sum();
        let rmsd = (s / atoms as f64).sqrt();
        assert!(
            (rmsd - fits[f].rmsd).abs() < 2e-3,
            "frame {f}: moved rmsd {rmsd} vs fit {}",
            fits[f].rmsd
        );
    }
    // Shape errors are typed.
    assert!(matches!(
        gpu.fit_trajectory(&frames[..atoms + 1], atoms, &reference),
        Err(GpuError::LengthMismatch { .. })
    ));
    assert!(matches!(
        gpu.fit_trajectory(&frames, atoms, &reference[1..]),
        Err(GpuError::LengthMismatch { .. })
    ));
}

#[test]
fn rmsd_matrices_of_2_to_257_frames_match_the_cpu() {
    let Some(gpu) = gpu() else { return };
    let mut rng = Rng(15);
    let atoms = 214;
    let base = rng.chain(atoms, [10.0, 20.0, -30.0]);
    // Tile edges ± 1 (16 frames a tile edge).
    for f in [2usize, 15, 16, 17, 33, 257] {
        let frames: Vec<[f32; 3]> = (0..f)
            .flat_map(|k| {
                let t = rng.rigid(50.0);
                // Frames 0 and 1 are the base moved rigidly: an RMSD of ~0.
                let noise = if k <= 1 { 0.0 } else { 0.3 + 0.01 * k as f64 };
                moved(&base, &t, noise, &mut rng)
            })
            .collect();
        let want = cpu().rmsd_matrix(&frames, atoms).unwrap();
        let got = gpu.rmsd_matrix(&frames, atoms).unwrap();
        assert_eq!(got.frames(), f);
        let g: Vec<f64> = frames
            .chunks(atoms)
            .map(|fr| {
                let c: [f64; 3] = core::array::from_fn(|k| {
                    fr.iter().map(|p| f64::from(p[k])).sum::<f64>() / atoms as f64
                });
                fr.iter()
                    .map(|p| {
                        (0..3)
                            .map(|k| (f64::from(p[k]) - c[k]).powi(2))
                            .sum::<f64>()
                    })
                    .sum()
            })
            .collect();
        let rounds = 32.0 + atoms as f64 / 32.0;
        let mut worst = 0.0f64;
        for i in 0..f {
            assert_eq!(got.get(i, i), 0.0);
            for j in 0..f {
                let (a, b) = (got.get(i, j), want.get(i, j));
                assert_eq!(a, got.get(j, i), "symmetric");
                let bound = 2.0 * rounds * f64::from(f32::EPSILON) * (g[i] + g[j]) / atoms as f64;
                let dmsd = (a * a - b * b).abs();
                assert!(
                    dmsd <= bound,
                    "F {f}, ({i}, {j}): {a} vs {b} (msd off by {dmsd:e} > {bound:e})"
                );
                worst = worst.max((a - b).abs());
            }
        }
        // The near-identical pair is rescored from its points, not left at
        // the noise floor of G − 2λ₁.
        assert!(got.get(0, 1) < 1e-3, "identical frames: {}", got.get(0, 1));
        eprintln!("rmsd matrix, F = {f}: worst |Δrmsd| {worst:.2e} Å");
    }
}

#[test]
fn a_nan_frame_is_named_on_the_device_as_on_the_cpu() {
    let (Some(c), Some(gpu)) = (ctx(), gpu()) else {
        return;
    };
    let mut rng = Rng(16);
    let atoms = 2500;
    let reference = rng.chain(atoms, [5.0, 5.0, 5.0]);
    let mut frames: Vec<[f32; 3]> = (0..6)
        .flat_map(|_| moved(&reference, &rng.rigid(20.0), 0.2, &mut rng))
        .collect();
    frames[3 * atoms + 2100][2] = f32::NAN;
    frames[4 * atoms + 7][0] = f32::INFINITY;
    let named = |r: Result<usize, GpuError>| match r {
        Err(GpuError::NonFinite { frame, atom, .. }) => (frame, atom),
        other => panic!("expected NonFinite, got {other:?}"),
    };
    // Rotator: the same check, before any work, on each device and job.
    for rot in [&cpu(), &gpu] {
        let n = |x| named(x);
        assert_eq!(
            n(rot
                .fit_trajectory(&frames, atoms, &reference)
                .map(|f| f.len())),
            (3, 2100)
        );
        assert_eq!(
            n(rot
                .rmsd_to_reference(&frames, atoms, &reference)
                .map(|f| f.len())),
            (3, 2100)
        );
        assert_eq!(
            n(rot.rmsd_matrix(&frames, atoms).map(|m| m.frames())),
            (3, 2100)
        );
        let mut moved_frames = frames.clone();
        assert_eq!(
            n(rot
                .align_trajectory(&mut moved_frames, atoms, &reference)
                .map(|f| f.len())),
            (3, 2100)
        );
        let bits =
            |v: &[[f32; 3]]| -> Vec<u32> { v.iter().flatten().map(|x| x.to_bits()).collect() };
        assert_eq!(
            bits(&moved_frames),
            bits(&frames),
            "no frame moved on error"
        );
    }
    // Resident coordinates: the device sums find the frame, the host the atom.
    let mut resident = c.upload(&frames).unwrap();
    assert_eq!(
        named(
            c.fit_frames(&mut resident, atoms, &reference)
                .map(|f| f.len())
        ),
        (3, 2100)
    );
    assert_eq!(
        named(c.rmsd_matrix(&frames, atoms).map(|m| m.frames())),
        (3, 2100)
    );
}

#[test]
fn weighted_or_f64_jobs_are_routed_once() {
    let Some(gpu) = gpu() else { return };
    let mut rng = Rng(17);
    let atoms = 300;
    let reference = rng.chain(atoms, [0.0; 3]);
    let frames: Vec<[f32; 3]> = (0..4)
        .flat_map(|_| moved(&reference, &rng.rigid(5.0), 0.3, &mut rng))
        .collect();
    let weights = vec![2.0f32; atoms];
    let options = rotgpu::FitOptions::new().with_weights(Some(&weights));
    // An explicit GPU refuses what it does not run ...
    assert!(matches!(
        gpu.fit_trajectory_with(&frames, atoms, &reference, &options),
        Err(GpuError::GpuUnsupported { .. })
    ));
    let frames64: Vec<[f64; 3]> = frames.iter().map(|p| p.map(f64::from)).collect();
    let reference64: Vec<[f64; 3]> = reference.iter().map(|p| p.map(f64::from)).collect();
    assert!(matches!(
        gpu.rmsd_matrix(&frames64, atoms),
        Err(GpuError::GpuUnsupported { .. })
    ));
    // ... and the unweighted f32 job there agrees with the CPU's f64 route.
    let on_gpu = gpu.rmsd_to_reference(&frames, atoms, &reference).unwrap();
    let on_cpu = cpu()
        .rmsd_to_reference(&frames64, atoms, &reference64)
        .unwrap();
    for (g, c) in on_gpu.iter().zip(&on_cpu) {
        assert!((g - c).abs() < 1e-4, "{g} vs {c}");
    }
}

/// f32 frames at scales where f32 products overflow (1e19, 1e20 Å) or
/// underflow (1e-25, 1e-35 Å): every job, on both devices, within 1e-6
/// (relative) of rotcore's f64 fit of the same values. Overflowed sums
/// were once rescored under their own garbage rotation (16 % off; the
/// device's named a NaN at atom 0), and underflowed ones trusted (28 %).
#[test]
fn f32_frames_at_extreme_scales_fit_as_in_f64() {
    let mut rng = Rng(71);
    let atoms = 50;
    let unit: Vec<[f64; 3]> = (0..atoms)
        .map(|_| [rng.unit(), rng.unit(), rng.unit()])
        .collect();
    let mut devices = vec![("cpu", cpu())];
    devices.extend(gpu().map(|g| ("gpu", g)));
    for scale in [1e19, 1e20, 1e-25, 1e-35] {
        #[allow(clippy::cast_possible_truncation)]
        let frames: Vec<[f32; 3]> = (0..4)
            .flat_map(|_| {
                let q = rng.rotation();
                unit.iter()
                    .map(|p| {
                        let v = q.rotate(rotcore::Vec3::from_array(*p));
                        [v.x, v.y, v.z].map(|c| ((c + 0.05 * rng.unit()) * scale) as f32)
                    })
                    .collect::<Vec<_>>()
            })
            .collect();
        let f64s: Vec<[f64; 3]> = frames.iter().map(|p| p.map(f64::from)).collect();
        let want = |i: usize, j: usize| {
            let s = rotcore::superpose(
                &f64s[i * atoms..][..atoms],
                &f64s[j * atoms..][..atoms],
                None,
            );
            s.unwrap().rmsd
        };
        let close = |got: f64, want: f64, what: &str| {
            assert!(
                (got / want - 1.0).abs() < 1e-6,
                "{what} at {scale:e}: {got:e} against {want:e}"
            );
        };
        let reference = &frames[..atoms];
        for (name, r) in &devices {
            let rmsd = r.rmsd_to_reference(&frames, atoms, reference).unwrap();
            let fits = r.fit_trajectory(&frames, atoms, reference).unwrap();
            let m = r.rmsd_matrix(&frames, atoms).unwrap();
            for k in 1..4 {
                close(
                    rmsd[k],
                    want(k, 0),
                    &format!("{name} rmsd_to_reference {k}"),
                );
                close(fits[k].rmsd, want(k, 0), &format!("{name} fit {k}"));
                for j in 0..k {
                    close(
                        m.get(k, j),
                        want(k, j),
                        &format!("{name} matrix ({k}, {j})"),
                    );
                }
            }
        }
    }
}
