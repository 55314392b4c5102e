use super::*;

/// A face-on orthographic box of depth L gets L/Δ samples per covered
/// pixel; the count is checked against that closed form.
#[test]
fn useful_samples_face_on_ortho() {
    let cam = Camera {
        azimuth_deg: 0.0,
        elevation_deg: 0.0,
        ortho: true,
        // The view is 8 units high each side: 8 / bounding radius (4√3).
        ortho_half_height: 2.0 / 3f64.sqrt(),
        ..Camera::default()
    };
    let half = [4.0, 4.0, 4.0];
    let view = cam.view(half, 64, 64);
    let n = useful_samples(&view, half, 0.5);
    // The box covers the middle 32×32 pixels (8 of 16 units across the
    // view's height); each ray crosses 8 units of depth = 16 samples.
    let covered = 32.0 * 32.0;
    let want = covered * 16.0;
    let got = n as f64;
    assert!((got - want).abs() / want < 0.01, "got {got}, want {want}");
}
