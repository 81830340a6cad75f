//! `rot demo`: the main job on an embedded default — a synthetic structure
//! rotated on the GPU (lavapipe when there is no GPU) and on the CPU, the
//! two checked against each other and the f64 reference.

use rotcore::{Quaternion, RigidTransform, Vec3};
use rotgpu::{compare, DeviceChoice, GpuContext, Kernel, Rotator};
use std::time::Instant;

/// The options of `rot demo`.
#[derive(clap::Args)]
#[command(after_help = "\
Examples:
  rot demo --atoms 100000 --device cpu
  rot demo --atoms 1000000 --seed 7

Exit status: 0 when every result is within the documented bound, 1 on a
device failure, a disagreement or too little memory, 2 for bad usage.")]
pub struct Args {
    /// Number of atoms.
    #[arg(long, default_value_t = 10_000_000)]
    atoms: usize,
    /// Seed of the synthetic structure.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// auto, gpu or cpu.
    #[arg(long, default_value = "auto")]
    device: DeviceChoice,
}

impl Args {
    /// Runs the demo.
    ///
    /// # Errors
    /// Status 1 (already reported) on a failure or a disagreement.
    pub fn run(&self) -> crate::error::Result {
        match run(self.atoms, self.seed, self.device) {
            0 => Ok(()),
            code => Err(crate::error::Error::reported(
                u8::try_from(code).unwrap_or(1),
            )),
        }
    }
}

fn rate(n: usize, secs: f64) -> String {
    #[allow(clippy::cast_precision_loss)]
    let r = n as f64 / secs / 1e6;
    format!("{r:.1} M atoms/s")
}

/// Runs the demo and prints the table. Returns the exit status.
pub fn run(atoms: usize, seed: u64, device: DeviceChoice) -> i32 {
    if !memory_for(atoms, device) {
        return 1;
    }
    let t0 = Instant::now();
    let input = rotgpu::synthetic::globule(atoms, 100.0, seed);
    let q = Quaternion::try_from_unnormalized(0.3, -0.5, 0.7, 0.4).expect("non-zero");
    let t = RigidTransform::new(q, Vec3::new(12.5, -3.0, 40.0));
    println!(
        "rot demo: {atoms} synthetic atoms (seed {seed}), generated in {:.2} s",
        t0.elapsed().as_secs_f64()
    );
    let Some(cpu) = cpu_pass(&input, &t) else {
        return 1;
    };
    let rotator = match Rotator::new(device) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return 1;
        }
    };
    print_cpu(&rotator, atoms, &cpu);
    // The demo runs the GPU beside the CPU whenever an adapter exists (a
    // software one too), unless the CPU was chosen: the table compares them.
    let gpu = match device {
        DeviceChoice::Cpu => None,
        _ => GpuContext::new().ok(),
    };
    let Some(gpu) = gpu else {
        println!("{:<34} none: {}", "GPU", rotator.describe());
        return 0;
    };
    let mut ok = cpu.report.within_bound();
    for kernel in [Kernel::Matrix, Kernel::DiamondSS] {
        match gpu_pass(&gpu, kernel, &input, &t, &cpu.out) {
            Some(within) => ok &= within,
            None => return 1,
        }
    }
    if ok {
        println!("\nGPU and CPU agree with the f64 reference within the documented bound.");
        0
    } else {
        println!("\nDISAGREEMENT: a result exceeds the documented bound.");
        1
    }
}

/// Whether the demo's memory can be had, with a message when not.
///
/// Measured peak use: 64 B per atom on the CPU (input, output and the
/// per-point error report) and about 155 B with the GPU (its input and
/// output buffers and the second kernel's output). Refuse cleanly, with
/// the estimate, rather than abort when that much cannot be had.
fn memory_for(atoms: usize, device: DeviceChoice) -> bool {
    let per_atom: usize = if device == DeviceChoice::Cpu { 64 } else { 160 };
    let need = atoms.checked_mul(per_atom);
    let mut probe: Vec<u8> = Vec::new();
    if need.is_none_or(|n| probe.try_reserve_exact(n).is_err()) {
        eprintln!(
            "error: not enough memory for {atoms} atoms (the demo needs about {} bytes, \
             {per_atom} per atom{})",
            need.map_or_else(|| "more than usize::MAX".to_owned(), |n| n.to_string()),
            if device == DeviceChoice::Cpu {
                ""
            } else {
                " with the GPU"
            }
        );
        return false;
    }
    true
}

