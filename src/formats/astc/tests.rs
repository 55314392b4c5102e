//! The decoder against ARM's astcenc on the vectors of
//! `scripts/astc-fixtures.py` (tests/data/astc): random blocks, which reach
//! every mode the format has, and astcenc-encoded images with partial
//! blocks. astcenc made every expected byte.

use super::*;
use crate::formats::dds::tests::samples;
use crate::volume::SampleType;
use std::path::PathBuf;

fn dir() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/astc"))
}

#[derive(serde::Deserialize)]
struct Case {
    name: String,
    profile: String,
    block: [u32; 3],
    dims: [u32; 3],
}

#[derive(serde::Deserialize)]
struct Cases {
    cases: Vec<Case>,
}

/// Texels that differ, with the first few described.
fn compare(c: &Case, got: &Samples, want: &[u8]) -> (usize, Vec<String>) {
    let mut bad = 0;
    let mut first = Vec::new();
    let n = (c.dims[0] * c.dims[1] * c.dims[2]) as usize;
    for t in 0..n {
        let (g, w): (Vec<u16>, Vec<u16>) = match got {
            Samples::U8(v) => (
                v[t * 4..t * 4 + 4].iter().map(|&x| x as u16).collect(),
                want[t * 4..t * 4 + 4].iter().map(|&x| x as u16).collect(),
            ),
            Samples::F16(v) => (
                v[t * 4..t * 4 + 4].iter().map(|x| x.to_bits()).collect(),
                want[t * 8..t * 8 + 8]
                    .chunks_exact(2)
                    .map(|b| u16::from_le_bytes([b[0], b[1]]))
                    .collect(),
            ),
            _ => unreachable!("the decoder gives U8 or F16"),
        };
        let same = match got {
            Samples::F16(_) => g.iter().zip(&w).all(|(a, b)| {
                let (fa, fb) = (f16::from_bits(*a), f16::from_bits(*b));
                a == b || (fa.is_nan() && fb.is_nan())
            }),
            _ => g == w,
        };
        if !same {
            bad += 1;
            if first.len() < 4 {
                let d = c.dims;
                let (x, y, z) = (
                    t as u32 % d[0],
                    t as u32 / d[0] % d[1],
                    t as u32 / (d[0] * d[1]),
                );
                let blk = (z / c.block[2] * d[1].div_ceil(c.block[1]) + y / c.block[1])
                    * d[0].div_ceil(c.block[0])
                    + x / c.block[0];
                first.push(format!(
                    "texel ({x},{y},{z}) block {blk}: {g:?} vs astcenc {w:?}"
                ));
            }
        }
    }
    (bad, first)
}

#[test]
fn every_vector_decodes_as_astcenc_does() {
    let meta: Cases =
        serde_json::from_str(&std::fs::read_to_string(dir().join("cases.json")).unwrap()).unwrap();
    assert!(meta.cases.len() >= 20);
    let mut report = Vec::new();
    for c in &meta.cases {
        let blocks = std::fs::read(dir().join(format!("{}.blocks", c.name))).unwrap();
        let want = std::fs::read(dir().join(format!("{}.expected", c.name))).unwrap();
        let f = Footprint {
            block: c.block,
            srgb: c.profile == "srgb",
            hdr: c.profile == "hdr",
        };
        let dims = Dims::new(c.dims[0], c.dims[1], c.dims[2]);
        assert_eq!(f.level_bytes(dims), Some(blocks.len() as u64), "{}", c.name);
        let got = decode(f, &blocks, dims);
        let (bad, first) = compare(c, &got, &want);
        if bad > 0 {
            report.push(format!(
                "{}: {bad} texels differ; {}",
                c.name,
                first.join("; ")
            ));
        }
    }
    assert!(report.is_empty(), "{}", report.join("\n"));
}

/// Every footprint and profile, random blocks over images with partial
/// blocks on every axis: the decoder never panics and fills every texel.
#[test]
fn random_blocks_of_every_footprint_decode_without_panic() {
    let sizes = FOOTPRINTS_2D.iter().chain(&FOOTPRINTS_3D).copied();
    for (seed, block) in sizes.enumerate() {
        for (srgb, hdr) in [(false, false), (true, false), (false, true)] {
            let f = Footprint { block, srgb, hdr };
            let dims = Dims::new(2 * block[0] + 1, block[1] + 2, 2 * block[2] - 1);
            let n = f.level_bytes(dims).unwrap() as usize;
            let random = samples(
                SampleType::U8,
                n,
                seed as u32 * 3 + u32::from(srgb) + 2 * u32::from(hdr),
            );
            let out = decode(f, random.as_bytes(), dims);
            assert_eq!(out.len(), dims.voxel_count().unwrap() * 4, "{}", f.name());
        }
    }
}
