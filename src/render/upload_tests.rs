use super::*;
use crate::render::Caps;
use crate::volume::{Grid, SampleType};
use crate::volume::{Samples, Volume};
use half::f16;

fn all_filterable(_: wgpu::TextureFormat) -> bool {
    true
}

fn full_caps() -> Caps {
    Caps {
        bc: true,
        bc_3d: true,
        f32_filterable: true,
        f32_blendable: true,
        norm16: true,
        timestamp: true,
    }
}

fn vol(ty: SampleType, ch: u8, normalized: bool) -> Volume {
    let d = Dims::new(5, 3, 2);
    let n = 30 * ch as usize;
    let s = match ty {
        SampleType::U8 => Samples::U8((0..n).map(|i| (i * 7) as u8).collect()),
        SampleType::I8 => Samples::I8((0..n).map(|i| (i as i32 * 7 - 100) as i8).collect()),
        SampleType::U16 => Samples::U16((0..n).map(|i| (i * 999) as u16).collect()),
        SampleType::I16 => Samples::I16((0..n).map(|i| (i as i16) * 40 - 1024).collect()),
        SampleType::F16 => Samples::F16((0..n).map(|i| f16::from_f32(i as f32 * 0.1)).collect()),
        SampleType::F32 => Samples::F32((0..n).map(|i| i as f32 * 0.1 - 1.0).collect()),
    };
    let mut v = Volume::with_levels(Grid::unit(d), ch, vec![s]).unwrap();
    v.normalized = normalized;
    v
}

#[test]
fn formats_per_type_and_channels() {
    use wgpu::TextureFormat as F;
    let o = UploadOptions::default();
    let caps = full_caps();
    let cases = [
        (SampleType::U8, 1, true, F::R8Unorm),
        (SampleType::U8, 2, true, F::Rg8Unorm),
        (SampleType::U8, 3, true, F::Rgba8Unorm),
        (SampleType::I8, 1, true, F::R8Snorm),
        (SampleType::U16, 1, true, F::R16Unorm),
        (SampleType::I16, 1, false, F::R32Float),
        (SampleType::F16, 4, true, F::Rgba16Float),
        (SampleType::F32, 1, true, F::R32Float),
    ];
    for (ty, ch, norm, want) in cases {
        let p = PreparedVolume::new(&vol(ty, ch, norm), caps, 2048, &all_filterable, o).unwrap();
        assert_eq!(p.format, want, "{ty:?} {ch}");
    }
    // Fallbacks.
    let weak = caps
        .without(wgpu::Features::FLOAT32_FILTERABLE | wgpu::Features::TEXTURE_FORMAT_16BIT_NORM);
    let p = PreparedVolume::new(
        &vol(SampleType::F32, 1, true),
        weak,
        2048,
        &all_filterable,
        o,
    )
    .unwrap();
    assert_eq!(p.format, F::R16Float);
    let p = PreparedVolume::new(
        &vol(SampleType::U16, 1, true),
        weak,
        2048,
        &all_filterable,
        o,
    )
    .unwrap();
    assert_eq!(p.format, F::R16Float);
    assert!(!p.notes.is_empty());
}

#[test]
fn texels_are_the_shader_values() {
    let o = UploadOptions::default();
    let v = vol(SampleType::I16, 1, false);
    let p = PreparedVolume::new(&v, full_caps(), 2048, &all_filterable, o).unwrap();
    let t = p.texels_f32(0).unwrap();
    assert_eq!(t[0], -1024.0);
    assert_eq!(t[29], 29.0 * 40.0 - 1024.0);
    // Padding a third channel gives alpha 1.
    let v = vol(SampleType::U8, 3, true);
    let p = PreparedVolume::new(&v, full_caps(), 2048, &all_filterable, o).unwrap();
    let t = p.texels_f32(0).unwrap();
    assert_eq!(t.len(), 30 * 4);
    assert_eq!(t[3], 1.0);
    assert_eq!(t[1], 7.0 / 255.0);
}

#[test]
fn premultiply_and_mips_and_shrinking() {
    let v = vol(SampleType::U8, 4, true);
    let o = UploadOptions {
        premultiply: true,
        mips: true,
        use_bc: false,
    };
    let p = PreparedVolume::new(&v, full_caps(), 2048, &all_filterable, o).unwrap();
    assert_eq!(p.format, wgpu::TextureFormat::Rgba16Float);
    assert_eq!(p.levels.len(), 3); // 5x3x2, 2x1x1, 1x1x1
    let t = p.texels_f32(0).unwrap();
    let a = 21.0 / 255.0;
    assert!((t[0] - 0.0).abs() < 1e-3 && (t[1] - 7.0 / 255.0 * a).abs() < 1e-3);
    // Over the limit: shrunk with a note saying by how much.
    let p = PreparedVolume::new(
        &vol(SampleType::F32, 1, true),
        full_caps(),
        2,
        &all_filterable,
        UploadOptions::default(),
    )
    .unwrap();
    assert_eq!(p.dims, Dims::new(2, 2, 2));
    assert!(p.notes.iter().any(|n| n.contains("2.50x")), "{:?}", p.notes);
}