/// The CPU's result, time and error against the f64 reference.
struct CpuPass {
    out: Vec<[f32; 3]>,
    secs: f64,
    report: rotgpu::Report,
}

/// Rotates `input` on the CPU (pages warmed once, then timed); `None`
/// after reporting a failure.
fn cpu_pass(input: &[[f32; 3]], t: &RigidTransform<f64>) -> Option<CpuPass> {
    let mut out = vec![[0.0f32; 3]; input.len()];
    let cpu = Rotator::new(DeviceChoice::Cpu).ok()?;
    let _ = cpu.transform(input, t, &mut out);
    let c0 = Instant::now();
    if let Err(e) = cpu.transform(input, t, &mut out) {
        eprintln!("error: {e}");
        return None;
    }
    let secs = c0.elapsed().as_secs_f64();
    let report = compare(input, &out, t, rotgpu::Bound::Matrix);
    Some(CpuPass { out, secs, report })
}

/// The table's device and CPU rows.
fn print_cpu(rotator: &Rotator, atoms: usize, cpu: &CpuPass) {
    println!();
    println!("{:<34} {}", "device", rotator.describe());
    println!("{:<34} {atoms}", "atoms");
    println!(
        "{:<34} {:.4} s  ({})",
        "CPU (all cores) time",
        cpu.secs,
        rate(atoms, cpu.secs)
    );
    println!(
        "{:<34} {:.3e} Å  (max {:.2} of the bound)",
        "CPU max error vs f64", cpu.report.max_abs, cpu.report.max_bound_ratio
    );
}

/// One GPU kernel: timed end to end (and alone on resident points for the
/// matrix form), checked against the f64 reference and the CPU, printed;
/// whether it is within its bound (`None` after reporting a failure).
fn gpu_pass(
    gpu: &GpuContext,
    kernel: Kernel,
    input: &[[f32; 3]],
    t: &RigidTransform<f64>,
    cpu_out: &[[f32; 3]],
) -> Option<bool> {
    let atoms = input.len();
    let mut out = vec![[0.0f32; 3]; atoms];
    let on_gpu = Rotator::from_context(GpuContext::new().ok()?).with_kernel(kernel);
    let _ = on_gpu.transform(input, t, &mut out);
    let g0 = Instant::now();
    if let Err(e) = on_gpu.transform(input, t, &mut out) {
        eprintln!("error: {e}");
        return None;
    }
    let e2e = g0.elapsed().as_secs_f64();
    let kernel_s = (kernel == Kernel::Matrix && atoms > 0)
        .then(|| kernel_time(gpu, input, t))
        .flatten();
    let r = compare(input, &out, t, kernel.bound());
    let vs_cpu = out
        .iter()
        .zip(cpu_out)
        .map(|(a, b)| (0..3).map(|i| (a[i] - b[i]).abs()).fold(0.0f32, f32::max))
        .fold(0.0f32, f32::max);
    println!(
        "{}:",
        match kernel {
            Kernel::Matrix => "S·S once, matrix kernel",
            Kernel::DiamondSS => "S applied twice per atom",
        }
    );
    if let Some(k) = kernel_s {
        println!("  {:<32} {k:.4} s  ({})", "GPU kernel time", rate(atoms, k));
    }
    let what = "GPU end to end (up+run+down)";
    println!("  {what:<32} {e2e:.4} s  ({})", rate(atoms, e2e));
    println!(
        "  {:<32} {:.3e} Å, p99 {:.3e} Å  ({:.2} of the bound)",
        "GPU max error vs f64", r.max_abs, r.p99_abs, r.max_bound_ratio
    );
    println!("  {:<32} {vs_cpu:.3e} Å", "GPU vs CPU max difference");
    Some(r.within_bound())
}

/// The kernel alone on resident points (one pass of the matrix form, after
/// one untimed pass).
fn kernel_time(gpu: &GpuContext, input: &[[f32; 3]], t: &RigidTransform<f64>) -> Option<f64> {
    let mut res = gpu.upload(input).ok()?;
    // One pass untimed first, as for the end-to-end time: the first pass
    // on resident points pays for creating its pipeline and input texture.
    res.transform(t);
    res.apply().ok()?;
    res.transform(t);
    let k0 = Instant::now();
    res.apply().ok()?;
    Some(k0.elapsed().as_secs_f64())
}
