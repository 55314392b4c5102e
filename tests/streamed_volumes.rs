//! Volumes past the GPU budget, streamed through a brick pool on lavapipe:
//! the 300×80×70 field (1.6 MiB) under a 1 MiB budget in bricks of 16³.
//! Where the view needs less than the pool holds, the image converges to
//! the one-texture render within 1/255 when the view is still; the pool
//! never holds more than the budget; the first frame is coarse and the
//! following ones refine it. Numbers are printed (`--nocapture`).

mod gpu_common;
use gpu_common::{ctx, renderer};
use std::sync::Mutex;
use volscope::render::paging::{StreamConfig, StreamStatus};
use volscope::render::renderer::Scene;
use volscope::render::{
    read_target, Camera, Classify, Filter, RenderMode, RenderPath, RenderSettings, Target,
    TargetFormat, TfTextures, VolumeTexture,
};
use volscope::tf::TransferFunction;

const W: u32 = 128;
const BUDGET: u64 = 1 << 20;
const BRICK: u32 = 16;

/// One streamed draw at a time: a second view's uploads between this one's
/// page-table update and its dispatch would change the bricks under it.
static ONE_VIEW: Mutex<()> = Mutex::new(());

fn upload(stream: StreamConfig, mips: bool) -> VolumeTexture {
    upload_at(2048, stream, mips)
}

fn upload_at(limit: u32, stream: StreamConfig, mips: bool) -> VolumeTexture {
    gpu_common::upload_wave(limit, stream, mips)
}

fn one() -> &'static VolumeTexture {
    static T: std::sync::OnceLock<VolumeTexture> = std::sync::OnceLock::new();
    T.get_or_init(|| upload(StreamConfig::UNLIMITED, false))
}

fn streamed() -> VolumeTexture {
    upload(
        StreamConfig {
            budget: BUDGET,
            brick: BRICK,
            force: false,
        },
        false,
    )
}

fn tf() -> TransferFunction {
    TransferFunction::from_json(
        r#"{"domain":[0,1],"colour":[{"x":0,"rgb":[0.1,0.3,1]},{"x":1,"rgb":[1,0.8,0.2]}],
            "opacity":[{"x":0.3,"tau":0},{"x":0.7,"tau":0.08},{"x":1,"tau":0.3}]}"#,
    )
    .unwrap()
}

fn draw(
    vt: &VolumeTexture,
    s: &RenderSettings,
    cam: &Camera,
) -> (Vec<[f32; 4]>, Option<StreamStatus>) {
    draw_by(renderer(), vt, s, cam)
}

fn draw_by(
    r: &volscope::render::VolumeRenderer,
    vt: &VolumeTexture,
    s: &RenderSettings,
    cam: &Camera,
) -> (Vec<[f32; 4]>, Option<StreamStatus>) {
    let c = ctx();
    let mut tables = TfTextures::new(c, &tf()).unwrap();
    let target = Target::new(c, W, W, TargetFormat::Rgba32f).unwrap();
    let info = r
        .render(
            c,
            Scene {
                volume: vt,
                camera: cam,
                settings: s,
            },
            &mut tables,
            &target,
            None,
        )
        .unwrap();
    (read_target(c, &target).unwrap(), info.stream)
}

/// Draw until nothing is pending; every frame's image and status.
fn converge(
    vt: &VolumeTexture,
    s: &RenderSettings,
    cam: &Camera,
) -> Vec<(Vec<[f32; 4]>, StreamStatus)> {
    let mut out = Vec::new();
    loop {
        let (img, st) = draw(vt, s, cam);
        let st = st.expect("a streamed volume reports its state");
        let done = st.complete();
        out.push((img, st));
        if done {
            return out;
        }
        assert!(out.len() < 200, "streaming never completed: {st:?}");
    }
}

/// Largest channel difference and the mean one.
fn compare(a: &[[f32; 4]], b: &[[f32; 4]]) -> (f64, f64) {
    let mut worst = 0.0f64;
    let mut sum = 0.0;
    for (x, y) in a.iter().zip(b) {
        let d = (0..4)
            .map(|c| (x[c] as f64 - y[c] as f64).abs())
            .fold(0.0, f64::max);
        worst = worst.max(d);
        sum += d;
    }
    (worst, sum / a.len().max(1) as f64)
}

