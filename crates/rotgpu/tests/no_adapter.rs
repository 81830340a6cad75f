//! Device-selection errors are typed, never panics. This file is its own
//! process, so the environment it sets does not leak into other tests.

use rotgpu::{DeviceChoice, GpuContext, GpuError, Rotator, Workload};

#[test]
fn missing_adapter_gives_typed_errors_and_an_explicit_cpu_fallback() {
    // An adapter name that matches nothing.
    std::env::set_var("WGPU_ADAPTER_NAME", "no-such-adapter-xyz");
    match GpuContext::new() {
        Err(GpuError::AdapterNotFound { wanted, .. }) => assert_eq!(wanted, "no-such-adapter-xyz"),
        other => panic!("expected AdapterNotFound, got {other:?}"),
    }
    std::env::remove_var("WGPU_ADAPTER_NAME");
    // A backend this platform lacks: no adapter at all.
    std::env::set_var("WGPU_BACKEND", "dx12");
    let err = GpuContext::new().unwrap_err();
    assert!(matches!(err, GpuError::NoAdapter { .. }), "{err:?}");
    let msg = err.to_string();
    assert!(msg.contains("mesa-vulkan-drivers"), "{msg}");
    // The way out in each front's words (it once named only the Rust one).
    for way in ["--device cpu", "device=\"cpu\"", "DeviceChoice::Cpu"] {
        assert!(msg.contains(way), "{msg}");
    }
    // Gpu is an error; Auto falls back to the CPU and says why; Cpu is the CPU.
    assert!(Rotator::new(DeviceChoice::Gpu).is_err());
    let auto = Rotator::new(DeviceChoice::Auto).unwrap();
    assert!(auto.gpu().is_none());
    assert!(
        auto.describe().contains("no usable GPU"),
        "{}",
        auto.describe()
    );
    assert_eq!(auto.describe_for(Workload::RmsdMatrix), "cpu");
    let input = vec![[1.0f32, 2.0, 3.0]; 10];
    let mut out = vec![[0.0f32; 3]; 10];
    let q = rotcore::Quaternion::from_axis_angle_unchecked(
        rotcore::Vec3::Z,
        std::f64::consts::FRAC_PI_2,
    );
    auto.transform(&input, &rotcore::RigidTransform::from_rotation(q), &mut out)
        .unwrap();
    assert!((out[0][0] + 2.0).abs() < 1e-5 && (out[0][1] - 1.0).abs() < 1e-5);
    assert!(Rotator::new(DeviceChoice::Cpu).unwrap().gpu().is_none());
    std::env::remove_var("WGPU_BACKEND");
}
