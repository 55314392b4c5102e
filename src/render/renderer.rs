//! The volume renderer: pipelines for both paths, built once per device, and
//! one `render` call per frame into any target view.

use super::bricks::BRICK;
use super::camera::{Camera, View};
pub use super::march::March;
use super::promote::{plan_blend, Blend, Resolve};
use super::slicer::{raster_margin, slice_triangles, SlicePlan};
pub use super::table_read::TableRead;
use super::timing::GpuTimer;
use super::uniforms::{FrameInputs, FrameUniforms};
use super::{
    Address, Classify, Filter, GpuContext, RenderError, RenderMode, RenderPath, RenderSettings,
    Target, TargetFormat, TfTextures, VolumeTexture,
};
use wgpu::util::DeviceExt;

/// WGSL shared by both volume pipelines.
pub const COMMON_WGSL: &str = include_str!("../../shaders/volume_common.wgsl");
/// Raster pipeline WGSL (after [`COMMON_WGSL`]).
pub const RASTER_WGSL: &str = include_str!("../../shaders/slice_raster.wgsl");
/// The compute path's non-composite modes (after [`COMMON_WGSL`]).
pub const MODES_WGSL: &str = include_str!("../../shaders/volume_modes.wgsl");
/// Compute pipeline WGSL (after [`MODES_WGSL`]; `TARGET_FORMAT` replaced).
pub const COMPUTE_WGSL: &str = include_str!("../../shaders/slice_compute.wgsl");

/// The full raster shader source.
pub fn raster_source() -> String {
    format!("{COMMON_WGSL}\n{RASTER_WGSL}")
}

/// The full compute shader source for a target format.
pub fn compute_source(f: TargetFormat) -> String {
    compute_source_with(f, DEFAULT_WORKGROUP)
}

/// The compute shader with its workgroup shape set to `wg` (x, y).
pub fn compute_source_with(f: TargetFormat, wg: [u32; 2]) -> String {
    format!(
        "{COMMON_WGSL}\n{MODES_WGSL}\n{}",
        COMPUTE_WGSL
            .replace("TARGET_FORMAT", f.wgsl())
            .replace(
                "@workgroup_size(8, 8, 1)",
                &format!("@workgroup_size({}, {}, 1)", wg[0], wg[1])
            )
            .replace(
                "const WG_THREADS: u32 = 64u;",
                &format!("const WG_THREADS: u32 = {}u;", wg[0] * wg[1])
            )
    )
}

/// The ablations `volscope perf --ablate` measures, each a piece of the
/// post-classified march replaced by something almost free (the image is
/// then not the product; only the time means anything):
/// `no-tf` (the table lookup), `no-opacity-correction` (1 − e^(−τΔ) becomes
/// τΔ), `no-compositing` (front-to-back "over" becomes a scaled sum) and
/// `sample-only` (all three: the loop samples and sums). `tf-one-load`
/// keeps the image but reads the nearest table entry, without the mix.
/// `prefetch` keeps the image too: the post-classified march fetches the
/// next plane's sample before this plane's table lookup.
/// `tf-buffer` keeps the image too: the table's pairs are read from a
/// storage buffer instead of a texture, and `tf-workgroup` (same image)
/// from workgroup memory ([`TableRead`]); both are relative to the texture
/// read, whatever this device's product uses.
/// `incremental` keeps the image up to rounding: each plane's ray
/// parameter is the first plane's plus k steps, not a division per sample;
/// `buffer-incremental` is that with the table in a storage buffer. Both
/// measured and left out of the product: 0.63 and 0.42 ms on the H100 at
/// 256³, as without them (bench/results/h100-run17); on lavapipe within
/// the noise of the first row (128³, 256², 256 slices: 59.9 ms with it,
/// 63.3 without, in another run 61.2 against 74.0).
/// `two-planes` keeps the image: the post-classified march takes two
/// planes per iteration, both fetches before either lookup
/// (`march_post_pairs`); `buffer-two-planes` and `buffer-prefetch` are it
/// and `prefetch` with the table in a storage buffer, and
/// `buffer-one-load` is `tf-one-load` there. `buffer-mul` (the table
/// coordinate by a reciprocal, not a division per sample),
/// `buffer-select-alpha` (the opacity's series and exponential both taken
/// and one selected, no branch) and `buffer-lean` (both, with
/// `incremental`) keep the image up to rounding. `stepped` (each plane's
/// texture coordinate the first's plus k steps, `march_post_stepped`),
/// `buffer-stepped` and `buffer-stepped-lean` (with `buffer-mul` and
/// `buffer-select-alpha`) also keep it up to rounding. On the H100 at
/// 256³ and 512³ (bench/results/h100-run18), against `tf-buffer`'s 0.42
/// and 0.47 ms: buffer-stepped-lean 0.38 / 0.46 (NVIDIA's product since,
/// [`super::march::March`]), buffer-stepped 0.39 / 0.46, buffer-two-planes
/// 0.40 / 0.47, buffer-prefetch 0.51 / 0.55, buffer-mul and
/// buffer-select-alpha alone 0.42–0.43 / 0.47.
/// Measured and dropped (bench/results/h200-run6): two f32 fetches per
/// lookup (0.94 ms at 256³, 1024², 512 slices, against 0.63 ms for one),
/// and the table in workgroup memory as f16 (5.9 ms: 32 KiB per workgroup
/// leaves too few resident to hide the volume's latency).
pub const ABLATIONS: [&str; 20] = [
    "no-tf",
    "no-opacity-correction",
    "no-compositing",
    "sample-only",
    "tf-one-load",
    "prefetch",
    "tf-buffer",
    "tf-workgroup",
    "incremental",
    "buffer-incremental",
    "two-planes",
    "buffer-two-planes",
    "buffer-prefetch",
    "buffer-one-load",
    "buffer-mul",
    "buffer-select-alpha",
    "buffer-lean",
    "stepped",
    "buffer-stepped",
    "buffer-stepped-lean",
];

