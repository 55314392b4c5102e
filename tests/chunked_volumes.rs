//! Volumes past the 3D texture limit, at full resolution, on lavapipe: a
//! 300×80×70 volume cut into chunks at a limit of 64 renders as the same
//! volume in one texture does, for every render mode, filter and
//! classification, with the camera outside and inside; the chunk faces are
//! seamless. Numbers are printed (`--nocapture`).

mod gpu_common;
use gpu_common::{ctx, renderer};
use volscope::render::paging::StreamConfig;
use volscope::render::renderer::Scene;
use volscope::render::upload::max_chunks;
use volscope::render::{
    read_target, Camera, Classify, Filter, RenderMode, RenderPath, RenderSettings, Target,
    TargetFormat, TfTextures, VolumeRenderer, VolumeTexture,
};
use volscope::tf::TransferFunction;
use volscope::volume::Dims;

const W: u32 = 128;
const LIMIT: u32 = 64;

fn upload(limit: u32, mips: bool) -> VolumeTexture {
    gpu_common::upload_wave(limit, StreamConfig::UNLIMITED, mips)
}

fn textures(mips: bool) -> &'static (VolumeTexture, VolumeTexture) {
    static T: std::sync::OnceLock<(VolumeTexture, VolumeTexture)> = std::sync::OnceLock::new();
    static M: std::sync::OnceLock<(VolumeTexture, VolumeTexture)> = std::sync::OnceLock::new();
    let cell = if mips { &M } else { &T };
    cell.get_or_init(|| (upload(2048, mips), upload(LIMIT, mips)))
}

fn draw(vt: &VolumeTexture, s: &RenderSettings, cam: &Camera) -> (Vec<[f32; 4]>, Option<String>) {
    draw_with(renderer(), vt, s, cam)
}

fn draw_with(
    r: &VolumeRenderer,
    vt: &VolumeTexture,
    s: &RenderSettings,
    cam: &Camera,
) -> (Vec<[f32; 4]>, Option<String>) {
    let c = ctx();
    let tf = TransferFunction::from_json(
        r#"{"domain":[0,1],"colour":[{"x":0,"rgb":[0.1,0.3,1]},{"x":1,"rgb":[1,0.8,0.2]}],
            "opacity":[{"x":0.3,"tau":0},{"x":0.7,"tau":0.08},{"x":1,"tau":0.3}]}"#,
    )
    .unwrap();
    let mut tables = TfTextures::new(c, &tf).unwrap();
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
    (read_target(c, &target).unwrap(), info.note)
}

/// Largest channel difference, and how many pixels differ by over 1/255.
fn compare(a: &[[f32; 4]], b: &[[f32; 4]]) -> (f64, usize) {
    let mut worst = 0.0f64;
    let mut over = 0;
    for (x, y) in a.iter().zip(b) {
        let d = (0..4)
            .map(|c| (x[c] as f64 - y[c] as f64).abs())
            .fold(0.0, f64::max);
        worst = worst.max(d);
        if d > 1.0 / 255.0 {
            over += 1;
        }
    }
    (worst, over)
}

#[test]
fn the_volume_is_chunked_at_full_resolution() {
    let l = &ctx().limits;
    eprintln!(
        "device: 3D limit {}, sampled textures per stage {} (chunks at most {})",
        l.max_texture_dimension_3d,
        l.max_sampled_textures_per_shader_stage,
        max_chunks(l)
    );
    let (one, chunked) = textures(false);
    assert!(one.chunks.is_none());
    let ch = chunked.chunks.as_ref().expect("chunks at a limit of 64");
    assert_eq!(ch.layout.levels[0].grid, [5, 2, 2]);
    assert_eq!(chunked.dims, Dims::new(300, 80, 70), "marched at full size");
    let note = chunked.notes.join("; ");
    assert!(note.contains("bricked into 20 chunks"), "{note}");
    assert!(!note.contains("downsampled on the CPU"), "{note}");
    // Every texel is on the GPU once, plus the aprons.
    let texels = 300u64 * 80 * 70;
    assert!(
        ch.bytes >= texels && ch.bytes < texels * 11 / 10,
        "{}",
        ch.bytes
    );
}

