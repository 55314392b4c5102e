//! Shared helpers for the GPU tests: one lavapipe device per test binary,
//! sample volumes, GPU and CPU-reference renders, and image comparison.
#![allow(dead_code)]

use std::f64::consts::TAU;
use std::sync::OnceLock;
use volscope::render::cpu_slicer::{self, CpuTables, CpuVolume};
use volscope::render::renderer::Scene;
use volscope::render::upload::world_half_extent;
use volscope::render::{
    read_target, Camera, ContextOptions, GpuContext, PreparedVolume, RenderSettings, Target,
    TargetFormat, TfTextures, UploadOptions, VolumeRenderer, VolumeTexture,
};
use volscope::tf::{ColourPoint, OpacityPoint, TransferFunction};
use volscope::volume::{Dims, Samples, Volume};

/// The test device: the CPU Vulkan adapter (lavapipe) when present. A
/// machine without any adapter fails the test with instructions.
pub fn ctx() -> &'static GpuContext {
    static CTX: OnceLock<GpuContext> = OnceLock::new();
    CTX.get_or_init(|| {
        if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
            let d = std::env::temp_dir().join("volscope-xdg");
            let _ = std::fs::create_dir_all(&d);
            std::env::set_var("XDG_RUNTIME_DIR", d);
        }
        match GpuContext::new(&ContextOptions {
            adapter: None,
            prefer_cpu: true,
        }) {
            Ok(c) => {
                eprintln!("GPU tests on {}", c.describe());
                c
            }
            Err(e) => panic!(
                "the GPU tests need a Vulkan adapter and found none: {e}. \
                 Install mesa-vulkan-drivers (lavapipe) and libvulkan1."
            ),
        }
    })
}

pub fn renderer() -> &'static VolumeRenderer {
    static R: OnceLock<VolumeRenderer> = OnceLock::new();
    R.get_or_init(|| VolumeRenderer::new(ctx()).expect("pipelines"))
}

/// An f32 scalar volume from a function of texture coordinates (0..1).
pub fn field(n: u32, f: impl Fn(f64, f64, f64) -> f64) -> Volume {
    let d = Dims::new(n, n, n);
    let mut s = Vec::with_capacity((n * n * n) as usize);
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let c = |x: u32| (x as f64 + 0.5) / n as f64;
                s.push(f(c(i), c(j), c(k)) as f32);
            }
        }
    }
    Volume::new(d, 1, Samples::F32(s.into())).unwrap()
}

/// A soft sphere: 1 at the centre falling to 0 at radius 0.45.
pub fn sphere(n: u32) -> Volume {
    field(n, |x, y, z| {
        let r = ((x - 0.5).powi(2) + (y - 0.5).powi(2) + (z - 0.5).powi(2)).sqrt();
        (1.0 - r / 0.45).clamp(0.0, 1.0)
    })
}

/// A smooth turbulence-like field: a few octaves of sines, in [0, 1].
pub fn turbulence(n: u32) -> Volume {
    field(n, |x, y, z| {
        let mut v = 0.0;
        let mut amp = 0.5;
        let mut f = 2.0;
        for o in 0..4 {
            let ph = o as f64 * 1.7;
            v += amp
                * ((f * TAU * x + ph).sin() * (f * TAU * y + 2.0 * ph).cos()
                    + (f * TAU * z + 0.5 * ph).sin())
                .abs()
                * 0.5;
            amp *= 0.5;
            f *= 2.0;
        }
        v.clamp(0.0, 1.0)
    })
}

pub struct Rendered {
    pub gpu: Vec<[f32; 4]>,
    pub info: volscope::render::renderer::FrameInfo,
}

/// Upload, render on the GPU and read back.
pub fn render_gpu(
    v: &Volume,
    tf: &TransferFunction,
    cam: &Camera,
    s: &RenderSettings,
    w: u32,
    h: u32,
    fmt: TargetFormat,
) -> Rendered {
    let c = ctx();
    let vt = VolumeTexture::new(c, v, upload_options(s)).expect("upload");
    let mut tables = TfTextures::new(c, tf).expect("tables");
    let target = Target::new(c, w, h, fmt).expect("target");
    let scene = Scene {
        volume: &vt,
        camera: cam,
        settings: s,
    };
    let info = renderer()
        .render(c, scene, &mut tables, &target, None)
        .expect("render");
    Rendered {
        gpu: read_target(c, &target).expect("readback"),
        info,
    }
}