/// The source patch of ablation `name`, or None for an unknown name. Each
/// replaced line must be in the source exactly once.
pub fn ablation_patch(name: &str) -> Option<Vec<(&'static str, &'static str)>> {
    const TF: (&str, &str) = (
        "let e = tf_lookup(tf_u(scalar_of(s)));",
        "let e = vec4<f32>(vec3<f32>(tf_u(scalar_of(s))), 0.05 * tf_u(scalar_of(s)));",
    );
    const OPACITY: (&str, &str) = (
        "let alpha = alpha_of_depth(e.a * delta_ray);\n    if (m >= 6u) {",
        "let alpha = min(e.a * delta_ray, 1.0);\n    if (m >= 6u) {",
    );
    const OVER: (&str, &str) = (
        "acc = acc + (1.0 - acc.a) * c;\n            if (acc.a >= thr) {",
        // Scaled so that the sum never reaches the termination threshold:
        // the loop must run its full length, as the product's does.
        "acc = acc + c * 1e-6;\n            if (acc.a >= thr) {",
    );
    const SAMPLE: (&str, &str) = ("c = classify_post(sf, len);", "c = vec4<f32>(sf.r * 1e-3);");
    const ONE_LOAD: (&str, &str) = ("return mix(a, b, f);", "return a;");
    const PREFETCH: (&str, &str) = (
        "const PREFETCH: bool = false;",
        "const PREFETCH: bool = true;",
    );
    const STEP_ONCE: (&str, &str) = (
        "        let delta_ray = delta / cosv;\n        var carried = false;",
        "        let delta_ray = delta / cosv;\n        let t_first = (first - d_origin) / cosv;\n        var carried = false;",
    );
    const STEP: (&str, &str) = (
        "            let depth = first + f32(k) * delta;\n            let t = (depth - d_origin) / cosv;",
        "            let t = t_first + f32(k) * delta_ray;",
    );
    use super::march::{MUL, SELECT_ALPHA, STEPPED, TWO_PLANES as TWO};
    let buffer = |more: &[(&'static str, &'static str)]| [TableRead::Buffer.patch(), more].concat();
    Some(match name {
        "no-tf" => vec![TF],
        "no-opacity-correction" => vec![OPACITY],
        "no-compositing" => vec![OVER],
        "sample-only" => vec![SAMPLE, OVER],
        "tf-one-load" => vec![ONE_LOAD],
        "prefetch" => vec![PREFETCH],
        "tf-buffer" => TableRead::Buffer.patch().to_vec(),
        "tf-workgroup" => TableRead::Workgroup.patch().to_vec(),
        "incremental" => vec![STEP_ONCE, STEP],
        "buffer-incremental" => buffer(&[STEP_ONCE, STEP]),
        "two-planes" => vec![TWO],
        "buffer-two-planes" => buffer(&[TWO]),
        "buffer-prefetch" => buffer(&[PREFETCH]),
        "buffer-one-load" => buffer(&[ONE_LOAD]),
        "buffer-mul" => buffer(&[MUL]),
        "buffer-select-alpha" => buffer(&[SELECT_ALPHA]),
        "buffer-lean" => buffer(&[MUL, SELECT_ALPHA, STEP_ONCE, STEP]),
        "stepped" => vec![STEPPED],
        "buffer-stepped" => buffer(&[STEPPED]),
        "buffer-stepped-lean" => buffer(&[STEPPED, MUL, SELECT_ALPHA]),
        _ => return None,
    })
}

/// `source` with `table`'s and `march`'s lines replaced. Their lines are
/// in the compute source once each (unit tests in table_read.rs and
/// march.rs check it); should one not apply, the source keeps that line
/// and says so: the texture read, or the general loop.
fn with_forms(source: String, table: TableRead, march: March) -> String {
    let apply = |source: String, patch: &[(&str, &str)], what: String| {
        apply_patch(&source, patch).unwrap_or_else(|| {
            log::warn!("{what} does not apply to this source");
            source
        })
    };
    let s = apply(
        source,
        table.patch(),
        format!("the {} table read (it reads the texture)", table.name()),
    );
    apply(
        s,
        march.patch(),
        format!("the {} march (it takes the general loop)", march.name()),
    )
}

/// Apply an ablation's replacements (None if a line is not found once).
pub fn apply_patch(source: &str, patch: &[(&str, &str)]) -> Option<String> {
    let mut s = source.to_string();
    for (from, to) in patch {
        if s.matches(from).count() != 1 {
            return None;
        }
        s = s.replacen(from, to, 1);
    }
    Some(s)
}

/// Pixels per compute workgroup (x, y) where nothing else was measured.
/// 8×8 keeps neighbouring rays, which read neighbouring texels, in one
/// workgroup; `volscope perf --workgroups` measures other shapes.
pub const DEFAULT_WORKGROUP: [u32; 2] = [8, 8];

/// The workgroup shape measured fastest on this kind of device.
///
/// NVIDIA: 8×16 (two warps a column of 16 rays). With the stepped march
/// (H100, `bench/results/h100-run19`, 1024², 512 slices) it took 0.38,
/// 0.45 and 1.09 ms at 256³, 512³ and 1024³ against 8×8's 0.38, 0.46 and
/// 1.12; with the general loop (run 18) 0.41 and 0.45 against 0.42 and
/// 0.46. From a pool holding all of 1024³ it was 1.07 against 0.99 ms
/// with skipping and 1.03 against 1.09 without (run 19): even. 16×8 was
/// faster at 1024³ alone (0.94 ms); 16×16 was slower from a pool (1.70
/// against 1.06, run 15). Elsewhere 8×8 ([`DEFAULT_WORKGROUP`]).
pub fn measured_workgroup(info: &wgpu::AdapterInfo) -> [u32; 2] {
    const NVIDIA: u32 = 0x10de;
    if info.vendor == NVIDIA && info.device_type != wgpu::DeviceType::Cpu {
        [8, 16]
    } else {
        DEFAULT_WORKGROUP
    }
}

fn idx(f: TargetFormat) -> usize {
    match f {
        TargetFormat::Rgba8 => 0,
        TargetFormat::Rgba16f => 1,
        TargetFormat::Rgba32f => 2,
    }
}