fn settings(mode: RenderMode, filter: Filter, classify: Classify) -> RenderSettings {
    let mut s = RenderSettings {
        path: RenderPath::Compute,
        filter,
        mode,
        classify,
        // The left quarter: 75 of 300 texels, what the pool can hold.
        clip: Some([[0.0; 3], [0.25, 1.0, 1.0]]),
        ..RenderSettings::default()
    };
    s.params.iso = 0.55;
    s
}

#[test]
fn a_budget_smaller_than_the_volume_streams_and_says_so() {
    let vt = streamed();
    let p = vt.paged.as_ref().expect("streamed under a 1 MiB budget");
    assert!(vt.chunks.is_none());
    let note = vt.notes.join("; ");
    eprintln!("{note}");
    assert!(note.contains("over the GPU budget"), "{note}");
    assert!(note.contains("bricks of 16^3"), "{note}");
    assert!(p.pool_bytes() <= BUDGET, "pool {} bytes", p.pool_bytes());
    // The copy for the single-texture passes takes at most an eighth.
    let copy = vt.texture.size();
    let copy_bytes = copy.width as u64 * copy.height as u64 * copy.depth_or_array_layers as u64;
    assert!(copy_bytes <= BUDGET / 8, "{copy:?}");
    assert_eq!(vt.dims.to_array(), [300, 80, 70], "marched at full size");
}

/// Every mode and filter inside the clip box: the converged image is the
/// one-texture image within 1/255. The iso-surface gets the same allowance
/// as for chunks (tests/chunked_volumes.rs): the first hit moves with the
/// sampler's 8-bit sub-texel position, which the pool's coordinates round
/// differently, so it may change as many pixels as a 0.001° turn does.
#[test]
fn streamed_renders_converge_to_the_single_texture_for_every_mode_and_filter() {
    let _one_view = ONE_VIEW.lock().unwrap_or_else(|p| p.into_inner());
    let vt = streamed();
    let cam = Camera {
        azimuth_deg: 50.0,
        elevation_deg: 25.0,
        ..Camera::default()
    };
    for filter in [Filter::Nearest, Filter::Trilinear] {
        for mode in [
            RenderMode::Composite,
            RenderMode::Shaded,
            RenderMode::Mip,
            RenderMode::Minip,
            RenderMode::Average,
            RenderMode::Iso,
        ] {
            for classify in [Classify::Post, Classify::Preint] {
                if classify == Classify::Preint
                    && !matches!(mode, RenderMode::Composite | RenderMode::Shaded)
                {
                    continue;
                }
                let s = settings(mode, filter, classify);
                let (a, _) = draw(one(), &s, &cam);
                let frames = converge(&vt, &s, &cam);
                let (b, st) = frames.last().unwrap();
                let (worst, mean) = compare(&a, b);
                let lit = a.iter().filter(|p| p[3] > 0.0).count();
                eprintln!(
                    "{mode:?} {filter:?} {classify:?}: {} frame(s), {} of {} bricks, max {:.2}/255 mean {:.4}/255",
                    frames.len(),
                    st.resident,
                    st.capacity,
                    worst * 255.0,
                    mean * 255.0
                );
                assert!(lit > 500, "nothing drawn: {mode:?}");
                assert_eq!(st.coarser_than_wanted, 0, "{st:?}");
                assert!(st.resident <= st.capacity);
                if mode == RenderMode::Iso {
                    let nudged = Camera {
                        azimuth_deg: cam.azimuth_deg + 0.001,
                        ..cam
                    };
                    let (n, _) = draw(one(), &s, &nudged);
                    let over = |x: &[[f32; 4]], y: &[[f32; 4]]| {
                        x.iter()
                            .zip(y)
                            .filter(|(p, q)| (0..4).any(|c| (p[c] - q[c]).abs() > 1.0 / 255.0))
                            .count()
                    };
                    let (moved, jitter) = (over(&a, b), over(&a, &n));
                    eprintln!("  iso: {moved} pixels differ; a 0.001 degree turn changes {jitter}");
                    assert!(
                        moved <= jitter + lit / 200,
                        "{filter:?}: {moved} vs {jitter}"
                    );
                } else {
                    assert!(
                        worst <= 1.0 / 255.0,
                        "{mode:?} {filter:?} {classify:?}: {:.3}/255",
                        worst * 255.0
                    );
                }
            }
        }
    }
}

