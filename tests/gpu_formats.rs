//! Uploads on lavapipe: BC blocks against their CPU decode, the fallbacks
//! for missing features, shrinking over the 3D limit, planes, and the
//! texels that slab-by-slab uploads leave in a texture.

mod gpu_common;
use gpu_common::*;
use volscope::render::upload::world_half_extent;
use volscope::render::{
    Camera, Filter, PlaneRenderer, PlaneSettings, PlaneView, PreparedVolume, RenderSettings,
    Target, TargetFormat, TfTextures, UploadOptions, VolumeTexture,
};
use volscope::tf::preset;
use volscope::volume::{BcFormat, Compressed, Dims, Samples, Volume};

fn filterable(f: wgpu::TextureFormat) -> bool {
    f.guaranteed_format_features(ctx().device.features())
        .flags
        .contains(wgpu::TextureFormatFeatureFlags::FILTERABLE)
}

/// A BC4 volume made with texpresso, slice by slice, with the CPU decode
/// in `levels` as loaders keep it.
fn bc4_volume(n: u32) -> Volume {
    let src = turbulence(n);
    let vals = src.data().to_f32(false);
    let fmt = texpresso::Format::Bc4;
    let (w, h) = (n as usize, n as usize);
    let mut blocks = Vec::new();
    let mut decoded = Vec::new();
    for z in 0..n as usize {
        let rgba: Vec<u8> = vals[z * w * h..(z + 1) * w * h]
            .iter()
            .flat_map(|v| {
                let b = (v * 255.0).round() as u8;
                [b, b, b, 255]
            })
            .collect();
        let mut out = vec![0u8; fmt.compressed_size(w, h)];
        fmt.compress(&rgba, w, h, texpresso::Params::default(), &mut out);
        let mut back = vec![0u8; w * h * 4];
        fmt.decompress(&out, w, h, &mut back);
        decoded.extend(back.chunks_exact(4).map(|p| p[0]));
        blocks.extend(out);
    }
    let mut v = Volume::new(Dims::new(n, n, n), 1, Samples::U8(decoded.into())).unwrap();
    v.normalized = true;
    v.compressed = Some(Compressed {
        format: BcFormat::Bc4 { signed: false },
        levels: vec![blocks],
    });
    v
}

#[test]
fn bc4_volume_via_upload_matches_cpu_decode() {
    let c = ctx();
    let v = bc4_volume(32);
    let tf = preset("hot").unwrap();
    let (cam, s) = (Camera::default(), RenderSettings::default());
    let direct = VolumeTexture::new(
        c,
        &v,
        UploadOptions {
            use_bc: true,
            ..Default::default()
        },
    )
    .unwrap();
    let decoded = VolumeTexture::new(c, &v, UploadOptions::default()).unwrap();
    assert_eq!(decoded.format, wgpu::TextureFormat::R8Unorm);
    if !c.caps.bc_3d {
        // Without 3D BC the blocks are not uploaded and the note says why.
        assert_eq!(direct.format, wgpu::TextureFormat::R8Unorm);
        assert!(
            direct.notes.iter().any(|n| n.contains("BC")),
            "{:?}",
            direct.notes
        );
        panic!("this adapter has no TEXTURE_COMPRESSION_BC_SLICED_3D; lavapipe should");
    }
    assert_eq!(direct.format, wgpu::TextureFormat::Bc4RUnorm);
    let a = render_texture(&direct, &tf, &cam, &s, 64, 64, TargetFormat::Rgba32f);
    let b = render_texture(&decoded, &tf, &cam, &s, 64, 64, TargetFormat::Rgba32f);
    assert!(mean_alpha(&a) > 0.01);
    // Both decodes approximate the palette ((7−i)·a0 + i·a1)/7 in 8 bits:
    // texpresso with integer arithmetic, lavapipe by decompressing to 8-bit
    // texels before filtering. Each is within 1/255 of the exact value, so
    // texels may differ by 2/255 (measured 4.5e-3 in the image).
    let (d, i) = max_diff(&a, &b);
    eprintln!("bc4 direct vs decoded: {d:e} at {i}");
    save_png(&out_dir().join("bc4_direct.png"), &a, 64, 64);
    assert!(d < 2.0 / 255.0, "{d}");
}

