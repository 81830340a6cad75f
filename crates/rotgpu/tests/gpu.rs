//! GPU results against the f64 CPU reference, on whatever adapter is found
//! (lavapipe in CI). With `CI` set, no adapter is a failure; elsewhere the
//! tests skip with a printed reason.

use rotcore::{Quaternion, RigidTransform, Vec3};
use rotgpu::{compare, Bound, DeviceChoice, GpuContext, GpuError, Kernel, Rotator};
use std::sync::OnceLock;

mod common;
use common::{Inputs, Rng};

fn context(chunk: Option<usize>, row_groups: Option<u32>) -> Option<GpuContext> {
    match GpuContext::new() {
        Ok(mut c) => {
            eprintln!(
                "adapter: {} ({:?})",
                c.adapter_name(),
                c.adapter_info().backend
            );
            if let Some(n) = chunk {
                c = c.with_chunk_points(n);
            }
            if let Some(g) = row_groups {
                c = c.with_max_row_groups(g);
            }
            Some(c)
        }
        Err(e) => {
            assert!(
                std::env::var_os("CI").is_none(),
                "CI is set but no GPU adapter was found: {e}"
            );
            eprintln!("skipping GPU test: {e}");
            None
        }
    }
}

/// Every job on the GPU, whatever the adapter.
fn shared() -> Option<&'static Rotator> {
    static ROT: OnceLock<Option<Rotator>> = OnceLock::new();
    ROT.get_or_init(|| context(None, None).map(Rotator::from_context))
        .as_ref()
}

fn cpu() -> Rotator {
    Rotator::new(DeviceChoice::Cpu).unwrap()
}

/// Points per chunk in the small-chunk context.
const SMALL_CHUNK: usize = 4096;

/// Small chunks (4096 points = 4 workgroups of 1024) and dispatch rows of 2
/// workgroups, so the multi-chunk and 2-D paths run on small arrays.
fn small_chunks() -> Option<&'static Rotator> {
    static ROT: OnceLock<Option<Rotator>> = OnceLock::new();
    ROT.get_or_init(|| context(Some(SMALL_CHUNK), Some(2)).map(Rotator::from_context))
        .as_ref()
}

/// As [`small_chunks`], always through staging buffers (the path of
/// discrete GPUs), so both transfer paths run wherever the tests run.
fn small_chunks_staging() -> Option<&'static Rotator> {
    static ROT: OnceLock<Option<Rotator>> = OnceLock::new();
    ROT.get_or_init(|| {
        context(Some(SMALL_CHUNK), Some(2))
            .map(|c| Rotator::from_context(c.with_staging_transfers()))
    })
    .as_ref()
}

fn bound_of(kernel: Kernel) -> Bound {
    kernel.bound()
}

fn gpu_ctx(rot: &Rotator) -> &GpuContext {
    rot.gpu().expect("a GPU rotator")
}

/// Transforms on the GPU and asserts the bound against the f64 reference.
fn check(rot: &Rotator, input: &[[f32; 3]], t: &RigidTransform<f64>, kernel: Kernel) {
    let mut out = vec![[f32::NAN; 3]; input.len()];
    rot.transform(input, t, &mut out).unwrap();
    let r = compare(input, &out, t, bound_of(kernel));
    assert!(
        r.within_bound(),
        "{kernel:?}, N = {}: max error {:e}, {:?} ulp, {:.2} of the bound",
        input.len(),
        r.max_abs,
        r.max_ulp,
        r.max_bound_ratio
    );
}

fn half_turns() -> Vec<Quaternion<f64>> {
    [
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [1.0, 1.0, 0.0],
        [1.0, 1.0, 1.0],
    ]
    .iter()
    .map(|a| Quaternion::try_from_unnormalized(a[0], a[1], a[2], 0.0).unwrap())
    .collect()
}