/// Every mode, filter and classification: within 1/255 of the one-texture
/// render everywhere. The iso-surface is the exception allowed a few
/// pixels: its first hit, silhouette and highlight move with the sampler's
/// 8-bit sub-texel position, which the chunk's coordinates round
/// differently, and with quadrilinear filtering the shader blends the two
/// levels itself where the single texture's sampler blends them in fixed
/// point. It may change no more pixels than turning the camera by 0.001°
/// changes on the single texture, plus 0.5 % of those drawn.
#[test]
fn chunked_renders_match_the_single_texture_for_every_mode_and_filter() {
    let cams = [
        Camera::default(),
        Camera {
            azimuth_deg: 70.0,
            elevation_deg: -25.0,
            ..Camera::default()
        },
        // Inside the volume.
        Camera {
            distance: 0.3,
            azimuth_deg: 10.0,
            ..Camera::default()
        },
    ];
    for mips in [false, true] {
        let (one, chunked) = textures(mips);
        let filters: &[Filter] = if mips {
            &[Filter::Quadrilinear]
        } else {
            &[Filter::Nearest, Filter::Trilinear]
        };
        for &filter in filters {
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
                    for (ci, cam) in cams.iter().enumerate() {
                        let mut s = RenderSettings {
                            path: RenderPath::Compute,
                            filter,
                            mode,
                            classify,
                            ..RenderSettings::default()
                        };
                        s.params.iso = 0.55;
                        let (a, _) = draw(one, &s, cam);
                        let (b, _) = draw(chunked, &s, cam);
                        let (worst, over) = compare(&a, &b);
                        let lit = a.iter().filter(|p| p[3] > 0.0).count();
                        eprintln!(
                            "{mode:?} {filter:?} {classify:?} camera {ci}: max {:.2}/255, {over} of {lit} pixels over 1/255",
                            worst * 255.0
                        );
                        assert!(lit > 1000, "nothing drawn: {mode:?} camera {ci}");
                        if mode == RenderMode::Iso {
                            // The same single texture seen from a camera
                            // turned by 0.001°: how many pixels such a
                            // surface changes for a sub-texel nudge.
                            let nudged = Camera {
                                azimuth_deg: cam.azimuth_deg + 0.001,
                                ..*cam
                            };
                            let (n, _) = draw(one, &s, &nudged);
                            let (_, jitter) = compare(&a, &n);
                            eprintln!("  a 0.001 degree turn changes {jitter} pixels");
                            assert!(
                                over <= jitter + lit / 200,
                                "{mode:?} {filter:?} camera {ci}: {over} vs {jitter}"
                            );
                        } else {
                            assert!(
                                worst <= 1.0 / 255.0,
                                "{mode:?} {filter:?} {classify:?} camera {ci}: {:.3}/255",
                                worst * 255.0
                            );
                        }
                    }
                }
            }
        }
    }
}

/// A raster request for a chunked volume is drawn by the compute path,
/// with a note saying so.
#[test]
fn the_slice_path_hands_a_chunked_volume_to_the_compute_path() {
    let (one, chunked) = textures(false);
    let s = RenderSettings {
        path: RenderPath::Raster,
        ..RenderSettings::default()
    };
    let compute = RenderSettings {
        path: RenderPath::Compute,
        ..RenderSettings::default()
    };
    let (b, note) = draw(chunked, &s, &Camera::default());
    assert!(
        note.as_deref().unwrap_or("").contains("compute path"),
        "{note:?}"
    );
    let (a, _) = draw(one, &compute, &Camera::default());
    assert!(compare(&a, &b).0 <= 1.0 / 255.0);
}

#[test]
fn every_table_read_draws_the_same_chunked_image() {
    // The chunked march gets the same table read as the one-texture march
    // (the override TABLE_IN_BUFFER of every compute pipeline). The bits
    // read are the same, so the image is too.
    use volscope::render::renderer::TableRead;
    let (_, chunked) = textures(false);
    let s = RenderSettings {
        path: RenderPath::Compute,
        ..RenderSettings::default()
    };
    let cam = Camera::default();
    let texture = VolumeRenderer::with_table(ctx(), [8, 8], TableRead::Texture).unwrap();
    let (want, _) = draw_with(&texture, chunked, &s, &cam);
    assert!(want.iter().any(|p| p[3] > 0.05), "the volume is drawn");
    let r = VolumeRenderer::with_table(ctx(), [8, 8], TableRead::Buffer).unwrap();
    let (got, _) = draw_with(&r, chunked, &s, &cam);
    let (worst, _) = compare(&got, &want);
    eprintln!("chunked, table buffer: max {worst:.2e}");
    assert!(worst <= 1e-6, "table buffer: max {worst}");
}

/// How far the chunked march's image may be from the one texture's (see
/// the_chunked_march_draws_the_one_textures_image).
const CHUNK_TOL: f64 = 1e-3;

#[test]
fn the_chunked_march_draws_the_one_textures_image() {
    // The same stepped march reads chunks instead of the one texture: the
    // same planes, at texel coordinates relative to each chunk's first
    // texel. Those differ from the one texture's by f32 rounding, but the
    // sampler keeps a coordinate's fraction to 1/256 texel (8 bits, on
    // lavapipe as on most GPUs), so a rounding difference can move a
    // sample's weights by a whole 1/256. On this fixture's steep waves,
    // where neighbouring texels differ by up to about 0.3, that changes a
    // few pixels by up to about 5e-4. A plane too many or too few would add
    // or drop a slab, about 0.1 of opacity here, far past CHUNK_TOL.
    let (one, chunked) = textures(false);
    let s = RenderSettings {
        path: RenderPath::Compute,
        ..RenderSettings::default()
    };
    let cam = Camera::default();
    let r = VolumeRenderer::new(ctx()).unwrap();
    let (want, _) = draw_with(&r, one, &s, &cam);
    assert!(want.iter().any(|p| p[3] > 0.05), "the volume is drawn");
    let (got, _) = draw_with(&r, chunked, &s, &cam);
    let (worst, _) = compare(&got, &want);
    eprintln!("chunked against one texture: max {worst:.2e}");
    assert!(worst <= CHUNK_TOL, "max {worst}");
}
