//! Offscreen targets, reading them back, and turning linear premultiplied
//! RGBA into 8-bit sRGB for PNG.

use super::{GpuContext, RenderError, TargetFormat};
use half::f16;

/// An offscreen colour target that both paths can write (render attachment
/// for raster, storage for compute) and that can be copied out.
#[derive(Debug)]
pub struct Target {
    /// The texture.
    pub texture: wgpu::Texture,
    /// Its view.
    pub view: wgpu::TextureView,
    /// Format.
    pub format: TargetFormat,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
}

impl Target {
    /// Create a `width`×`height` target.
    pub fn new(
        ctx: &GpuContext,
        width: u32,
        height: u32,
        format: TargetFormat,
    ) -> Result<Self, RenderError> {
        let max = ctx.limits.max_texture_dimension_2d;
        if width == 0 || height == 0 || width > max || height > max {
            return Err(RenderError::Invalid(format!(
                "image {width}x{height}: each side must be 1 to {max} on this device"
            )));
        }
        let texture = ctx.scoped("creating the render target", || {
            ctx.device.create_texture(&wgpu::TextureDescriptor {
                label: Some("volume target"),
                size: wgpu::Extent3d {
                    width,
                    height,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: format.wgpu(),
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::STORAGE_BINDING
                    | wgpu::TextureUsages::TEXTURE_BINDING
                    | wgpu::TextureUsages::COPY_SRC,
                view_formats: &[],
            })
        })?;
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        Ok(Self {
            texture,
            view,
            format,
            width,
            height,
        })
    }
}

/// Read a target back as linear premultiplied RGBA f32, row 0 at the top.
pub fn read_target(ctx: &GpuContext, t: &Target) -> Result<Vec<[f32; 4]>, RenderError> {
    let bpp: u32 = match t.format {
        TargetFormat::Rgba8 => 4,
        TargetFormat::Rgba16f => 8,
        TargetFormat::Rgba32f => 16,
    };
    let row = (t.width * bpp).div_ceil(256) * 256;
    let size = row as u64 * t.height as u64;
    let buf = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    ctx.scoped("copying the frame out", || {
        let mut enc = ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("readback"),
            });
        enc.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &t.texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &buf,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(row),
                    rows_per_image: Some(t.height),
                },
            },
            wgpu::Extent3d {
                width: t.width,
                height: t.height,
                depth_or_array_layers: 1,
            },
        );
        ctx.queue.submit([enc.finish()]);
    })?;
    let slice = buf.slice(..);
    map_read(ctx, &slice)?;
    let mut out = Vec::with_capacity((t.width * t.height) as usize);
    {
        let view = slice
            .get_mapped_range()
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        for y in 0..t.height as usize {
            let r = &view[y * row as usize..][..(t.width * bpp) as usize];
            for px in r.chunks_exact(bpp as usize) {
                out.push(match t.format {
                    TargetFormat::Rgba8 => [0, 1, 2, 3].map(|c| px[c] as f32 / 255.0),
                    TargetFormat::Rgba16f => [0, 1, 2, 3].map(|c| {
                        f16::from_bits(u16::from_le_bytes([px[2 * c], px[2 * c + 1]])).to_f32()
                    }),
                    TargetFormat::Rgba32f => [0, 1, 2, 3].map(|c| {
                        f32::from_le_bytes([px[4 * c], px[4 * c + 1], px[4 * c + 2], px[4 * c + 3]])
                    }),
                });
            }
        }
    }
    buf.unmap();
    Ok(out)
}

/// Map a buffer slice for reading and wait until it is mapped. The map
/// callback may run on whichever thread polls the device, so keep polling
/// until it has reported (bounded: lavapipe can be slow, not endless).
pub fn map_read(ctx: &GpuContext, slice: &wgpu::BufferSlice<'_>) -> Result<(), RenderError> {
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    let start = std::time::Instant::now();
    loop {
        ctx.wait()?;
        match rx.try_recv() {
            Ok(Ok(())) => return Ok(()),
            Ok(Err(e)) => {
                ctx.check_lost()?;
                return Err(RenderError::Readback(e.to_string()));
            }
            Err(std::sync::mpsc::TryRecvError::Disconnected) => {
                ctx.check_lost()?;
                return Err(RenderError::Readback("the map request was dropped".into()));
            }
            Err(std::sync::mpsc::TryRecvError::Empty) => {
                if start.elapsed() > super::context::FRAME_TIMEOUT {
                    return Err(RenderError::Readback(format!(
                        "the GPU did not finish the frame within {} s",
                        super::context::FRAME_TIMEOUT.as_secs()
                    )));
                }
                std::thread::sleep(std::time::Duration::from_millis(1));
            }
        }
    }
}

/// sRGB encode of a linear value in [0, 1].
pub fn linear_to_srgb(c: f32) -> f32 {
    let c = if c.is_nan() { 0.0 } else { c.clamp(0.0, 1.0) };
    if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// Composite premultiplied linear pixels over an opaque linear background
/// and encode as 8-bit sRGB RGB (the one sRGB encode of the pipeline).
pub fn to_srgb8(pixels: &[[f32; 4]], background: [f32; 3]) -> Vec<u8> {
    let mut out = Vec::with_capacity(pixels.len() * 3);
    for p in pixels {
        let a = if p[3].is_nan() {
            0.0
        } else {
            p[3].clamp(0.0, 1.0)
        };
        for c in 0..3 {
            let v = p[c] + (1.0 - a) * background[c];
            out.push((linear_to_srgb(v) * 255.0 + 0.5) as u8);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_srgb_encode_over_the_background() {
        assert_eq!(linear_to_srgb(0.0), 0.0);
        assert!((linear_to_srgb(1.0) - 1.0).abs() < 1e-6);
        // Linear 0.5 is sRGB 188; 0.0031308 is the knee.
        assert_eq!(to_srgb8(&[[0.5, 0.5, 0.5, 1.0]], [0.0; 3]), vec![188; 3]);
        // Half-transparent black over white: 0.5 linear.
        assert_eq!(to_srgb8(&[[0.0, 0.0, 0.0, 0.5]], [1.0; 3]), vec![188; 3]);
        // NaN and out-of-range values do not wrap.
        assert_eq!(
            to_srgb8(&[[f32::NAN, 2.0, -1.0, f32::NAN]], [0.0; 3]),
            vec![0, 255, 0]
        );
    }
}
