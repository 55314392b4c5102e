//! Device loss on lavapipe: a frame is drawn, the device is destroyed with
//! `Device::destroy` (what a driver reset looks like to wgpu), the next
//! frame reports `RenderError::DeviceLost`, and the frame after that is
//! drawn on a new device from the CPU copy of the volume and matches the
//! first.

mod gpu_common;
use gpu_common::*;
use std::sync::Arc;
use volscope::render::{
    Camera, ContextOptions, GpuContext, RenderError, RenderSettings, Resilient, TargetFormat,
    UploadOptions,
};
use volscope::tf::preset;

fn open() -> GpuContext {
    // The shared test device must not be destroyed: this test opens its own.
    let _ = ctx();
    GpuContext::new(&ContextOptions {
        adapter: None,
        prefer_cpu: true,
    })
    .expect("a Vulkan adapter")
}

fn resilient(v: volscope::volume::Volume) -> Resilient {
    Resilient::new(
        open(),
        ContextOptions {
            adapter: None,
            prefer_cpu: true,
        },
        Arc::new(v),
        UploadOptions::default(),
        preset("grey").expect("grey preset"),
    )
    .expect("renderer")
}

#[test]
fn a_destroyed_device_is_reported_then_recreated_and_the_frame_matches() {
    let mut r = resilient(sphere(32));
    let cam = Camera::default();
    let s = RenderSettings::default();
    let first = r
        .frame(&cam, &s, 64, 48, TargetFormat::Rgba32f)
        .expect("first frame");
    assert!(mean_alpha(&first) > 0.01, "the first frame shows something");

    r.context().device.destroy();
    match r.frame(&cam, &s, 64, 48, TargetFormat::Rgba32f) {
        Err(RenderError::DeviceLost(why)) => {
            let msg = RenderError::DeviceLost(why.clone()).to_string();
            assert!(msg.contains("GPU device was lost"), "{msg}");
            assert!(why.contains("destroyed"), "{why}");
        }
        Ok(_) => panic!("a frame on a destroyed device was reported as drawn"),
        Err(e) => panic!("expected DeviceLost, got: {e}"),
    }

    let again = r
        .frame(&cam, &s, 64, 48, TargetFormat::Rgba32f)
        .expect("frame on the recreated device");
    assert_eq!(r.recoveries(), 1);
    assert!(
        r.context().lost_reason().is_none(),
        "the new device is alive"
    );
    let (d, i) = max_diff(&again, &first);
    assert!(d <= 1e-5, "recreated frame differs by {d} at pixel {i}");
}

#[test]
fn a_loss_seen_before_the_frame_starts_is_reported_and_recovered() {
    let mut r = resilient(sphere(16));
    let cam = Camera::default();
    let s = RenderSettings::default();
    let first = r.frame(&cam, &s, 32, 32, TargetFormat::Rgba32f).unwrap();
    r.context().mark_lost("simulated reset");
    let e = r
        .frame(&cam, &s, 32, 32, TargetFormat::Rgba32f)
        .unwrap_err();
    assert!(
        matches!(e, RenderError::DeviceLost(ref w) if w == "simulated reset"),
        "{e}"
    );
    let again = r.frame(&cam, &s, 32, 32, TargetFormat::Rgba32f).unwrap();
    assert_eq!(max_diff(&again, &first).0, 0.0);
    assert_eq!(r.volume().dims().to_array(), [16, 16, 16]);
}

#[test]
fn a_volume_over_a_forced_3d_limit_is_chunked_or_downsampled_with_a_note_and_kept_whole() {
    let over = |n: u32| {
        let mut c = open();
        c.limits.max_texture_dimension_3d = 16;
        Resilient::new(
            c,
            ContextOptions::default(),
            Arc::new(sphere(n)),
            UploadOptions::default(),
            preset("grey").unwrap(),
        )
        .unwrap()
    };
    // 40³ at a limit of 16: 3³ chunks, within lavapipe's sampled-texture
    // limit, at full resolution.
    let r = over(40);
    assert!(
        r.notes()
            .iter()
            .any(|n| n.contains("limit of 16") && n.contains("bricked into 27 chunks")),
        "{:?}",
        r.notes()
    );
    assert_eq!(
        r.volume().dims().to_array(),
        [40, 40, 40],
        "the CPU copy is the original"
    );
    // 96³ would need 7³ chunks, more than the device can bind: downsampled.
    let r = over(96);
    assert!(
        r.notes()
            .iter()
            .any(|n| n.contains("limit of 16") && n.contains("6.00x")),
        "{:?}",
        r.notes()
    );
    assert_eq!(r.volume().dims().to_array(), [96, 96, 96]);
}