#[test]
fn f16_fallback_and_shrinking_match_the_reference() {
    let c = ctx();
    let v = sphere(32);
    let half = world_half_extent(&v);
    let tf = preset("grey").unwrap();
    let (cam, s) = (Camera::default(), RenderSettings::default());
    // No filterable f32: R16Float, and the reference reads the same halves.
    let caps = c.caps.without(wgpu::Features::FLOAT32_FILTERABLE);
    let p = PreparedVolume::new(&v, caps, 4096, &filterable, UploadOptions::default()).unwrap();
    assert_eq!(p.format, wgpu::TextureFormat::R16Float);
    let vt = VolumeTexture::from_prepared(c, &p, half).unwrap();
    let g = render_texture(&vt, &tf, &cam, &s, 64, 64, TargetFormat::Rgba32f);
    let r = render_cpu_prepared(&p, half, &tf, &cam, &s, 64, 64);
    let (d, _) = max_diff(&g, &r);
    assert!(d < 1e-4, "R16Float: {d}");
    // Over a (pretend) 3D limit of 16: shrunk 2x with a note; same box.
    let p = PreparedVolume::new(&v, c.caps, 16, &filterable, UploadOptions::default()).unwrap();
    assert_eq!(p.dims, Dims::new(16, 16, 16));
    assert!(p.notes.iter().any(|n| n.contains("2.00x")), "{:?}", p.notes);
    let vt = VolumeTexture::from_prepared(c, &p, half).unwrap();
    let g = render_texture(&vt, &tf, &cam, &s, 64, 64, TargetFormat::Rgba32f);
    let r = render_cpu_prepared(&p, half, &tf, &cam, &s, 64, 64);
    let (d, _) = max_diff(&g, &r);
    assert!(mean_alpha(&g) > 0.01);
    assert!(d < 1e-4, "shrunk: {d}");
}

#[test]
fn planes_show_the_voxels() {
    let c = ctx();
    let n = 16u32;
    let v = volscope::volume::Volume::new(
        Dims::new(n, n, n),
        1,
        Samples::F32((0..n * n * n).map(|i| (i % 97) as f32 / 96.0).collect()),
    )
    .unwrap();
    let vt = VolumeTexture::new(c, &v, UploadOptions::default()).unwrap();
    let tf = preset("grey").unwrap();
    let tables = TfTextures::new(c, &tf).unwrap();
    let pr = PlaneRenderer::new(c).unwrap();
    let target = Target::new(c, n, n, TargetFormat::Rgba32f).unwrap();
    let value = |i: u32, j: u32, k: u32| ((k * n * n + j * n + i) % 97) as f32 / 96.0;
    for (axis, window) in [(2usize, None), (0, Some([0.25f32, 0.75])), (1, None)] {
        let index = 5;
        pr.render(
            c,
            &vt,
            &tables,
            PlaneView { axis, index },
            &PlaneSettings {
                filter: Filter::Nearest,
                address: [volscope::render::Address::Clamp; 3],
                tile: 0,
                channel: volscope::render::ChannelMode::R,
                window,
                mix: Default::default(),
            },
            &target,
        )
        .unwrap();
        let px = volscope::render::read_target(c, &target).unwrap();
        for y in 0..n {
            for x in 0..n {
                let (u, w) = (x, n - 1 - y);
                let val = match axis {
                    2 => value(u, w, index),
                    0 => value(index, u, w),
                    _ => value(u, index, w),
                };
                let want = match window {
                    Some([lo, hi]) => ((val - lo) / (hi - lo)).clamp(0.0, 1.0),
                    None => val,
                };
                let got = px[(y * n + x) as usize];
                assert!(
                    (got[0] - want).abs() < 1e-5,
                    "axis {axis} ({x},{y}): {} vs {want}",
                    got[0]
                );
                assert_eq!(got[3], 1.0);
            }
        }
    }
    // Out of range is an error naming the valid range.
    let e = pr
        .render(
            c,
            &vt,
            &tables,
            PlaneView { axis: 2, index: 16 },
            &PlaneSettings {
                filter: Filter::Nearest,
                address: [volscope::render::Address::Clamp; 3],
                tile: 0,
                channel: volscope::render::ChannelMode::R,
                window: None,
                mix: Default::default(),
            },
            &target,
        )
        .unwrap_err();
    assert!(e.to_string().contains("0 to 15"), "{e}");
}

/// The bytes of mip level `mip` of a 3D `texture` of `format`, `size`
/// texels at that level, block rows packed tight as uploads read them.
fn read_texture(tex: &wgpu::Texture, mip: u32, size: [u32; 3]) -> Vec<u8> {
    let c = ctx();
    let format = tex.format();
    let (bw, bh) = format.block_dimensions();
    let bb = format.block_copy_size(None).unwrap() as usize;
    let (cols, rows) = (size[0].div_ceil(bw), size[1].div_ceil(bh));
    let tight = cols as usize * bb;
    let padded = tight.div_ceil(256) * 256;
    let buf = c.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("texture readback"),
        size: (padded * rows as usize * size[2] as usize) as u64,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut enc = c.device.create_command_encoder(&Default::default());
    enc.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture: tex,
            mip_level: mip,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: &buf,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded as u32),
                rows_per_image: Some(rows),
            },
        },
        wgpu::Extent3d {
            width: cols * bw,
            height: rows * bh,
            depth_or_array_layers: size[2],
        },
    );
    c.queue.submit([enc.finish()]);
    let slice = buf.slice(..);
    volscope::render::readback::map_read(c, &slice).unwrap();
    let view = slice.get_mapped_range().unwrap();
    view.chunks_exact(padded)
        .flat_map(|r| &r[..tight])
        .copied()
        .collect()
}

