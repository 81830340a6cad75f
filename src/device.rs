//! The device choice of every device-using command, in one place: which
//! `rotgpu::Rotator` a job runs on, the line that says so on standard
//! error, and the progress bars of long jobs.

use crate::error::{Error, Result};
use std::sync::Mutex;
use std::thread::JoinHandle;

/// A device probe started before the job reads its inputs.
type Early = (
    rotgpu::DeviceChoice,
    JoinHandle<std::result::Result<rotgpu::Rotator, rotgpu::GpuError>>,
);

static EARLY: Mutex<Option<Early>> = Mutex::new(None);

/// Starts building `choice`'s rotator on its own thread, for a command
/// that will call [`batch`] after reading its inputs: a GPU probe loads
/// the drivers (0.1–0.2 s here, lavapipe's included), which then overlaps
/// the reading instead of following it. `--device cpu` starts nothing.
pub fn probe_early(choice: rotgpu::DeviceChoice) {
    if choice == rotgpu::DeviceChoice::Cpu {
        return;
    }
    let handle = std::thread::spawn(move || rotgpu::Rotator::new(choice));
    if let Ok(mut slot) = EARLY.lock() {
        *slot = Some((choice, handle));
    }
}

/// `choice`'s rotator: the early probe's when one was started for it.
fn rotator(choice: rotgpu::DeviceChoice) -> std::result::Result<rotgpu::Rotator, rotgpu::GpuError> {
    let early = EARLY.lock().ok().and_then(|mut slot| slot.take());
    match early {
        Some((c, handle)) if c == choice => handle
            .join()
            .unwrap_or_else(|_| rotgpu::Rotator::new(choice)),
        _ => rotgpu::Rotator::new(choice),
    }
}

/// The rotator of a superposition job (fits, RMSDs, matrices) and the
/// line that says where workload `w` runs. `rotgpu::Rotator` routes the
/// job itself (weights and f64 on the CPU); here only the device is set
/// up: the CPU for `--device cpu` and for weighted fits under `auto` (no
/// GPU probe), `choice`'s device otherwise.
///
/// # Errors
/// Status 1 when `gpu` was asked for and no GPU is usable; status 2 for
/// `gpu` with mass weights.
pub fn batch(
    choice: rotgpu::DeviceChoice,
    weighted: bool,
    w: rotgpu::Workload,
) -> Result<(rotgpu::Rotator, String)> {
    let cpu = || (rotgpu::Rotator::cpu(), "cpu (batch path)".to_owned());
    match (choice, weighted) {
        (rotgpu::DeviceChoice::Cpu, _) | (rotgpu::DeviceChoice::Auto, true) => Ok(cpu()),
        (rotgpu::DeviceChoice::Gpu, true) => Err(Error::input(
            "--device gpu: weighted fits run on the CPU only; use --device cpu or --weights none",
        )),
        (c, false) => {
            let r = rotator(c).map_err(|e| {
                Error::io(format!(
                    "--device {}: {e}",
                    if c == rotgpu::DeviceChoice::Gpu {
                        "gpu"
                    } else {
                        "auto"
                    }
                ))
            })?;
            if r.device_for(w).is_none() {
                return Ok(cpu());
            }
            let on = r.describe_for(w);
            Ok((r, on))
        }
    }
}

/// A superposition job's failure as a status: bad data (a non-finite
/// coordinate, a degenerate fit, mismatched lengths, a job the device
/// cannot run) is 2, the device or memory 1; the message names `file`.
pub fn fit_error(file: &std::path::Path, e: &rotgpu::GpuError) -> Error {
    use rotgpu::GpuError as G;
    let text = format!("{}: {e}", file.display());
    match e {
        G::NonFinite { .. }
        | G::Superpose(_)
        | G::LengthMismatch { .. }
        | G::GpuUnsupported { .. }
        | G::NotRigid { .. } => Error::input(text),
        _ => Error::io(text),
    }
}

/// A bar on standard error for long work, with the rate (frames/s,
/// pairs/s) and the time left (indicatif hides it when standard error is
/// not a terminal).
pub fn progress_bar(len: u64, long: bool, what: &str) -> indicatif::ProgressBar {
    if !long {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(len);
    bar.set_style(
        indicatif::ProgressStyle::with_template(&format!(
            "{{bar:40}} {{pos}}/{{len}} {what} ({{per_sec}}) [{{elapsed_precise}}, {{eta}} left]"
        ))
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
}

/// The device for a file job in f64 and its description: `choice`'s
/// device when it computes f64 exactly, else the CPU (also f64).
///
/// # Errors
/// Status 1 when the device cannot be set up.
pub fn f64_files(choice: rotgpu::DeviceChoice) -> Result<(rotgpu::Rotator, String)> {
    let dev = |e: rotgpu::GpuError| Error::io(e.to_string());
    let rotator = rotgpu::Rotator::new(choice).map_err(dev)?;
    // Files are f64 data: a GPU without SHADER_F64 would round through
    // f32, so such a device leaves the job to the CPU path (also f64).
    if rotator.f64_is_exact() {
        let on = rotator.describe_for(rotgpu::Workload::Transform);
        let on = if on == "cpu" {
            format!("cpu in f64 ({})", rotator.describe())
        } else {
            format!("{on} in f64")
        };
        return Ok((rotator, on));
    }
    let why = format!(
        "{} lacks SHADER_F64; files are not rotated in f32",
        rotator.describe()
    );
    let cpu = rotgpu::Rotator::new(rotgpu::DeviceChoice::Cpu).map_err(dev)?;
    Ok((cpu, format!("cpu ({why}) in f64")))
}

/// A spinner with the current stage for large inputs (hidden for small
/// ones, and by indicatif when standard error is not a terminal).
pub fn spinner(atoms: usize) -> indicatif::ProgressBar {
    if atoms < 200_000 {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new_spinner();
    bar.set_style(
        indicatif::ProgressStyle::with_template("{spinner} [{elapsed_precise}] {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_spinner()),
    );
    bar.enable_steady_tick(std::time::Duration::from_millis(100));
    bar
}

/// A bar of atoms written, with the stage, for large assemblies.
pub fn atom_bar(atoms: usize) -> indicatif::ProgressBar {
    if atoms < 500_000 {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(atoms as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {msg} {wide_bar} {pos}/{len} atoms",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar.enable_steady_tick(std::time::Duration::from_millis(100));
    bar
}