/// The raster pipeline for target format `f`, with `constants` for the
/// fragment stage's overrides (see CHANNEL_MODE in volume_common.wgsl).
fn build_raster(
    dev: &wgpu::Device,
    module: &wgpu::ShaderModule,
    layout: &wgpu::PipelineLayout,
    f: TargetFormat,
    constants: &[(&str, f64)],
) -> wgpu::RenderPipeline {
    let blend = wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::One,
        dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
        operation: wgpu::BlendOperation::Add,
    };
    let attrs = [wgpu::VertexAttribute {
        format: wgpu::VertexFormat::Float32x3,
        offset: 0,
        shader_location: 0,
    }];
    dev.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("slice raster"),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: &[Some(wgpu::VertexBufferLayout {
                array_stride: 12,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &attrs,
            })],
        },
        primitive: wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleList,
            cull_mode: None,
            ..Default::default()
        },
        depth_stencil: None,
        multisample: wgpu::MultisampleState::default(),
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some("fs_main"),
            compilation_options: wgpu::PipelineCompilationOptions {
                constants,
                zero_initialize_workgroup_memory: true,
            },
            targets: &[Some(wgpu::ColorTargetState {
                format: f.wgpu(),
                blend: Some(wgpu::BlendState {
                    color: blend,
                    alpha: blend,
                }),
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// The override values for a frame's settings: channel mode and
/// classification codes as the frame block holds them.
/// What a specialised pipeline bakes in: the frame block's channel mode,
/// classification, filter and flags (`modes`) and its projection (see
/// CHANNEL_MODE in volume_common.wgsl). All are fixed for a frame, and few
/// combinations occur in a session.
type SpecKey = [u32; 6];

/// Per-brick flags (1: something to draw), memoised in `bricks.rs`.
type BrickFlags = std::sync::Arc<Vec<u32>>;

fn spec_key(u: &FrameUniforms) -> SpecKey {
    let [chan, classify, filter, flags] = u.modes;
    [
        chan,
        classify,
        filter,
        flags,
        u32::from(u.eye[3] > 0.5),
        u.mode[0],
    ]
}

/// The override constants of a key. The raster shader has no RENDER_MODE
/// (it only composites), so it takes the first five.
fn spec_constants(k: &SpecKey) -> [(&'static str, f64); 6] {
    [
        ("CHANNEL_MODE", f64::from(k[0])),
        ("CLASSIFY_MODE", f64::from(k[1])),
        ("FILTER_MODE", f64::from(k[2])),
        ("FLAGS", f64::from(k[3])),
        ("PROJECTION", f64::from(k[4])),
        ("RENDER_MODE", f64::from(k[5])),
    ]
}

/// One target format's compute pipeline, with what it takes to build
/// specialised variants of it.
#[derive(Debug)]
struct ComputeKit {
    output_layout: wgpu::BindGroupLayout,
    module: wgpu::ShaderModule,
    layout: wgpu::PipelineLayout,
    /// The source `module` was built from (table read and any patch
    /// applied): the chunked and paged marches are derived from it, so an
    /// ablation reaches them too.
    source: String,
}

/// The compute pipeline of `module` with the overrides of `key` set.
fn specialise_compute(
    ctx: &GpuContext,
    layout: &wgpu::PipelineLayout,
    module: &wgpu::ShaderModule,
    key: &SpecKey,
    label: &'static str,
) -> wgpu::ComputePipeline {
    let constants = spec_constants(key);
    ctx.device
        .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(label),
            layout: Some(layout),
            module,
            entry_point: Some("cs_main"),
            compilation_options: wgpu::PipelineCompilationOptions {
                constants: &constants,
                // The only workgroup memory (the table, TableRead::Workgroup)
                // is written before it is read; zeroing it first would
                // double the copy.
                zero_initialize_workgroup_memory: false,
            },
            cache: None,
        })
}

/// Long-lived pipelines and layouts.
#[derive(Debug)]
pub struct VolumeRenderer {
    layout: wgpu::BindGroupLayout,
    raster: [Option<wgpu::RenderPipeline>; 3],
    raster_module: wgpu::ShaderModule,
    raster_layout: wgpu::PipelineLayout,
    /// Raster pipelines specialised on (format, channel mode,
    /// classification), built on first use.
    raster_specialised:
        std::sync::Mutex<std::collections::HashMap<(usize, SpecKey), wgpu::RenderPipeline>>,
    compute: Vec<ComputeKit>,
    /// Compute pipelines specialised on (format, channel mode,
    /// classification), built on first use.
    specialised:
        std::sync::Mutex<std::collections::HashMap<(usize, SpecKey), wgpu::ComputePipeline>>,
    workgroup: [u32; 2],
    table: TableRead,
    march: March,
    resolve: Resolve,
    /// The brick flags last uploaded, with their buffer: the flags are
    /// memoised per transfer function (`bricks.rs`), so while they stay the
    /// same Arc the buffer is reused instead of uploaded every frame (1 MiB
    /// for a 512³ volume).
    brick_buffer: std::sync::Mutex<Option<(BrickFlags, wgpu::Buffer)>>,
    /// Chunked compute kits per (format, chunk count) and their pipelines
    /// per (format, chunk count, specialisation), built on first use.
    chunked: std::sync::Mutex<
        std::collections::HashMap<(usize, usize), std::sync::Arc<super::chunks::ChunkKit>>,
    >,
    chunked_specialised:
        std::sync::Mutex<std::collections::HashMap<(usize, usize, SpecKey), wgpu::ComputePipeline>>,
}

/// How long a still waits for the next brick of a streamed source before
/// it gives up (a server that stopped answering).
pub const BRICK_WAIT: std::time::Duration = std::time::Duration::from_secs(60);

/// The chunk count that stands for the paged kit in the kit maps.
const PAGED: usize = usize::MAX;

/// What to draw: the volume, from where, how.
#[derive(Debug, Clone, Copy)]
pub struct Scene<'a> {
    /// The uploaded volume.
    pub volume: &'a VolumeTexture,
    /// The camera.
    pub camera: &'a Camera,
    /// Everything else about the frame.
    pub settings: &'a RenderSettings,
}

/// A target to draw into: any view of a texture of `format` and size.
#[derive(Debug, Clone, Copy)]
pub struct TargetView<'a> {
    /// The view (render attachment for raster, storage for compute).
    pub view: &'a wgpu::TextureView,
    /// Its format.
    pub format: TargetFormat,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
}

