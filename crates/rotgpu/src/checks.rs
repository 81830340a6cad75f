//! Argument checks and fallible allocation shared by the CPU and GPU paths
//! (so neither imports the other's data path).

use crate::GpuError;
use rotcore::RigidTransform;

/// Every transform is rigid: its quaternion unit to 1e-9 (what rotcore's
/// f64 constructors guarantee; one from an `_unchecked` constructor with a
/// non-unit axis would scale every point) and every component finite.
pub(crate) fn check_rigid(transforms: &[RigidTransform<f64>]) -> Result<(), GpuError> {
    for (index, t) in transforms.iter().enumerate() {
        let n2 = t.rotation.dot(&t.rotation);
        // Written so that NaN fails.
        let unit = (n2 - 1.0).abs() <= 1e-9;
        if !unit || !t.translation.is_finite() {
            return Err(GpuError::NotRigid {
                index,
                norm: n2.sqrt(),
                translation: t.translation.to_array(),
            });
        }
    }
    Ok(())
}

/// Bytes of one packed xyz f32 point.
pub(crate) const POINT_BYTES: u64 = 12;

/// Length of an ensemble output, checked against overflow of the index
/// space before anything is allocated.
pub(crate) fn ensemble_len(points: usize, transforms: usize) -> Result<usize, GpuError> {
    let limit = isize::MAX as u64 / POINT_BYTES;
    points
        .checked_mul(transforms)
        .filter(|t| (*t as u64) <= limit)
        .ok_or(GpuError::TooLarge {
            what: "ensemble output points",
            requested: (points as u64).saturating_mul(transforms as u64),
            limit,
        })
}

/// Allocates a zeroed result of `len` f32 points, reporting failure
/// instead of aborting.
///
/// # Errors
/// [`GpuError::OutOfHostMemory`].
///
/// # Examples
///
/// ```
/// use rotgpu::{try_alloc_points, GpuError};
/// assert_eq!(try_alloc_points(1000)?.len(), 1000);
/// // A size that cannot be allocated is an error, not an abort.
/// // More bytes than the address space holds: reported, never wrapped.
/// assert!(matches!(try_alloc_points(usize::MAX / 8), Err(GpuError::TooLarge { .. })));
/// assert!(try_alloc_points(isize::MAX as usize / 16).is_err());
/// # Ok::<(), GpuError>(())
/// ```
pub fn try_alloc_points(len: usize) -> Result<Vec<[f32; 3]>, GpuError> {
    try_alloc("result points (bytes)", &[len], [0.0; 3])
}

/// The product of `factors` copies of `fill`, the size checked
/// ([`checked_bytes`]) and the memory reserved before anything is
/// written: a result too large for the host is [`GpuError::TooLarge`] or
/// [`GpuError::OutOfHostMemory`], never an abort of the process. The one
/// way the crate allocates a result sized by its caller.
pub(crate) fn try_alloc<T: Clone>(
    what: &'static str,
    factors: &[usize],
    fill: T,
) -> Result<Vec<T>, GpuError> {
    let size = core::mem::size_of::<T>().max(1);
    let bytes = checked_bytes(what, factors, size as u64)?;
    // Below isize::MAX bytes (checked): the count fits a usize.
    let len = usize::try_from(bytes / size as u64).unwrap_or(usize::MAX);
    let mut v = Vec::new();
    v.try_reserve_exact(len)
        .map_err(|_| GpuError::OutOfHostMemory { bytes })?;
    v.resize(len, fill);
    Ok(v)
}

/// The product of `factors` times `unit` bytes, checked: every size
/// computation of the crate goes through it, so an overflow is a
/// [`GpuError::TooLarge`] (the saturated request against the limit
/// `isize::MAX`, the most one allocation or buffer may hold), never a
/// panic or a wrapped count.
pub(crate) fn checked_bytes(
    what: &'static str,
    factors: &[usize],
    unit: u64,
) -> Result<u64, GpuError> {
    let limit = isize::MAX as u64;
    let mut total = unit;
    let mut saturated = unit;
    let mut ok = true;
    for f in factors {
        saturated = saturated.saturating_mul(*f as u64);
        match total.checked_mul(*f as u64) {
            Some(t) if ok => total = t,
            _ => ok = false,
        }
    }
    if ok && total <= limit {
        Ok(total)
    } else {
        Err(GpuError::TooLarge {
            what,
            requested: saturated,
            limit,
        })
    }
}

pub(crate) fn check_len(what: &'static str, expected: usize, got: usize) -> Result<(), GpuError> {
    if expected == got {
        Ok(())
    } else {
        Err(GpuError::LengthMismatch {
            what,
            expected,
            got,
        })
    }
}

pub(crate) fn check_groups(groups: &[u32], k: usize) -> Result<(), GpuError> {
    match groups.iter().position(|g| *g as usize >= k) {
        None => Ok(()),
        Some(point) => Err(GpuError::GroupOutOfRange {
            point,
            index: groups[point],
            groups: k,
        }),
    }
}

/// The number of whole frames of `atoms` atoms in `points` points.
pub(crate) fn frame_count(points: usize, atoms: usize) -> Result<usize, GpuError> {
    if atoms == 0 || !points.is_multiple_of(atoms) {
        return Err(GpuError::LengthMismatch {
            what: "frames (points a whole multiple of the atoms per frame)",
            expected: points.next_multiple_of(atoms.max(1)),
            got: points,
        });
    }
    Ok(points / atoms)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ensemble_size_is_checked_before_allocation() {
        assert_eq!(ensemble_len(10, 3).unwrap(), 30);
        assert!(matches!(
            ensemble_len(usize::MAX / 2, 3),
            Err(GpuError::TooLarge { .. })
        ));
        assert!(matches!(
            ensemble_len(1 << 40, 1 << 30),
            Err(GpuError::TooLarge { .. })
        ));
    }

    #[test]
    fn size_computations_report_overflow() {
        assert_eq!(checked_bytes("x", &[3, 4], 12).unwrap(), 144);
        for factors in [&[usize::MAX, 2][..], &[usize::MAX / 8], &[1 << 40, 1 << 30]] {
            assert!(matches!(
                checked_bytes("x", factors, 12),
                Err(GpuError::TooLarge { requested, .. }) if requested > isize::MAX as u64
            ));
        }
        // Overflows, debug and release alike: a typed error, no panic.
        assert!(matches!(
            try_alloc_points(usize::MAX / 8),
            Err(GpuError::TooLarge { .. })
        ));
    }

    #[test]
    fn frames_must_be_whole() {
        assert_eq!(frame_count(12, 4).unwrap(), 3);
        assert!(frame_count(13, 4).is_err());
        assert!(frame_count(12, 0).is_err());
    }
}