#[test]
fn sizes_around_workgroup_edges_both_kernels() {
    let Some(rot) = shared() else { return };
    let mut rng = Rng(1);
    for n in [0usize, 1, 63, 64, 65, 255, 256, 257, 1000] {
        let input = rng.points(n, 1000.0);
        for kernel in [Kernel::Matrix, Kernel::DiamondSS] {
            let rot = Rotator::from_context(context(None, None).unwrap()).with_kernel(kernel);
            check(&rot, &input, &RigidTransform::IDENTITY, kernel);
            for q in half_turns() {
                check(&rot, &input, &RigidTransform::from_rotation(q), kernel);
            }
            let t = rng.rigid(50.0);
            check(&rot, &input, &t, kernel);
            check(&rot, &input, &t.inverse(), kernel);
        }
    }
    let _ = rot;
}

#[test]
fn identity_leaves_points_exactly() {
    let Some(rot) = shared() else { return };
    let input = Rng(7).points(4097, 1000.0);
    let mut out = vec![[0.0f32; 3]; input.len()];
    rot.transform(&input, &RigidTransform::IDENTITY, &mut out)
        .unwrap();
    assert_eq!(out, input);
}

#[test]
fn chunk_boundaries_and_two_dimensional_dispatch() {
    let (Some(mapped), Some(staged)) = (small_chunks(), small_chunks_staging()) else {
        return;
    };
    eprintln!(
        "direct mapping of storage buffers: {}",
        gpu_ctx(mapped).maps_storage_buffers()
    );
    assert!(!gpu_ctx(staged).maps_storage_buffers());
    for rot in [mapped, staged] {
        assert_eq!(gpu_ctx(rot).chunk_points(), SMALL_CHUNK);
        let mut rng = Rng(2);
        // Around one chunk, around two, and five chunks (both buffer sets
        // reused twice). Rows of 2 workgroups make each chunk a 2 × 2 dispatch.
        let c = SMALL_CHUNK;
        for n in [c - 1, c, c + 1, 2 * c - 1, 2 * c, 2 * c + 1, 5 * c + 17] {
            let input = rng.points(n, 1000.0);
            check(rot, &input, &rng.rigid(50.0), Kernel::Matrix);
        }
        // In place, across chunks.
        let input = rng.points(3 * c + 5, 1000.0);
        let t = rng.rigid(50.0);
        let mut points = input.clone();
        rot.transform_in_place(&mut points, &t).unwrap();
        assert!(compare(&input, &points, &t, Bound::Matrix).within_bound());
    }
}

#[test]
fn a_million_random_points_within_1000_angstrom() {
    let Some(rot) = shared() else { return };
    let mut rng = Rng(3);
    let input = rng.points(1_000_000, 1000.0);
    for kernel in [Kernel::Matrix, Kernel::DiamondSS] {
        let rot = Rotator::from_context(context(None, None).unwrap()).with_kernel(kernel);
        let t = rng.rigid(50.0);
        let r = rot.verify(&input, &t).unwrap();
        eprintln!(
            "{kernel:?}: max {:.3e} Å, p99 {:.3e} Å, max {:?} ulp, p99 {:?} ulp over {} components, {:.2} of bound",
            r.max_abs, r.p99_abs, r.max_ulp, r.p99_ulp, r.ulp_components, r.max_bound_ratio
        );
        assert!(r.within_bound());
        assert_eq!(r.points, input.len());
        assert_eq!(r.bound, kernel.bound());
        // And the CPU path meets the same bound as the matrix kernel.
        let c = cpu().verify(&input, &t).unwrap();
        assert!(c.within_bound());
        assert_eq!(c.bound, Bound::Matrix);
    }
    let _ = rot;
}

