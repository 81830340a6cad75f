//! Bulk-rotate a million atoms on the GPU (or the CPU when there is no
//! adapter), then hold every coordinate to the f64 reference.
//!
//! ```sh
//! cargo run --release --example gpu_bulk_rotate                 # 10^6 atoms, GPU
//! cargo run --release --example gpu_bulk_rotate -- 20000000 auto # or cpu
//! ```
//!
//! Any Vulkan, Metal or DX12 adapter serves; without a GPU, Mesa's lavapipe
//! (`apt-get install mesa-vulkan-drivers`) runs the same shaders on the CPU.
//! `WGPU_BACKEND`, `WGPU_ADAPTER_NAME` and `WGPU_POWER_PREF` pick the adapter.

use rotcore::{AxisAngle, RigidTransform, Vec3};
use rotgpu::{compare, Bound, DeviceChoice, Rotator};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let n: usize = std::env::args()
        .nth(1)
        .map_or(Ok(1_000_000), |a| a.parse())?;
    let choice = match std::env::args().nth(2).as_deref() {
        None | Some("gpu") => DeviceChoice::Gpu,
        Some("auto") => DeviceChoice::Auto,
        Some("cpu") => DeviceChoice::Cpu,
        Some(other) => return Err(format!("device {other:?}: use gpu, auto or cpu").into()),
    };

    // Packed xyz, 12 bytes a point: the layout of coordinate arrays in
    // memory-mapped trajectories and numpy (n, 3) float32 arrays.
    let atoms = rotgpu::synthetic::globule(n, 50.0, 1);
    let mut out = vec![[0.0f32; 3]; n];

    // One transform for every atom: p ↦ R p + t, R first (active reading).
    // The transform is given in f64; the device computes in f32.
    let rotation = AxisAngle::try_from_degrees(Vec3::new(1.0, 2.0, 3.0), 37.0)?.to_quaternion();
    let t = RigidTransform::new(rotation, Vec3::new(10.0, -5.0, 2.5));

    // The GPU asked for by name (`Auto` would pick the faster path for the
    // job and prefers the CPU over a software adapter). Without an adapter,
    // say why and use the SIMD CPU path.
    let rot = Rotator::new(choice).or_else(|e| {
        eprintln!("no GPU ({e}); using the CPU path");
        Rotator::new(DeviceChoice::Cpu)
    })?;
    println!("device: {}", rot.describe());

    let start = Instant::now();
    rot.transform(&atoms, &t, &mut out)?; // inputs first, output last
    let secs = start.elapsed().as_secs_f64();
    println!(
        "{n} atoms in {:.1} ms ({:.2} GB/s of coordinates in and out, first call included)",
        secs * 1e3,
        (24 * n) as f64 / secs / 1e9
    );

    // Every component against the f64 reference, under the stated bound
    // 4 ε32 (|t_i| + Σ_j |R_ij| |p_j|).
    let report = compare(&atoms, &out, &t, Bound::Matrix);
    println!(
        "max |error| = {:.2e}, worst error / bound = {:.3}",
        report.max_abs, report.max_bound_ratio
    );
    if !report.within_bound() {
        return Err("a coordinate is outside the error bound".into());
    }
    Ok(())
}
