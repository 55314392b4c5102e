//! Uploads on lavapipe: BC blocks against their CPU decode, the fallbacks
//! for missing features, shrinking over the 3D limit, and planes.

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