/// [`render_gpu`], but a raster frame blends straight into `fmt` however
/// many slices it has (no promotion to an f32 scratch target).
pub fn render_gpu_in_target(
    v: &Volume,
    tf: &TransferFunction,
    cam: &Camera,
    s: &RenderSettings,
    w: u32,
    h: u32,
    fmt: TargetFormat,
) -> Rendered {
    let c = ctx();
    let vt = VolumeTexture::new(c, v, upload_options(s)).expect("upload");
    let mut tables = TfTextures::new(c, tf).expect("tables");
    let target = Target::new(c, w, h, fmt).expect("target");
    let scene = Scene {
        volume: &vt,
        camera: cam,
        settings: s,
    };
    let info = renderer()
        .render_blending_in_target(c, scene, &mut tables, &target, None)
        .expect("render");
    Rendered {
        gpu: read_target(c, &target).expect("readback"),
        info,
    }
}

pub fn upload_options(s: &RenderSettings) -> UploadOptions {
    UploadOptions {
        mips: s.filter == volscope::render::Filter::Quadrilinear,
        premultiply: s.channel == volscope::render::ChannelMode::Rgba,
        use_bc: true,
    }
}

/// The f64 reference on the same texels and tables.
pub fn render_cpu(
    v: &Volume,
    tf: &TransferFunction,
    cam: &Camera,
    s: &RenderSettings,
    w: u32,
    h: u32,
) -> Vec<[f64; 4]> {
    let c = ctx();
    let mut opts = upload_options(s);
    opts.use_bc = false;
    let p = PreparedVolume::for_context(v, c, opts).expect("prepare");
    let mut cv = CpuVolume::new(&p, world_half_extent(v)).expect("cpu texels");
    cv.box_axes = volscope::view::box_axes(v);
    let mut tables = TfTextures::new(c, tf).expect("tables");
    let view = cam.view_placed(cv.half_extent, cv.box_axes, w, h);
    let plan = volscope::render::slicer::SlicePlan::new(&view, s.spacing, s.slices).unwrap();
    if s.classify == volscope::render::Classify::Preint {
        tables.ensure_preint(c, plan.delta).unwrap();
    }
    cpu_slicer::render(
        &cv,
        CpuTables {
            domain: tables.tf.domain,
            table: &tables.table,
            preint: tables.preint.as_ref(),
        },
        cam,
        s,
        w,
        h,
    )
    .expect("cpu render")
}

/// Largest per-channel difference and the pixel where it is.
pub fn max_diff<A: Copy + Into<f64>, B: Copy + Into<f64>>(
    a: &[[A; 4]],
    b: &[[B; 4]],
) -> (f64, usize) {
    assert_eq!(a.len(), b.len());
    let mut worst = (0.0, 0);
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        for c in 0..4 {
            let d = (x[c].into() - y[c].into()).abs();
            if d > worst.0 || d.is_nan() {
                worst = (d, i);
            }
        }
    }
    worst
}

/// Mean opacity, to check an image is not empty.
pub fn mean_alpha<A: Copy + Into<f64>>(a: &[[A; 4]]) -> f64 {
    a.iter().map(|p| p[3].into()).sum::<f64>() / a.len() as f64
}

/// Write premultiplied linear pixels as an sRGB PNG (over black).
pub fn save_png<A: Copy + Into<f64>>(path: &std::path::Path, px: &[[A; 4]], w: u32, h: u32) {
    let f: Vec<[f32; 4]> = px
        .iter()
        .map(|p| [0, 1, 2, 3].map(|c| p[c].into() as f32))
        .collect();
    let rgb = volscope::render::readback::to_srgb8(&f, [0.0; 3]);
    image::RgbImage::from_raw(w, h, rgb)
        .unwrap()
        .save(path)
        .unwrap();
}

/// An image of |a − b| × `gain`, to look at where a golden test fails.
pub fn save_diff<A: Copy + Into<f64>, B: Copy + Into<f64>>(
    path: &std::path::Path,
    a: &[[A; 4]],
    b: &[[B; 4]],
    w: u32,
    h: u32,
    gain: f64,
) {
    let d: Vec<[f64; 4]> = a
        .iter()
        .zip(b)
        .map(|(x, y)| {
            let e = (0..4)
                .map(|c| (x[c].into() - y[c].into()).abs())
                .fold(0.0, f64::max);
            let v = (e * gain).min(1.0);
            [v, v, v, 1.0]
        })
        .collect();
    save_png(path, &d, w, h);
}

/// Where failing tests leave images.
pub fn out_dir() -> std::path::PathBuf {
    let d = std::env::temp_dir().join("volscope-gpu-tests");
    let _ = std::fs::create_dir_all(&d);
    d
}

