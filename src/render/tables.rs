//! Transfer-function tables on the GPU: the 1D table (always) and the
//! pre-integration table for the current slab length (rebuilt when the
//! slab length changes). Both are Rgba32Float read with `textureLoad`, so
//! they need no filterable-float feature.

use super::{GpuContext, RenderError};
use crate::tf::{self, TransferFunction};
use wgpu::util::DeviceExt;

/// The tables of one transfer function.
#[derive(Debug)]
pub struct TfTextures {
    /// The function they were built from.
    pub tf: TransferFunction,
    /// 1D table texture view (Rgba32Float: the plane pass reads it).
    pub table_view: wgpu::TextureView,
    /// The same table as pairs for the volume passes: texel i holds entries
    /// i and i + 1 as eight f16 (Rgba32Uint), so a lookup is one fetch and
    /// a mix. Two fetches from the f32 table were two thirds of an H100's
    /// frame (`volscope perf --ablate`); f16 keeps entries to 2⁻¹¹
    /// relative, 0.12 LSB of colour.
    pub pair_view: wgpu::TextureView,
    /// The same pairs in a storage buffer, for a march that reads the table
    /// through the load path instead of the texture unit.
    pub pair_buffer: wgpu::Buffer,
    /// 1D entries.
    pub table_size: u32,
    /// The 1D table as the volume passes read it, f16-rounded (for the CPU
    /// twin, which must read what the GPU reads; the f64 reference bakes
    /// its own).
    pub table: Vec<[f32; 4]>,
    /// Pre-integration table view (1×1 until one is built).
    pub preint_view: wgpu::TextureView,
    /// The pre-integration table as uploaded, if built.
    pub preint: Option<tf::PreintTable>,
    /// Side of the pre-integration table to build.
    pub preint_size: usize,
}

/// `v` as the f16 pair table holds it (see [`pair_table`]).
pub fn as_f16(v: f32) -> f32 {
    half::f16::from_f32(v.clamp(-65504.0, 65504.0)).to_f32()
}

/// Entries i and i + 1 of `table` as f16 pairs (see `pair_view`). Values
/// past f16's range are clamped to its largest finite value: an extinction
/// of 65504 per voxel is opaque within 0.001 voxels, and infinity would
/// turn a zero-length slab's τΔ into NaN.
pub fn pair_table(table: &[[f32; 4]]) -> Vec<[u32; 4]> {
    let f = |v: f32| half::f16::from_f32(v.clamp(-65504.0, 65504.0)).to_bits() as u32;
    let h = |a: f32, b: f32| f(a) | f(b) << 16;
    (0..table.len())
        .map(|i| {
            let a = table[i];
            let b = table[(i + 1).min(table.len() - 1)];
            [h(a[0], a[1]), h(a[2], a[3]), h(b[0], b[1]), h(b[2], b[3])]
        })
        .collect()
}

fn texture(
    ctx: &GpuContext,
    label: &'static str,
    dim: wgpu::TextureDimension,
    w: u32,
    h: u32,
    data: &[[f32; 4]],
) -> Result<wgpu::TextureView, RenderError> {
    texture_of(
        ctx,
        label,
        dim,
        [w, h],
        wgpu::TextureFormat::Rgba32Float,
        bytemuck::cast_slice(data),
    )
}

fn texture_of(
    ctx: &GpuContext,
    label: &'static str,
    dim: wgpu::TextureDimension,
    [w, h]: [u32; 2],
    format: wgpu::TextureFormat,
    data: &[u8],
) -> Result<wgpu::TextureView, RenderError> {
    ctx.scoped("uploading a transfer-function table", || {
        let t = ctx.device.create_texture(&wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: dim,
            format,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        ctx.queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &t,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            data,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(w * 16),
                rows_per_image: Some(h),
            },
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
        t.create_view(&wgpu::TextureViewDescriptor::default())
    })
}

impl TfTextures {
    /// Bake and upload the 1D table of `tf`.
    pub fn new(ctx: &GpuContext, tf: &TransferFunction) -> Result<Self, RenderError> {
        let max1 = ctx.limits.max_texture_dimension_1d as usize;
        let n = tf::DEFAULT_TABLE_SIZE.min(max1).max(2);
        let table = tf::bake_1d(tf, n);
        let table_view = texture(
            ctx,
            "tf 1d",
            wgpu::TextureDimension::D1,
            n as u32,
            1,
            &table,
        )?;
        let pairs = pair_table(&table);
        let pair_view = texture_of(
            ctx,
            "tf 1d pairs",
            wgpu::TextureDimension::D1,
            [n as u32, 1],
            wgpu::TextureFormat::Rgba32Uint,
            bytemuck::cast_slice(&pairs),
        )?;
        let pair_buffer = ctx.scoped("uploading a transfer-function table", || {
            ctx.device
                .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("tf 1d pairs"),
                    contents: bytemuck::cast_slice(&pairs),
                    usage: wgpu::BufferUsages::STORAGE,
                })
        })?;
        let preint_view = texture(
            ctx,
            "preint (empty)",
            wgpu::TextureDimension::D2,
            1,
            1,
            &[[0.0; 4]],
        )?;
        let max2 = ctx.limits.max_texture_dimension_2d as usize;
        let table = table.iter().map(|e| e.map(as_f16)).collect();
        Ok(Self {
            tf: tf.clone(),
            table_view,
            pair_view,
            pair_buffer,
            table_size: n as u32,
            table,
            preint_view,
            preint: None,
            preint_size: tf::DEFAULT_PREINT_SIZE.min(max2).max(2),
        })
    }

    /// Make sure the pre-integration table is for slabs of `delta` voxels
    /// (rebuilt on the CPU, O(R²), when it is not).
    pub fn ensure_preint(&mut self, ctx: &GpuContext, delta: f64) -> Result<(), RenderError> {
        let close = |t: &tf::PreintTable| (t.delta - delta).abs() <= 1e-9 * delta.abs().max(1e-9);
        if self.preint.as_ref().is_some_and(close) {
            return Ok(());
        }
        let t = tf::preintegrate(&self.tf, self.preint_size, delta);
        self.preint_view = texture(
            ctx,
            "preint",
            wgpu::TextureDimension::D2,
            t.size as u32,
            t.size as u32,
            &t.data,
        )?;
        self.preint = Some(t);
        Ok(())
    }

    /// (side, slab length) of the current pre-integration table, or (1, 0).
    pub fn preint_params(&self) -> (u32, f64) {
        self.preint
            .as_ref()
            .map_or((1, 0.0), |t| (t.size as u32, t.delta))
    }
}