/// Uploading a few bricks a frame (as the viewer does): the first frame
/// already shows the whole clipped volume from the coarse level, each
/// following frame is closer to the full-resolution image, and the last
/// equals it.
#[test]
fn the_image_refines_from_coarse_to_full_resolution() {
    let _one_view = ONE_VIEW.lock().unwrap_or_else(|p| p.into_inner());
    let vt = streamed();
    vt.paged.as_ref().unwrap().set_max_loads(12);
    let s = settings(RenderMode::Composite, Filter::Trilinear, Classify::Post);
    let cam = Camera::default();
    let (a, _) = draw(one(), &s, &cam);
    let frames = converge(&vt, &s, &cam);
    let errors: Vec<f64> = frames.iter().map(|(img, _)| compare(&a, img).1).collect();
    eprintln!(
        "mean error per frame (1/255): {:?}",
        errors
            .iter()
            .map(|e| (e * 255.0 * 1000.0).round() / 1000.0)
            .collect::<Vec<_>>()
    );
    assert!(frames.len() >= 4, "{} frames", frames.len());
    let first_lit = frames[0].0.iter().filter(|p| p[3] > 0.0).count();
    let lit = a.iter().filter(|p| p[3] > 0.0).count();
    assert!(
        first_lit * 10 >= lit * 9,
        "the first frame shows {first_lit} of {lit} pixels"
    );
    assert!(errors[0] * 255.0 > 0.1, "the coarse frame is not coarse");
    // Each frame at least as close as the one before (within float noise).
    for w in errors.windows(2) {
        assert!(w[1] <= w[0] + 1e-5, "{errors:?}");
    }
    assert!(*errors.last().unwrap() <= 1e-4, "{errors:?}");
    assert!(compare(&a, &frames.last().unwrap().0).0 <= 1.0 / 255.0);
}

/// A camera inside the volume, moved and turned to eleven views whose bricks
/// together are more than the pool holds: the pool never passes the
/// budget, bricks are evicted, and every still view converges.
#[test]
fn an_orbit_inside_the_volume_stays_within_the_budget_and_converges_at_each_view() {
    let _one_view = ONE_VIEW.lock().unwrap_or_else(|p| p.into_inner());
    let vt = streamed();
    let p = vt.paged.as_ref().unwrap();
    p.set_max_loads(40);
    let mut s = settings(RenderMode::Composite, Filter::Trilinear, Classify::Post);
    s.clip = None;
    let mut loaded = 0;
    let mut views: Vec<(f64, f64)> = [-120.0, -60.0, 0.0, 60.0, 120.0]
        .into_iter()
        .flat_map(|x| [(x, 0.0), (x, 180.0)])
        .collect();
    views.push((-120.0, 0.0));
    for (i, (x, az)) in views.into_iter().enumerate() {
        let cam = Camera {
            azimuth_deg: az,
            elevation_deg: 0.0,
            distance: 0.15,
            target: [x, 0.0, 0.0],
            ..Camera::default()
        };
        let (a, _) = draw(one(), &s, &cam);
        let frames = converge(&vt, &s, &cam);
        let (b, st) = frames.last().unwrap();
        loaded += frames.iter().map(|f| f.1.uploaded).sum::<usize>();
        let (worst, _) = compare(&a, b);
        eprintln!(
            "view {i}: {} frame(s), {} resident of {}, {} uploaded so far, max {:.2}/255",
            frames.len(),
            st.resident,
            st.capacity,
            loaded,
            worst * 255.0
        );
        assert!(frames.iter().all(|f| f.1.resident <= f.1.capacity));
        assert_eq!(st.coarser_than_wanted, 0, "view {i}: {st:?}");
        assert!(worst <= 1.0 / 255.0, "view {i}: {:.3}/255", worst * 255.0);
    }
    assert!(p.pool_bytes() <= BUDGET);
    // More was loaded than the pool holds: bricks were evicted and reloaded.
    assert!(loaded > p.layout.capacity(), "{loaded} loads");
}