/// Render an already uploaded volume.
pub fn render_texture(
    vt: &VolumeTexture,
    tf: &TransferFunction,
    cam: &Camera,
    s: &RenderSettings,
    w: u32,
    h: u32,
    fmt: TargetFormat,
) -> Vec<[f32; 4]> {
    let c = ctx();
    let mut tables = TfTextures::new(c, tf).expect("tables");
    let target = Target::new(c, w, h, fmt).expect("target");
    let scene = Scene {
        volume: vt,
        camera: cam,
        settings: s,
    };
    renderer()
        .render(c, scene, &mut tables, &target, None)
        .expect("render");
    read_target(c, &target).expect("readback")
}

/// The CPU reference for a prepared volume (same texels as the GPU got).
pub fn render_cpu_prepared(
    p: &PreparedVolume,
    half: [f64; 3],
    tf: &TransferFunction,
    cam: &Camera,
    s: &RenderSettings,
    w: u32,
    h: u32,
) -> Vec<[f64; 4]> {
    let cv = CpuVolume::new(p, half).expect("cpu texels");
    let table = volscope::tf::bake_1d(tf, volscope::tf::DEFAULT_TABLE_SIZE);
    cpu_slicer::render(
        &cv,
        CpuTables {
            domain: tf.domain,
            table: &table,
            preint: None,
        },
        cam,
        s,
        w,
        h,
    )
    .expect("cpu render")
}

/// A smooth 300×80×70 field with features at every scale the chunks and
/// bricks could cut.
pub fn wave_field() -> &'static Volume {
    static V: std::sync::OnceLock<Volume> = std::sync::OnceLock::new();
    V.get_or_init(|| {
        let d = Dims::new(300, 80, 70);
        let mut s = Vec::with_capacity(300 * 80 * 70);
        for z in 0..70 {
            for y in 0..80 {
                for x in 0..300 {
                    let (x, y, z) = (x as f64, y as f64, z as f64);
                    let v = 0.5
                        + 0.25 * (x / 9.0).sin() * (y / 7.0).cos()
                        + 0.25 * (z / 5.0 + x / 31.0).sin();
                    s.push((v.clamp(0.0, 1.0) * 255.0).round() as u8);
                }
            }
        }
        let mut v = Volume::new(d, 1, Samples::U8(s.into())).unwrap();
        v.normalized = true;
        v
    })
}

/// [`wave_field`] prepared for a 3D limit of `limit` (the device's chunk
/// bindings) and `stream`, and uploaded: the chunked and streamed tests'
/// volume.
pub fn upload_wave(
    limit: u32,
    stream: volscope::render::paging::StreamConfig,
    mips: bool,
) -> VolumeTexture {
    let c = ctx();
    let v = wave_field();
    let features = c.device.features();
    let filterable = |f: wgpu::TextureFormat| {
        f.guaranteed_format_features(features)
            .flags
            .contains(wgpu::TextureFormatFeatureFlags::FILTERABLE)
    };
    let p = PreparedVolume::new_chunked(
        v,
        c.caps,
        limit,
        volscope::render::upload::max_chunks(&c.limits),
        stream,
        &filterable,
        UploadOptions {
            mips,
            premultiply: false,
            use_bc: false,
        },
    )
    .unwrap();
    VolumeTexture::from_prepared(c, &p, world_half_extent(v)).unwrap()
}

// ---- shared by the accuracy tests ----

pub const LSB: f64 = 1.0 / 255.0;

pub fn tf_const(tau: f32, rgb: [f32; 3]) -> TransferFunction {
    TransferFunction {
        name: "const".into(),
        domain: [0.0, 1.0],
        colour: vec![ColourPoint { x: 0.0, rgb }],
        opacity: vec![OpacityPoint { x: 0.0, tau }],
    }
}

pub fn face_on_ortho() -> Camera {
    Camera {
        azimuth_deg: 0.0,
        elevation_deg: 0.0,
        ortho: true,
        ..Camera::default()
    }
}

pub fn reference_image(
    v: &volscope::volume::Volume,
    tf: &TransferFunction,
    cam: &Camera,
    w: u32,
) -> Vec<[f64; 4]> {
    volscope::reference::render(
        &volscope::reference::RefVolume::from_volume(v),
        tf,
        cam,
        w,
        w,
        &volscope::reference::RefOptions::default(),
    )
}

/// Largest error over the centre `r`×`r` pixels of a `w`-wide image.
pub fn centre_error(got: &[[f32; 4]], want: [f64; 4], w: usize, r: usize) -> f64 {
    let mut e: f64 = 0.0;
    for y in (w - r) / 2..(w + r) / 2 {
        for x in (w - r) / 2..(w + r) / 2 {
            for c in 0..4 {
                e = e.max((got[y * w + x][c] as f64 - want[c]).abs());
            }
        }
    }
    e
}