impl<'a> From<&'a Target> for TargetView<'a> {
    fn from(t: &'a Target) -> Self {
        Self {
            view: &t.view,
            format: t.format,
            width: t.width,
            height: t.height,
        }
    }
}

/// What a frame did.
#[derive(Debug, Clone)]
pub struct FrameInfo {
    /// The camera placed for the box.
    pub view: View,
    /// The slice planes drawn.
    pub plan: SlicePlan,
    /// Bricks skipped as empty / total, when skipping was on.
    pub empty_bricks: Option<(usize, usize)>,
    /// A streamed volume's state after this frame ([`super::paging`]).
    pub stream: Option<super::paging::StreamStatus>,
    /// Said when the raster target could not hold the slices: promoted to
    /// an f32 scratch target, or (no f32 blending) how far off it may be.
    pub note: Option<String>,
}

fn tex_entry(
    binding: u32,
    dim: wgpu::TextureViewDimension,
    filterable: bool,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT | wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable },
            view_dimension: dim,
            multisampled: false,
        },
        count: None,
    }
}

/// The sampler for the volume.
fn sampler(ctx: &GpuContext, s: &RenderSettings) -> wgpu::Sampler {
    let (f, m) = match s.filter {
        Filter::Nearest => (wgpu::FilterMode::Nearest, wgpu::MipmapFilterMode::Nearest),
        Filter::Trilinear => (wgpu::FilterMode::Linear, wgpu::MipmapFilterMode::Nearest),
        Filter::Quadrilinear => (wgpu::FilterMode::Linear, wgpu::MipmapFilterMode::Linear),
    };
    ctx.device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("volume"),
        address_mode_u: s.address[0].wgpu(),
        address_mode_v: s.address[1].wgpu(),
        address_mode_w: s.address[2].wgpu(),
        mag_filter: f,
        min_filter: f,
        mipmap_filter: m,
        lod_min_clamp: 0.0,
        lod_max_clamp: 32.0,
        compare: None,
        anisotropy_clamp: 1,
        border_color: None,
    })
}

impl VolumeRenderer {
    /// Build every pipeline this device supports.
    pub fn new(ctx: &GpuContext) -> Result<Self, RenderError> {
        Self::with_workgroup(ctx, measured_workgroup(&ctx.info))
    }

    /// Pixels per compute workgroup (x, y).
    pub fn workgroup(&self) -> [u32; 2] {
        self.workgroup
    }

    /// Pipelines whose compute path runs `wg` = (x, y) pixels per
    /// workgroup (each at least 1, product at most the device's limit).
    /// The table is read where this device reads it fastest, or where
    /// `$VOLSCOPE_TF_TABLE` says ([`TableRead::for_device`]).
    pub fn with_workgroup(ctx: &GpuContext, wg: [u32; 2]) -> Result<Self, RenderError> {
        Self::with_table(ctx, wg, TableRead::for_device(ctx)?)
    }

    /// Pipelines whose compute march reads the table as `table` says.
    /// The march is this device's measured form, or `$VOLSCOPE_MARCH`'s
    /// ([`March::for_device`]).
    pub fn with_table(
        ctx: &GpuContext,
        wg: [u32; 2],
        table: TableRead,
    ) -> Result<Self, RenderError> {
        Self::with_march(ctx, wg, table, March::for_device(&ctx.info)?)
    }

    /// Pipelines whose compute march reads the table as `table` says and
    /// takes the form `march`.
    pub fn with_march(
        ctx: &GpuContext,
        wg: [u32; 2],
        table: TableRead,
        march: March,
    ) -> Result<Self, RenderError> {
        table.check(ctx)?;
        Self::build(ctx, wg, table, march, &|s| s)
    }

    /// [`Self::with_workgroup`] with the compute source passed through
    /// `patch` first: `volscope perf --ablate` removes pieces of the march
    /// this way to see what each costs ([`ablation_patch`]). The table is
    /// read from its texture and the march is the general loop, which the
    /// patches are written against, whatever this device's product uses.
    pub fn with_compute_patch(
        ctx: &GpuContext,
        wg: [u32; 2],
        patch: &dyn Fn(String) -> String,
    ) -> Result<Self, RenderError> {
        Self::build(ctx, wg, TableRead::Texture, March::General, patch)
    }

    /// Where this renderer's compute march reads the table.
    pub fn table_read(&self) -> TableRead {
        self.table
    }

    /// The form of this renderer's post-classified march.
    pub fn march(&self) -> March {
        self.march
    }