/// The whole volume in view wants more than the pool holds: the frame
/// completes with the far bricks coarser, and says so.
#[test]
fn a_view_wanting_more_than_the_budget_holds_is_drawn_coarser_and_says_so() {
    let _one_view = ONE_VIEW.lock().unwrap_or_else(|p| p.into_inner());
    let vt = streamed();
    let mut s = settings(RenderMode::Composite, Filter::Trilinear, Classify::Post);
    s.clip = None;
    let cam = Camera::default();
    let (a, _) = draw(one(), &s, &cam);
    let frames = converge(&vt, &s, &cam);
    let (b, st) = frames.last().unwrap();
    let (worst, mean) = compare(&a, b);
    eprintln!(
        "{}; max {:.2}/255 mean {:.3}/255",
        st.describe(),
        worst * 255.0,
        mean * 255.0
    );
    assert!(st.coarser_than_wanted > 0);
    assert!(st.describe().contains("coarser than wanted"));
    assert!(st.resident <= st.capacity);
    // Coarser, not wrong: a blurred version of the same picture.
    assert!(mean * 255.0 < 8.0, "mean {:.2}/255", mean * 255.0);
}

/// Past the 3D texture limit (256 here) a volume the budget holds goes to
/// a pool that holds all of it, rather than to chunks (faster on the GPU:
/// README, "Volumes past the GPU's limits"): every brick resident, the
/// image the one-texture image within 1/255, from outside and inside.
#[test]
fn past_the_3d_limit_a_volume_within_the_budget_is_bricked_into_a_pool_at_full_resolution() {
    let _one_view = ONE_VIEW.lock().unwrap_or_else(|p| p.into_inner());
    let vt = upload_at(
        256,
        StreamConfig {
            budget: 64 << 20,
            brick: BRICK,
            force: false,
        },
        false,
    );
    let note = vt.notes.join("; ");
    eprintln!("{note}");
    assert!(vt.chunks.is_none(), "{note}");
    let pv = vt.paged.as_ref().expect("a pool past the limit");
    assert!(pv.layout.holds_all());
    assert!(
        note.contains("over this GPU's 3D texture limit of 256"),
        "{note}"
    );
    assert!(
        note.contains("bricked into") && note.contains("all resident"),
        "{note}"
    );
    assert!(pv.layout.pool_texels().iter().all(|&t| t <= 256));
    let cams = [
        Camera::default(),
        Camera {
            distance: 0.3,
            azimuth_deg: 10.0,
            ..Camera::default()
        },
    ];
    for filter in [Filter::Nearest, Filter::Trilinear] {
        for (mode, classify) in [
            (RenderMode::Composite, Classify::Post),
            (RenderMode::Composite, Classify::Preint),
            (RenderMode::Mip, Classify::Post),
        ] {
            for (ci, cam) in cams.iter().enumerate() {
                let mut s = settings(mode, filter, classify);
                s.clip = None;
                let (a, _) = draw(one(), &s, cam);
                let frames = converge(&vt, &s, cam);
                let (b, st) = frames.last().unwrap();
                let (worst, _) = compare(&a, b);
                eprintln!(
                    "{mode:?} {filter:?} {classify:?} camera {ci}: {} frame(s), {} of {} bricks, max {:.2}/255",
                    frames.len(),
                    st.resident,
                    st.capacity,
                    worst * 255.0
                );
                assert_eq!(frames.len(), 1, "everything loads with the first frame");
                assert_eq!(st.coarser_than_wanted, 0);
                let over = a
                    .iter()
                    .zip(b)
                    .filter(|(p, q)| (0..4).any(|k| (p[k] - q[k]).abs() > 1.0 / 255.0))
                    .count();
                eprintln!("  {over} pixels over 1/255");
                if filter == Filter::Nearest {
                    // A nearest sample whose coordinate lands on a texel face
                    // (x + ½ an integer) may pick either texel; the pool's
                    // coordinates round such ties differently from the one
                    // texture's, in a handful of pixels.
                    assert!(
                        over <= a.len() / 1000,
                        "{mode:?} {classify:?} camera {ci}: {over}"
                    );
                } else {
                    assert!(
                        worst <= 1.0 / 255.0,
                        "{mode:?} {filter:?} camera {ci}: {:.3}/255",
                        worst * 255.0
                    );
                }
            }
        }
    }
    // Quadrilinear filtering: the pool keeps every level down to 1³, as the
    // one texture's mip chain, and the shader blends two of them (as for
    // chunks, within 1/255 of the sampler's own blend). The far camera
    // minifies, so the coarse levels are read.
    let stream = StreamConfig {
        budget: 64 << 20,
        brick: BRICK,
        force: false,
    };
    let (vm, one_m) = (
        upload_at(256, stream, true),
        upload(StreamConfig::UNLIMITED, true),
    );
    let levels = vm.paged.as_ref().unwrap().layout.level_count();
    assert!(levels >= 6, "{levels} levels kept");
    let far = Camera {
        distance: 4.0,
        ..Camera::default()
    };
    for (ci, cam) in cams.iter().chain([&far]).enumerate() {
        let mut s = settings(RenderMode::Composite, Filter::Quadrilinear, Classify::Post);
        s.clip = None;
        let (a, _) = draw(&one_m, &s, cam);
        let frames = converge(&vm, &s, cam);
        let (worst, _) = compare(&a, &frames.last().unwrap().0);
        eprintln!(
            "Quadrilinear camera {ci}: {} level(s), max {:.2}/255",
            levels,
            worst * 255.0
        );
        assert!(
            worst <= 1.0 / 255.0,
            "camera {ci}: {:.3}/255",
            worst * 255.0
        );
    }
}