#[test]
fn ensemble_of_rotations() {
    let Some(rot) = small_chunks() else { return };
    let mut rng = Rng(4);
    let input = rng.points(SMALL_CHUNK + 1500, 500.0);
    let transforms: Vec<_> = (0..5).map(|_| rng.rigid(50.0)).collect();
    let mut out = vec![[0.0f32; 3]; input.len() * transforms.len()];
    rot.transform_ensemble(&input, &transforms, &mut out)
        .unwrap();
    let mut cpu_out = vec![[0.0f32; 3]; out.len()];
    cpu()
        .transform_ensemble(&input, &transforms, &mut cpu_out)
        .unwrap();
    for (m, t) in transforms.iter().enumerate() {
        let block = &out[m * input.len()..(m + 1) * input.len()];
        assert!(
            compare(&input, block, t, Bound::Matrix).within_bound(),
            "block {m}"
        );
        let cblock = &cpu_out[m * input.len()..(m + 1) * input.len()];
        assert!(
            compare(&input, cblock, t, Bound::Matrix).within_bound(),
            "cpu block {m}"
        );
    }
    // Wrong output length is an error, not a panic.
    let mut short = vec![[0.0f32; 3]; 10];
    assert!(matches!(
        rot.transform_ensemble(&input, &transforms, &mut short),
        Err(GpuError::LengthMismatch { .. })
    ));
}

#[test]
fn grouped_rigid_bodies() {
    let Some(rot) = small_chunks() else { return };
    let mut rng = Rng(5);
    let n = 3 * SMALL_CHUNK + 5;
    let input = rng.points(n, 800.0);
    let transforms: Vec<_> = (0..7).map(|_| rng.rigid(50.0)).collect();
    // Chains: contiguous runs of one group, with a few stray points.
    #[allow(clippy::cast_possible_truncation)]
    let groups: Vec<u32> = (0..n)
        .map(|i| ((i / 431 + usize::from(i % 97 == 0)) % 7) as u32)
        .collect();
    for r in [rot, &cpu()] {
        let mut out = vec![[0.0f32; 3]; n];
        r.transform_grouped(&input, &groups, &transforms, &mut out)
            .unwrap();
        for (i, (p, o)) in input.iter().zip(&out).enumerate() {
            let t = &transforms[groups[i] as usize];
            let rep = compare(
                std::slice::from_ref(p),
                std::slice::from_ref(o),
                t,
                Bound::Matrix,
            );
            assert!(rep.within_bound(), "point {i}");
        }
    }
    let mut bad = groups.clone();
    bad[17] = 7;
    let mut out = vec![[0.0f32; 3]; n];
    match rot.transform_grouped(&input, &bad, &transforms, &mut out) {
        Err(GpuError::GroupOutOfRange {
            point: 17,
            index: 7,
            groups: 7,
        }) => {}
        other => panic!("expected GroupOutOfRange, got {other:?}"),
    }
}

#[test]
fn f64_coordinates_through_centred_offsets_without_shader_f64() {
    let Some(ctx) = context(None, None) else {
        return;
    };
    let rot = Rotator::from_context(ctx.without_shader_f64());
    assert!(!rot.f64_is_exact());
    let mut rng = Rng(6);
    // A 50 Å molecule far from the origin (10^4 Å): absolute f32 would lose
    // about 1e-3 Å there; offsets from the centroid keep f32's error on 50 Å.
    let far = [1.0e4, -2.0e4, 3.0e4];
    let input: Vec<[f64; 3]> = (0..100_000)
        .map(|_| {
            [
                far[0] + rng.range(50.0),
                far[1] + rng.range(50.0),
                far[2] + rng.range(50.0),
            ]
        })
        .collect();
    let t = rng.rigid(50.0);
    let mut out = vec![[0.0f64; 3]; input.len()];
    rot.transform_f64(&input, &t, &mut out).unwrap();
    let mut max_err = 0.0f64;
    for (p, o) in input.iter().zip(&out) {
        let want = t.transform_point(Vec3::from_array(*p)).to_array();
        for i in 0..3 {
            max_err = max_err.max((o[i] - want[i]).abs());
        }
    }
    // Bound: 5 ε32 · ‖offset‖₁ with ‖offset‖₁ ≤ 3 · 50 √3 (offsets within the
    // box's diagonal after rotation) plus f64 rounding of 10^4.
    let bound = 5.0 * f64::from(f32::EPSILON) * 3.0 * 50.0 * 3f64.sqrt() + 1e-9;
    eprintln!("f64 via centred f32 offsets: max error {max_err:.3e} Å (bound {bound:.3e})");
    assert!(max_err <= bound, "{max_err} > {bound}");
    assert!(rot
        .describe_for(rotgpu::Workload::Transform)
        .contains("f32 offsets"));
}