    fn build(
        ctx: &GpuContext,
        wg: [u32; 2],
        table: TableRead,
        march: March,
        patch: &dyn Fn(String) -> String,
    ) -> Result<Self, RenderError> {
        let lim = &ctx.limits;
        if wg[0] == 0
            || wg[1] == 0
            || wg[0] > lim.max_compute_workgroup_size_x
            || wg[1] > lim.max_compute_workgroup_size_y
            || wg[0] * wg[1] > lim.max_compute_invocations_per_workgroup
        {
            return Err(RenderError::Invalid(format!(
                "workgroup {}x{} is outside this device's limits",
                wg[0], wg[1]
            )));
        }
        let dev = &ctx.device;
        ctx.scoped("building the volume pipelines", || {
            let layout = dev.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("volume frame"),
                entries: &[
                    wgpu::BindGroupLayoutEntry {
                        binding: 0,
                        visibility: wgpu::ShaderStages::VERTEX
                            | wgpu::ShaderStages::FRAGMENT
                            | wgpu::ShaderStages::COMPUTE,
                        ty: wgpu::BindingType::Buffer {
                            ty: wgpu::BufferBindingType::Uniform,
                            has_dynamic_offset: false,
                            min_binding_size: wgpu::BufferSize::new(
                                std::mem::size_of::<FrameUniforms>() as u64,
                            ),
                        },
                        count: None,
                    },
                    tex_entry(1, wgpu::TextureViewDimension::D3, true),
                    wgpu::BindGroupLayoutEntry {
                        binding: 2,
                        visibility: wgpu::ShaderStages::FRAGMENT | wgpu::ShaderStages::COMPUTE,
                        ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                        count: None,
                    },
                    wgpu::BindGroupLayoutEntry {
                        ty: wgpu::BindingType::Texture {
                            sample_type: wgpu::TextureSampleType::Uint,
                            view_dimension: wgpu::TextureViewDimension::D1,
                            multisampled: false,
                        },
                        ..tex_entry(3, wgpu::TextureViewDimension::D1, false)
                    },
                    tex_entry(4, wgpu::TextureViewDimension::D2, false),
                    wgpu::BindGroupLayoutEntry {
                        binding: 5,
                        visibility: wgpu::ShaderStages::FRAGMENT | wgpu::ShaderStages::COMPUTE,
                        ty: wgpu::BindingType::Buffer {
                            ty: wgpu::BufferBindingType::Storage { read_only: true },
                            has_dynamic_offset: false,
                            min_binding_size: None,
                        },
                        count: None,
                    },
                ],
            });
            let raster_module = dev.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("slice_raster.wgsl"),
                source: wgpu::ShaderSource::Wgsl(raster_source().into()),
            });
            let raster_layout = dev.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("raster"),
                bind_group_layouts: &[Some(&layout)],
                immediate_size: 0,
            });
            let mut raster: [Option<wgpu::RenderPipeline>; 3] = [None, None, None];
            for f in TargetFormat::ALL {
                if f == TargetFormat::Rgba32f && !ctx.caps.f32_blendable {
                    continue;
                }
                raster[idx(f)] = Some(build_raster(dev, &raster_module, &raster_layout, f, &[]));
            }
            let mut compute = Vec::new();
            for f in TargetFormat::ALL {
                let l1 = dev.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                    label: Some("compute output"),
                    entries: &[
                        wgpu::BindGroupLayoutEntry {
                            binding: 0,
                            visibility: wgpu::ShaderStages::COMPUTE,
                            ty: wgpu::BindingType::StorageTexture {
                                access: wgpu::StorageTextureAccess::WriteOnly,
                                format: f.wgpu(),
                                view_dimension: wgpu::TextureViewDimension::D2,
                            },
                            count: None,
                        },
                        wgpu::BindGroupLayoutEntry {
                            binding: 1,
                            visibility: wgpu::ShaderStages::COMPUTE,
                            ty: wgpu::BindingType::Buffer {
                                ty: wgpu::BufferBindingType::Storage { read_only: true },
                                has_dynamic_offset: false,
                                min_binding_size: None,
                            },
                            count: None,
                        },
                    ],
                });
                let source = patch(with_forms(compute_source_with(f, wg), table, march));
                let module = dev.create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some("slice_compute.wgsl"),
                    source: wgpu::ShaderSource::Wgsl(source.as_str().into()),
                });
                let pl = dev.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                    label: Some("compute"),
                    bind_group_layouts: &[Some(&layout), Some(&l1)],
                    immediate_size: 0,
                });
                let p = dev.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some("slice compute"),
                    layout: Some(&pl),
                    module: &module,
                    entry_point: Some("cs_main"),
                    compilation_options: Default::default(),
                    cache: None,
                });
                // Built once here, unspecialised, so that a shader error
                // surfaces when the renderer is made rather than mid-frame.
                drop(p);
                compute.push(ComputeKit {
                    output_layout: l1,
                    module,
                    layout: pl,
                    source,
                });
            }
            (layout, raster, raster_module, raster_layout, compute)
        })
        .and_then(|(layout, raster, raster_module, raster_layout, compute)| {
            Ok(Self {
                layout,
                raster,
                raster_module,
                raster_layout,
                raster_specialised: Default::default(),
                compute,
                specialised: Default::default(),
                workgroup: wg,
                table,
                march,
                resolve: Resolve::new(ctx)?,
                brick_buffer: Default::default(),
                chunked: Default::default(),
                chunked_specialised: Default::default(),
            })
        })
    }

    /// The compute pipeline for `format` with the frame's modes and
    /// projection baked in (see [`SpecKey`]), built once per combination.
    fn specialised_compute(
        &self,
        ctx: &GpuContext,
        kit: &ComputeKit,
        format: usize,
        u: &FrameUniforms,
    ) -> wgpu::ComputePipeline {
        let key = (format, spec_key(u));
        let mut map = self.specialised.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(p) = map.get(&key) {
            return p.clone();
        }
        let p = specialise_compute(
            ctx,
            &kit.layout,
            &kit.module,
            &key.1,
            "slice compute (specialised)",
        );
        map.insert(key, p.clone());
        p
    }

    /// The chunked compute kit and its pipeline specialised for the frame,
    /// for `n` chunks and target `format`.
    fn chunked_compute(
        &self,
        ctx: &GpuContext,
        format: TargetFormat,
        n: usize,
        u: &FrameUniforms,
    ) -> (
        std::sync::Arc<super::chunks::ChunkKit>,
        wgpu::ComputePipeline,
    ) {
        let f = idx(format);
        let kit = {
            let mut kits = self.chunked.lock().unwrap_or_else(|p| p.into_inner());
            kits.entry((f, n))
                .or_insert_with(|| {
                    let src = &self.compute[f].source;
                    let out = &self.compute[f].output_layout;
                    std::sync::Arc::new(if n == PAGED {
                        super::chunks::ChunkKit::paged(&ctx.device, &self.layout, out, src)
                    } else {
                        super::chunks::ChunkKit::new(&ctx.device, &self.layout, out, src, n)
                    })
                })
                .clone()
        };
        let key = (f, n, spec_key(u));
        let mut map = self
            .chunked_specialised
            .lock()
            .unwrap_or_else(|p| p.into_inner());
        if let Some(p) = map.get(&key) {
            return (kit, p.clone());
        }
        let p = specialise_compute(
            ctx,
            &kit.layout,
            &kit.module,
            &key.2,
            "slice compute (chunked)",
        );
        map.insert(key, p.clone());
        (kit, p)
    }

    /// The raster pipeline for `format` with the frame's modes and
    /// projection baked in (see [`SpecKey`]), built once per combination.
    fn specialised_raster(
        &self,
        ctx: &GpuContext,
        format: TargetFormat,
        u: &FrameUniforms,
    ) -> wgpu::RenderPipeline {
        let key = (idx(format), spec_key(u));
        let mut map = self
            .raster_specialised
            .lock()
            .unwrap_or_else(|p| p.into_inner());
        if let Some(p) = map.get(&key) {
            return p.clone();
        }
        let constants = spec_constants(&key.1);
        let p = build_raster(
            &ctx.device,
            &self.raster_module,
            &self.raster_layout,
            format,
            &constants[..5],
        );
        map.insert(key, p.clone());
        p
    }

    /// Place the camera and plan the slices for a frame.
    pub fn plan(
        volume: &VolumeTexture,
        camera: &Camera,
        settings: &RenderSettings,
        width: u32,
        height: u32,
    ) -> Result<(View, SlicePlan), RenderError> {
        let view = camera.view_placed(volume.half_extent, volume.box_axes, width, height);
        let plan = SlicePlan::new(&view, settings.spacing, settings.slices)?;
        Ok((view, plan))
    }

    /// Render one frame into `target` (cleared first). The work is
    /// submitted, not waited for; read the target back or call
    /// [`GpuContext::wait`].
    pub fn render(
        &self,
        ctx: &GpuContext,
        scene: Scene<'_>,
        tables: &mut TfTextures,
        target: &Target,
        timer: Option<&GpuTimer>,
    ) -> Result<FrameInfo, RenderError> {
        self.render_to_view(ctx, scene, tables, target.into(), timer)
    }

    /// [`Self::render`] for a still that is written out: a streamed volume
    /// is drawn again until every brick the view needs is resident at full
    /// resolution (at most 256 frames), whatever the viewer's level of
    /// detail and bricks per frame were. Returns the last frame and how
    /// many were drawn.
    pub fn render_complete(
        &self,
        ctx: &GpuContext,
        scene: Scene<'_>,
        tables: &mut TfTextures,
        target: &Target,
        timer: Option<&GpuTimer>,
    ) -> Result<(FrameInfo, u32), RenderError> {
        let paged = scene.volume.paged.as_ref();
        let was = paged.map(|p| (p.full_resolution(), p.max_loads()));
        if let Some(p) = paged {
            p.set_full_resolution(true);
            p.set_max_loads(usize::MAX);
        }
        let mut out = self.render(ctx, scene, tables, target, timer);
        let mut frames = 1;
        let mut idle = 0;
        while let (Ok(info), Some(p)) = (&out, paged) {
            let Some(st) = info.stream.filter(|st| !st.complete()) else {
                break;
            };
            log::info!("{}", st.describe());
            if let Some(e) = p.failure() {
                out = Err(RenderError::Invalid(format!(
                    "a brick could not be read: {e}"
                )));
                break;
            }
            // A still needs only its last frame: wait for every brick
            // asked for (a frame on a software GPU costs more CPU than
            // decoding them), then draw once to load them all.
            if st.source.in_flight > 0 {
                p.wait_for_all_bricks(BRICK_WAIT);
            }
            // Nothing new to draw: wait for a brick of an asynchronous
            // source instead of drawing the same frame again.
            if st.uploaded == 0 && !p.wait_for_bricks(BRICK_WAIT) {
                idle += 1;
                if idle >= 2 {
                    if st.source.in_flight > 0 {
                        out = Err(RenderError::Invalid(format!(
                            "no brick arrived in {} s ({})",
                            BRICK_WAIT.as_secs(),
                            st.describe()
                        )));
                    }
                    break;
                }
            }
            out = self.render(ctx, scene, tables, target, timer);
            frames += 1;
        }
        if let (Some(p), Some((full, loads))) = (paged, was) {
            p.set_full_resolution(full);
            p.set_max_loads(loads);
        }
        out.map(|i| (i, frames))
    }

    /// Like [`Self::render`], but a raster frame blends straight into the
    /// target even past [`blend_capacity`](super::promote::blend_capacity):
    /// for measuring what a narrow target costs (tests, `volscope bench`).
    pub fn render_blending_in_target(
        &self,
        ctx: &GpuContext,
        scene: Scene<'_>,
        tables: &mut TfTextures,
        target: &Target,
        timer: Option<&GpuTimer>,
    ) -> Result<FrameInfo, RenderError> {
        self.render_impl(ctx, scene, tables, target.into(), timer, false)
    }

    /// Render into any view of a `format` texture of `width`×`height`
    /// (storage binding is needed for the compute path, render attachment
    /// for the raster path). A raster frame with more slices than the
    /// format blends within 1/255 is composited in f32 and copied (see
    /// [`super::promote`]); [`FrameInfo::note`] says so.
    pub fn render_to_view(
        &self,
        ctx: &GpuContext,
        scene: Scene<'_>,
        tables: &mut TfTextures,
        target: TargetView<'_>,
        timer: Option<&GpuTimer>,
    ) -> Result<FrameInfo, RenderError> {
        self.render_impl(ctx, scene, tables, target, timer, true)
    }

    fn render_impl(
        &self,
        ctx: &GpuContext,
        scene: Scene<'_>,
        tables: &mut TfTextures,
        target: TargetView<'_>,
        timer: Option<&GpuTimer>,
        promote: bool,
    ) -> Result<FrameInfo, RenderError> {
        ctx.ensure_alive()?;
        let Scene {
            volume,
            camera,
            settings,
        } = scene;
        if let Some(why) = settings.mode.unavailable_for(settings.channel) {
            return Err(RenderError::Invalid(format!(
                "mode {} with channel {:?}: {why}",
                settings.mode.name(),
                settings.channel
            )));
        }
        // Projections and iso-surfaces need the whole ray in one
        // invocation: they run on the compute path whatever was asked.
        let rerouted;
        let mut mode_note = None;
        let chunked = volume.chunks.is_some() || volume.paged.is_some();
        let settings = if (settings.mode.needs_compute() || chunked)
            && settings.path == RenderPath::Raster
        {
            rerouted = RenderSettings {
                path: RenderPath::Compute,
                ..settings.clone()
            };
            mode_note = Some(if chunked {
                "a volume in chunks or streamed renders on the compute path (the slice path reads one texture)"
                    .to_string()
            } else {
                format!(
                    "{} renders on the compute path (the slice path only composites)",
                    settings.mode.name()
                )
            });
            &rerouted
        } else {
            settings
        };
        let TargetView {
            view: target,
            format,
            width,
            height,
        } = target;
        let (view, plan) = Self::plan(volume, camera, settings, width, height)?;
        if settings.channel == super::ChannelMode::Rgba
            && volume.source_channels == 4
            && !volume.premultiplied
        {
            log::debug!("colour volume not premultiplied before filtering (BC data)");
        }
        let preint = settings.classify == Classify::Preint && settings.channel.is_scalar();
        if preint && plan.count > 0 {
            tables.ensure_preint(ctx, plan.delta)?;
        }
        let (occupancy, empty) = self.occupancy(volume, tables, settings, &view, &plan);
        let stream = match &volume.paged {
            Some(p) => Some(Self::stream(
                ctx,
                p,
                volume,
                settings,
                &view,
                occupancy.as_ref(),
            )?),
            None => None,
        };
        let uniforms = FrameUniforms::new(&FrameInputs {
            view: &view,
            plan: &plan,
            settings,
            volume,
            domain: tables.tf.domain,
            table_size: tables.table_size,
            preint: tables.preint_params(),
            bricks: occupancy
                .as_ref()
                .and(volume.bricks.as_ref().map(|b| b.dims)),
        });
        let blend = if settings.path == RenderPath::Raster && promote {
            plan_blend(format, plan.count, ctx.caps.f32_blendable)
        } else {
            Blend::InTarget
        };
        let scratch = match &blend {
            Blend::Promote(_) => Some(Target::new(ctx, width, height, TargetFormat::Rgba32f)?),
            _ => None,
        };
        let note = match blend {
            Blend::InTarget => mode_note,
            Blend::Promote(m) => {
                log::debug!("{m}");
                Some(m)
            }
            Blend::Overflow(m) => {
                log::warn!("{m}");
                Some(m)
            }
        };
        let dev = &ctx.device;
        ctx.scoped("drawing the volume", || -> Result<(), RenderError> {
            let ubuf = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("frame"),
                contents: bytemuck::bytes_of(&uniforms),
                usage: wgpu::BufferUsages::UNIFORM,
            });
            let smp = sampler(ctx, settings);
            let bg0 = dev.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("volume frame"),
                layout: &self.layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: ubuf.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: wgpu::BindingResource::TextureView(&volume.view),
                    },
                    wgpu::BindGroupEntry {
                        binding: 2,
                        resource: wgpu::BindingResource::Sampler(&smp),
                    },
                    wgpu::BindGroupEntry {
                        binding: 3,
                        resource: wgpu::BindingResource::TextureView(&tables.pair_view),
                    },
                    wgpu::BindGroupEntry {
                        binding: 4,
                        resource: wgpu::BindingResource::TextureView(&tables.preint_view),
                    },
                    wgpu::BindGroupEntry {
                        binding: 5,
                        resource: tables.pair_buffer.as_entire_binding(),
                    },
                ],
            });
            let mut enc = dev.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("volume frame"),
            });
            match settings.path {
                RenderPath::Raster => {
                    let (blend_view, blend_format) = match &scratch {
                        Some(s) => (&s.view, TargetFormat::Rgba32f),
                        None => (target, format),
                    };
                    self.raster[idx(blend_format)].as_ref().ok_or_else(|| {
                        RenderError::Unsupported(
                            "this device cannot blend into an Rgba32Float target (no FLOAT32_BLENDABLE); use rgba16f".into(),
                        )
                    })?;
                    let pipe = &self.specialised_raster(ctx, blend_format, &uniforms);
                    let verts =
                        slice_triangles(&view, volume.half_extent, &plan, raster_margin(&view));
                    let vbuf = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some("slices"),
                        contents: if verts.is_empty() {
                            &[0u8; 12]
                        } else {
                            bytemuck::cast_slice(&verts)
                        },
                        usage: wgpu::BufferUsages::VERTEX,
                    });
                    let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                        label: Some("slices"),
                        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                            view: blend_view,
                            depth_slice: None,
                            resolve_target: None,
                            ops: wgpu::Operations {
                                load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                                store: wgpu::StoreOp::Store,
                            },
                        })],
                        depth_stencil_attachment: None,
                        timestamp_writes: timer.map(|t| wgpu::RenderPassTimestampWrites {
                            query_set: &t.query_set,
                            beginning_of_pass_write_index: Some(0),
                            end_of_pass_write_index: Some(1),
                        }),
                        occlusion_query_set: None,
                        multiview_mask: None,
                    });
                    if !verts.is_empty() {
                        pass.set_pipeline(pipe);
                        pass.set_bind_group(0, &bg0, &[]);
                        pass.set_vertex_buffer(0, vbuf.slice(..));
                        pass.draw(0..verts.len() as u32, 0..1);
                    }
                    drop(pass);
                    if let Some(s) = &scratch {
                        self.resolve.record(dev, &mut enc, &s.view, target, format);
                    }
                }
                RenderPath::Compute => {
                    let kit = &self.compute[idx(format)];
                    let l1 = &kit.output_layout;
                    let (pipe, bg2) = match (&volume.chunks, &volume.paged) {
                        (Some(c), _) => {
                            let (ck, p) = self.chunked_compute(ctx, format, c.views.len(), &uniforms);
                            (p, Some(ck.bind(dev, c)))
                        }
                        (None, Some(pv)) => {
                            let (ck, p) = self.chunked_compute(ctx, format, PAGED, &uniforms);
                            (p, Some(pv.bind(dev, &ck.chunk_layout)))
                        }
                        (None, None) => (
                            self.specialised_compute(ctx, kit, idx(format), &uniforms),
                            None,
                        ),
                    };
                    let pipe = &pipe;
                    let bbuf = self.brick_buffer(dev, occupancy.as_ref());
                    let bg1 = dev.create_bind_group(&wgpu::BindGroupDescriptor {
                        label: Some("compute output"),
                        layout: l1,
                        entries: &[
                            wgpu::BindGroupEntry {
                                binding: 0,
                                resource: wgpu::BindingResource::TextureView(target),
                            },
                            wgpu::BindGroupEntry {
                                binding: 1,
                                resource: bbuf.as_entire_binding(),
                            },
                        ],
                    });
                    let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                        label: Some("march"),
                        timestamp_writes: timer.map(|t| wgpu::ComputePassTimestampWrites {
                            query_set: &t.query_set,
                            beginning_of_pass_write_index: Some(0),
                            end_of_pass_write_index: Some(1),
                        }),
                    });
                    pass.set_pipeline(pipe);
                    pass.set_bind_group(0, &bg0, &[]);
                    pass.set_bind_group(1, &bg1, &[]);
                    if let Some(bg2) = &bg2 {
                        pass.set_bind_group(2, bg2, &[]);
                    }
                    pass.dispatch_workgroups(
                        width.div_ceil(self.workgroup[0]),
                        height.div_ceil(self.workgroup[1]),
                        1,
                    );
                }
            }
            if let Some(t) = timer {
                t.resolve(&mut enc);
            }
            ctx.queue.submit([enc.finish()]);
            Ok(())
        })??;
        Ok(FrameInfo {
            view,
            plan,
            empty_bricks: empty,
            stream,
            note,
        })
    }

    /// The storage buffer of brick flags for a frame: the cached one while
    /// the flags are the same memoised Arc, else a fresh upload (one flag
    /// when skipping is off; the shader then never reads it).
    fn brick_buffer(&self, dev: &wgpu::Device, occupancy: Option<&BrickFlags>) -> wgpu::Buffer {
        let mut cache = self.brick_buffer.lock().unwrap_or_else(|p| p.into_inner());
        if let Some((f, b)) = cache.as_ref() {
            let same = match occupancy {
                Some(o) => std::sync::Arc::ptr_eq(f, o),
                None => f.as_slice() == [1],
            };
            if same {
                return b.clone();
            }
        }
        let flags = occupancy
            .cloned()
            .unwrap_or_else(|| std::sync::Arc::new(vec![1u32]));
        let b = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("bricks"),
            contents: bytemuck::cast_slice(flags.as_slice()),
            usage: wgpu::BufferUsages::STORAGE,
        });
        *cache = Some((flags, b.clone()));
        b
    }

    /// Load what a streamed volume's frame needs: level 0 of every
    /// visible brick, or (the viewer) the level of about a pixel.
    fn stream(
        ctx: &GpuContext,
        p: &super::paging::PagedVolume,
        volume: &VolumeTexture,
        s: &RenderSettings,
        view: &View,
        occupancy: Option<&BrickFlags>,
    ) -> Result<super::paging::StreamStatus, RenderError> {
        let [lo, hi] = s.clip.unwrap_or([[0.0; 3], [1.0; 3]]);
        let clip = [
            [0, 1, 2].map(|a| lo[a].min(hi[a]).clamp(0.0, 1.0)),
            [0, 1, 2].map(|a| lo[a].max(hi[a]).clamp(0.0, 1.0)),
        ];
        let grid = volume.bricks.as_ref().map(|b| b.dims);
        let occupied = |l: [u32; 3], h: [u32; 3]| -> bool {
            let (Some(flags), Some(g)) = (occupancy, grid) else {
                return true;
            };
            let a = l.map(|v| v / BRICK);
            let b = [0, 1, 2].map(|i| h[i].div_ceil(BRICK).min(g[i]));
            (a[2]..b[2]).any(|z| {
                (a[1]..b[1])
                    .any(|y| (a[0]..b[0]).any(|x| flags[((z * g[1] + y) * g[0] + x) as usize] != 0))
            })
        };
        let wants = super::paging::wants(
            &p.layout.tree,
            view,
            volume.half_extent,
            clip,
            &occupied,
            p.full_resolution(),
        );
        p.update(ctx, &wants)
    }

    /// Brick flags for empty-space skipping, when it applies to this frame.
    fn occupancy(
        &self,
        volume: &VolumeTexture,
        tables: &TfTextures,
        s: &RenderSettings,
        view: &View,
        plan: &SlicePlan,
    ) -> (Option<BrickFlags>, Option<(usize, usize)>) {
        let Some(bricks) = volume.bricks.as_ref() else {
            return (None, None);
        };
        // A projection or an iso-surface sees values the transfer function
        // makes transparent, so only the composites may skip.
        let applies = s.skip_empty
            && s.path == RenderPath::Compute
            && matches!(s.mode, RenderMode::Composite | RenderMode::Shaded)
            && s.filter != Filter::Quadrilinear
            && s.tile == 0
            && s.address.iter().all(|a| *a == Address::Clamp);
        if !applies || plan.count == 0 {
            return (None, None);
        }
        // Longest slab (corner rays of a perspective view are oblique) in
        // texels, for how far a pre-integrated slab reaches.
        let cos_min = if view.ortho {
            1.0
        } else {
            let (_, d) = view.pixel_ray(0, 0);
            d.dot(view.forward).max(1e-3)
        };
        let reach = plan.delta / cos_min / volume.texel_world().max(1e-12);
        let ring = if s.classify == Classify::Preint && s.channel.is_scalar() {
            1 + (reach / BRICK as f64).ceil() as u32
        } else {
            1
        };
        let occ = bricks.occupancy(&tables.tf, s.channel, &s.mix, ring);
        let empty = occ.iter().filter(|b| **b == 0).count();
        let total = occ.len();
        // With nothing to skip the per-brick test is pure cost (measured on
        // an H100: 35 ms against 5 ms for a 512³ frame), so leave it out.
        if empty == 0 {
            return (None, Some((0, total)));
        }
        (Some(occ), Some((empty, total)))
    }
}