/// The pool encodes level-0 bricks from the volume it shares
/// (`VolumeTexture::from_prepared_shared`) instead of keeping an encoded
/// copy of level 0: the prepared level 0 is empty, and the converged
/// image is the copy's, texel for texel. Three times: u8 samples whose
/// bytes are the texels' (copied), three channels padded to four
/// (encoded), and u8 samples mapped from a raw file.
#[test]
fn bricks_encoded_from_the_shared_volume_draw_what_the_copy_draws() {
    use std::sync::Arc;
    use volscope::render::upload::{max_chunks, world_half_extent};
    use volscope::render::{PreparedVolume, UploadOptions};
    use volscope::volume::{Samples, Volume};
    let _one_view = ONE_VIEW.lock().unwrap_or_else(|p| p.into_inner());
    let c = ctx();
    let wave = gpu_common::wave_field();
    let Samples::U8(w) = &wave.levels[0] else {
        panic!("the wave field is u8")
    };
    let rgb: Vec<u8> = w.iter().flat_map(|&x| [x, x / 2, 255 - x]).collect();
    let mut three = Volume::new(wave.dims(), 3, Samples::U8(rgb.into())).unwrap();
    three.normalized = true;
    let features = c.device.features();
    let filterable = |f: wgpu::TextureFormat| {
        f.guaranteed_format_features(features)
            .flags
            .contains(wgpu::TextureFormatFeatureFlags::FILTERABLE)
    };
    let opts = UploadOptions::default();
    let cam = Camera {
        azimuth_deg: 50.0,
        elevation_deg: 25.0,
        ..Camera::default()
    };
    let s = settings(RenderMode::Composite, Filter::Trilinear, Classify::Post);
    let mut one = Volume::new(wave.dims(), 1, Samples::U8(w.clone())).unwrap();
    one.normalized = true;
    // The same samples as a raw file whose level 0 is mapped, not read:
    // bricks then stream from the page cache.
    let dir = tempfile::tempdir().unwrap();
    let d = wave.dims();
    let raw = dir
        .path()
        .join(format!("wave_{}x{}x{}_uint8.raw", d.w, d.h, d.d));
    std::fs::write(&raw, w.as_slice()).unwrap();
    let lo = volscope::formats::LoadOptions {
        map_min: 0,
        ..Default::default()
    };
    let mapped = volscope::formats::load(&raw, &lo).unwrap();
    assert!(mapped.data().is_mapped());
    assert_eq!(mapped.data(), one.data());
    // Each under a budget of about two thirds of its texels.
    let cases = [
        (one, true, BUDGET),
        (three, false, 4 * BUDGET),
        (mapped, true, BUDGET),
    ];
    for (v, identity, budget) in cases {
        let v = Arc::new(v);
        let stream = StreamConfig {
            budget,
            brick: BRICK,
            force: false,
        };
        let args = (c.caps, 2048, max_chunks(&c.limits), stream);
        let copy =
            PreparedVolume::new_chunked(&v, args.0, args.1, args.2, args.3, &filterable, opts)
                .unwrap();
        let shared = PreparedVolume::new_chunked_sharing(
            &v,
            args.0,
            args.1,
            args.2,
            args.3,
            &filterable,
            opts,
        )
        .unwrap();
        let full = shared.full.as_ref().expect("streamed");
        assert!(full.level0_in_source && full.levels[0].is_empty());
        assert!(!copy.full.as_ref().unwrap().levels[0].is_empty());
        assert_eq!(shared.texels.unwrap().is_identity(), identity);
        let half = world_half_extent(&v);
        let a = VolumeTexture::from_prepared(c, &copy, half).unwrap();
        let b = VolumeTexture::from_prepared_shared(c, &shared, half, &v).unwrap();
        assert!(b.paged.is_some());
        let fa = converge(&a, &s, &cam);
        let fb = converge(&b, &s, &cam);
        let (worst, _) = compare(&fa.last().unwrap().0, &fb.last().unwrap().0);
        let lit = fb.last().unwrap().0.iter().filter(|p| p[3] > 0.0).count();
        eprintln!(
            "{} channel(s): {} and {} frames, max difference {worst:.2e}, {lit} pixels drawn",
            v.channels,
            fa.len(),
            fb.len()
        );
        assert!(lit > 500);
        assert!(worst <= 1e-6, "{worst}");
        // Bricks from the volume and from the copy: the same per-brick
        // ranges for empty-space skipping.
        let occupied = |t: &VolumeTexture| {
            t.bricks
                .as_ref()
                .map(|g| g.occupancy(&tf(), s.channel, &s.mix, 1).to_vec())
        };
        assert!(occupied(&a).is_some());
        assert_eq!(occupied(&a), occupied(&b));
    }
}

#[test]
fn every_table_read_draws_the_same_streamed_image() {
    // The paged march takes the table read of the one-texture march (the
    // override TABLE_IN_BUFFER of every compute pipeline). Once every
    // brick the view wants is resident, the table in a storage buffer
    // draws the texture read's image: the same f16 bits.
    use volscope::render::renderer::TableRead;
    let _one = ONE_VIEW.lock().unwrap_or_else(|p| p.into_inner());
    let vt = streamed();
    let s = settings(RenderMode::Composite, Filter::Trilinear, Classify::Post);
    let cam = Camera::default();
    let frames = converge(&vt, &s, &cam);
    let want = &frames.last().unwrap().0;
    assert!(want.iter().any(|p| p[3] > 0.05), "the volume is drawn");
    let r = volscope::render::VolumeRenderer::with_table(ctx(), [8, 8], TableRead::Buffer).unwrap();
    let (got, st) = draw_by(&r, &vt, &s, &cam);
    assert!(st.is_some_and(|st| st.complete()), "{st:?}");
    let (worst, _) = compare(&got, want);
    eprintln!("streamed, table buffer: max {worst:.2e}");
    assert!(worst <= 1e-6, "max {worst}");
}