#[test]
fn too_large_requests_are_clean_errors() {
    let Some(rot) = shared() else { return };
    let input = vec![[0.0f32; 3]; 4];
    // More transforms than one storage binding holds.
    let limit = gpu_ctx(rot).limits().max_storage_buffer_binding_size;
    let too_many = usize::try_from(limit / 64 + 1).unwrap();
    let groups = vec![0u32; 4];
    let transforms = vec![RigidTransform::IDENTITY; too_many];
    let mut out = vec![[0.0f32; 3]; 4];
    match rot.transform_grouped(&input, &groups, &transforms, &mut out) {
        Err(GpuError::TooLarge { what, .. }) => assert!(what.contains("transforms")),
        other => panic!("expected TooLarge, got {other:?}"),
    }
    // A huge host allocation is reported, not aborted; one past the
    // address space is reported before it is tried, its size unwrapped.
    assert!(matches!(
        rotgpu::try_alloc_points(isize::MAX as usize / 16),
        Err(GpuError::OutOfHostMemory { bytes }) if bytes == (isize::MAX as u64 / 16) * 12
    ));
    assert!(matches!(
        rotgpu::try_alloc_points(usize::MAX / 16),
        Err(GpuError::TooLarge { requested, .. }) if requested == (usize::MAX as u64 / 16).saturating_mul(12)
    ));
}

#[test]
fn f64_shader_pooled_in_chunks_against_the_f64_reference() {
    let Some(rot) = small_chunks() else { return };
    let ctx = gpu_ctx(rot);
    if !ctx.has_f64() {
        assert!(
            std::env::var_os("CI").is_none(),
            "lavapipe in CI has SHADER_F64"
        );
        eprintln!("skipping: {} has no SHADER_F64", ctx.adapter_name());
        return;
    }
    let mut rng = Rng(9);
    // Several chunks (2048 f64 points each: the bytes of an f32 chunk) and
    // an offset far from the origin; twice, so the pooled buffers are reused.
    for n in [3 * SMALL_CHUNK + 7, SMALL_CHUNK / 2 - 1] {
        let t = rng.rigid(50.0);
        let r = t.rotation.to_matrix();
        let tr = t.translation.to_array();
        let input: Vec<[f64; 3]> = (0..n)
            .map(|_| {
                [
                    1.0e4 + rng.range(50.0),
                    -2.0e4 + rng.range(50.0),
                    3.0e4 + rng.range(50.0),
                ]
            })
            .collect();
        let mut out = vec![[0.0f64; 3]; input.len()];
        rot.transform_f64(&input, &t, &mut out).unwrap();
        let mut worst = 0.0f64;
        for (p, o) in input.iter().zip(&out) {
            let want = t.transform_point(Vec3::from_array(*p)).to_array();
            for i in 0..3 {
                // The f64 analogue of the matrix bound: 4 ε64 (|t_i| + Σ|R_ij||p_j|).
                let bound = 4.0
                    * f64::EPSILON
                    * (tr[i].abs() + (0..3).map(|j| r.m[i][j].abs() * p[j].abs()).sum::<f64>());
                let e = (o[i] - want[i]).abs();
                assert!(e <= bound, "{e} > {bound}");
                worst = worst.max(e);
            }
        }
        eprintln!("f64 shader at 3·10^4 Å, {n} points: max error {worst:.3e} Å");
    }
}