/// A 3D texture for the slab tests.
fn texture_3d(format: wgpu::TextureFormat, size: [u32; 3], mips: u32) -> wgpu::Texture {
    ctx().device.create_texture(&wgpu::TextureDescriptor {
        label: Some("slab test"),
        size: wgpu::Extent3d {
            width: size[0],
            height: size[1],
            depth_or_array_layers: size[2],
        },
        mip_level_count: mips,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D3,
        format,
        usage: wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_DST
            | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    })
}

/// Writing a level in slabs (whole slices, rows within a slice, flushed
/// as the budget fills) gives the texture one write gives, byte for byte,
/// and so does a strided box of a larger level (as chunks are cut).
#[test]
fn slab_uploads_match_one_write() {
    use volscope::render::staging::{write_box, BoxSource, StagingBudget};
    let c = ctx();
    // Rg8: 74-byte rows, not a multiple of the 256-byte copy alignment.
    let (format, tb) = (wgpu::TextureFormat::Rg8Unorm, 2usize);
    let size = [37u32, 29, 11];
    let bytes: Vec<u8> = (0..size.iter().product::<u32>() as usize * tb)
        .map(|i| (i * 31 + i / 97) as u8)
        .collect();
    let row = size[0] as usize * tb;
    let whole = texture_3d(format, size, 1);
    c.queue.write_texture(
        whole.as_image_copy(),
        &bytes,
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(row as u32),
            rows_per_image: Some(size[1]),
        },
        wgpu::Extent3d {
            width: size[0],
            height: size[1],
            depth_or_array_layers: size[2],
        },
    );
    c.flush_uploads();
    let want = read_texture(&whole, 0, size);
    assert_eq!(want, bytes);
    let src = BoxSource {
        bytes: &bytes,
        row_stride: row,
        rows_per_image: size[1],
    };
    // Five rows per slab (rows within a slice), then three slices per slab
    // (a remainder of two), each with a budget that flushes every few.
    for (slab, limit) in [(5 * row, 1000), (3 * row * size[1] as usize, 5000)] {
        let tex = texture_3d(format, size, 1);
        let mut budget = StagingBudget::with_limit(c, limit);
        let dst = level0(&tex, size, tb);
        write_box(c, &mut budget, src, dst, slab);
        budget.finish();
        assert!(read_texture(&tex, 0, size) == want, "slabs of {slab} bytes");
    }
    // A box from (5, 3, 2) of 20 × 17 × 6 texels, in slabs of 4 rows.
    let (at, part) = ([5usize, 3, 2], [20u32, 17, 6]);
    let first = (at[2] * size[1] as usize + at[1]) * row + at[0] * tb;
    let tex = texture_3d(format, part, 1);
    let mut budget = StagingBudget::with_limit(c, 700);
    let dst = level0(&tex, part, tb);
    let boxed = BoxSource {
        bytes: &bytes[first..],
        ..src
    };
    write_box(c, &mut budget, boxed, dst, 4 * part[0] as usize * tb);
    budget.finish();
    let mut cut = Vec::new();
    for z in 0..part[2] as usize {
        for y in 0..part[1] as usize {
            let o = first + (z * size[1] as usize + y) * row;
            cut.extend_from_slice(&bytes[o..o + part[0] as usize * tb]);
        }
    }
    assert!(read_texture(&tex, 0, part) == cut, "the strided box");
}

/// Every level written by an upload holds the prepared bytes: CPU-built
/// mips down to 1³, and BC blocks in block rows.
#[test]
fn uploaded_levels_hold_the_prepared_bytes() {
    let c = ctx();
    let mips = UploadOptions {
        mips: true,
        ..Default::default()
    };
    let v = sphere(24);
    let p = PreparedVolume::new(&v, c.caps, 4096, &filterable, mips).unwrap();
    assert!(p.levels.len() > 3);
    let bc = PreparedVolume::for_context(
        &bc4_volume(32),
        c,
        UploadOptions {
            use_bc: true,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(bc.bc.is_some(), "{:?}", bc.notes);
    for p in [p, bc] {
        let d = p.dims;
        let tex = texture_3d(p.format, [d.w, d.h, d.d], p.levels.len() as u32);
        p.write_levels(c, &tex, None).unwrap();
        for (l, want) in p.levels.iter().enumerate() {
            let d = p.level_dims(l);
            let got = read_texture(&tex, l as u32, [d.w, d.h, d.d]);
            assert!(&got == want, "{:?} level {l} ({d})", p.format);
        }
    }
}

/// All of level 0 of `texture`: `blocks` texels of `tb` bytes each.
fn level0(
    texture: &wgpu::Texture,
    blocks: [u32; 3],
    tb: usize,
) -> volscope::render::staging::BoxTarget<'_> {
    volscope::render::staging::BoxTarget {
        texture,
        mip: 0,
        origin: [0; 3],
        blocks,
        block_dims: (1, 1),
        block_bytes: tb,
    }
}
