use super::*;
use crate::volume::{Frame, SampleType, Samples};
use std::io::Write;
use std::path::PathBuf;

/// Says whether an error is the one a hostile case expects.
type Check = fn(&FormatError) -> bool;

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data")).join(name)
}

/// A file from the shared real-data folder, or None (with a note) in a
/// checkout that does not have it.
fn real(name: &str) -> Option<PathBuf> {
    let dir = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/data/nifti"));
    if !dir.is_dir() {
        eprintln!(
            "skipping: {} is missing (real NIfTI files live outside a user checkout)",
            dir.display()
        );
        return None;
    }
    Some(dir.join(name))
}

fn load(p: &Path) -> Result<Volume> {
    NiftiLoader.load(p, &LoadOptions::default())
}

fn load_frame(p: &Path, frame: usize) -> Result<Volume> {
    let opts = LoadOptions {
        frame,
        ..Default::default()
    };
    NiftiLoader.load(p, &opts)
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-4 * b.abs().max(1.0)
}

#[test]
fn anatomical_big_endian_int16() {
    let Some(p) = real("anatomical.nii") else {
        return;
    };
    let v = load(&p).unwrap();
    assert_eq!(v.dims(), Dims::new(33, 41, 25));
    assert_eq!(v.sample_type(), SampleType::I16);
    assert_eq!(v.grid.spacing, [2.0, 2.0, 2.0]);
    assert_eq!(v.grid.origin, [32.0, -40.0, -16.0]);
    assert!(!v.normalized);
    // Values read with nibabel 5.5.0.
    assert_eq!(v.value(1, 2, 1, 0), 5215.0);
    assert_eq!(v.value(32, 40, 24, 0), 2971.0);
    assert!(v.warnings.is_empty(), "{:?}", v.warnings);
}

#[test]
fn functional_4d_with_slope_picks_a_frame() {
    let Some(p) = real("functional.nii") else {
        return;
    };
    let v = load(&p).unwrap();
    assert_eq!(v.dims(), Dims::new(17, 21, 3));
    assert_eq!(v.grid.spacing, [4.0, 4.0, 8.0]);
    // int16 with scl_slope 0.0754 and scl_inter 3100.76: physical f32 values.
    assert_eq!(v.sample_type(), SampleType::F32);
    assert!(close(v.value(1, 2, 1, 0) as f64, 3524.096440434456));
    assert_eq!(
        v.warnings,
        ["4D file with 20 volumes; showing volume 0 (choose with --frame)"]
    );
    let v1 = load_frame(&p, 1).unwrap();
    assert!(close(v1.value(1, 2, 1, 0) as f64, 3548.226670384407));
    let e = load_frame(&p, 20).unwrap_err();
    assert!(
        matches!(&e, FormatError::Invalid(m) if m.contains("20 volumes")),
        "{e}"
    );
}

#[test]
fn example4d_gzip() {
    let Some(p) = real("example4d.nii.gz") else {
        return;
    };
    let v = load_frame(&p, 1).unwrap();
    assert_eq!(v.dims(), Dims::new(128, 96, 24));
    assert_eq!(v.sample_type(), SampleType::I16);
    assert!(close(v.grid.spacing[2], 2.2));
    assert_eq!(v.value(64, 48, 12, 0), 266.0);
    assert_eq!(load(&p).unwrap().value(64, 48, 12, 0), 265.0);
}

#[test]
fn nifti2_header_read_by_hand() {
    let Some(p) = real("example_nifti2.nii.gz") else {
        return;
    };
    let v = load(&p).unwrap();
    assert_eq!(v.format, "nifti2");
    assert_eq!(v.dims(), Dims::new(32, 20, 12));
    assert_eq!(v.sample_type(), SampleType::I16);
    assert_eq!(v.value(1, 2, 1, 0), 332.0);
    assert_eq!(v.value(10, 5, 3, 0), 399.0);
    assert!(close(v.grid.origin[0], 117.8551025390625));
    assert!(close(v.grid.origin[2], -7.248798370361328));
    assert_eq!(load_frame(&p, 1).unwrap().value(10, 5, 3, 0), 421.0);
}

#[test]
fn resampled_float_big_endian_with_nan() {
    let Some(p) = real("resampled_anat_moved.nii") else {
        return;
    };
    let v = load(&p).unwrap();
    assert_eq!(v.dims(), Dims::new(17, 21, 3));
    assert_eq!(v.sample_type(), SampleType::F32);
    assert_eq!(v.grid.spacing, [4.0, 4.0, 8.0]);
    assert_eq!(v.stats()[0].nan, 153);
    assert!(close(v.value(1, 2, 1, 0) as f64, 1843.4462));
}

#[test]
fn standard_gz_through_the_registry() {
    let Some(p) = real("standard.nii.gz") else {
        return;
    };
    let v = crate::formats::load(&p, &LoadOptions::default()).unwrap();
    assert_eq!(v.format, "nifti");
    assert_eq!(v.dims(), Dims::new(4, 5, 7));
    assert_eq!(v.sample_type(), SampleType::U8);
    assert_eq!(v.grid.spacing, [1.0, 3.0, 2.0]);
    assert_eq!(v.value(0, 0, 0, 0), 0.0);
    assert_eq!(v.value(1, 0, 0, 0), 255.0);
    assert_eq!(v.value(0, 1, 0, 0), 255.0);
    assert_eq!(v.value(3, 4, 6, 0), 255.0);
}

fn pattern(i: u32, j: u32, k: u32) -> f32 {
    (i + 10 * j + 100 * k) as f32
}

fn check<F: Fn(f32) -> f32>(v: &Volume, f: F) {
    assert_eq!(v.dims(), Dims::new(5, 4, 3));
    for k in 0..3 {
        for j in 0..4 {
            for i in 0..5 {
                assert_eq!(v.value(i, j, k, 0), f(pattern(i, j, k)), "({i},{j},{k})");
            }
        }
    }
}

#[test]
fn nibabel_scl_slope_gives_physical_values() {
    let v = load(&fixture("nifti1_i16_slope.nii")).unwrap();
    assert_eq!(v.sample_type(), SampleType::F32);
    assert_eq!(v.grid.spacing, [1.5, 2.0, 2.5]);
    assert_eq!(v.grid.origin, [-5.0, 6.0, 7.0]);
    check(&v, |p| 0.5 * p - 10.0);
    assert_eq!(v.value(1, 2, 1, 0), 50.5);
}

#[test]
fn nibabel_nifti2_uint8() {
    let v = load(&fixture("nifti2_u8.nii")).unwrap();
    assert_eq!(v.format, "nifti2");
    assert_eq!(v.sample_type(), SampleType::U8);
    assert!(!v.normalized);
    assert_eq!(v.grid.spacing, [1.5, 2.0, 2.5]);
    assert_eq!(v.grid.origin, [-5.0, 6.0, 7.0]);
    check(&v, |p| p);
}

#[test]
fn nibabel_4d_gzip_frames() {
    let p = fixture("nifti1_f32_4d.nii.gz");
    let v = load_frame(&p, 2).unwrap();
    assert_eq!(v.sample_type(), SampleType::F32);
    check(&v, |p| p + 2000.0);
    assert!(v.warnings[0].contains("3 volumes; showing volume 2"));
    assert!(matches!(load_frame(&p, 3), Err(FormatError::Invalid(_))));
}

/// A NIfTI-1 single-file header by hand: 352 bytes (header + empty
/// extension flag).
fn n1(be: bool, dim: [i16; 8], datatype: i16, bitpix: i16, slope: f32, inter: f32) -> Vec<u8> {
    let mut b = vec![0u8; 352];
    let put = |b: &mut Vec<u8>, at: usize, v: &[u8]| {
        let mut v = v.to_vec();
        if be {
            v.reverse();
        }
        b[at..at + v.len()].copy_from_slice(&v);
    };
    put(&mut b, 0, &348i32.to_le_bytes());
    for (i, d) in dim.iter().enumerate() {
        put(&mut b, 40 + 2 * i, &d.to_le_bytes());
    }
    put(&mut b, 70, &datatype.to_le_bytes());
    put(&mut b, 72, &bitpix.to_le_bytes());
    for i in 0..8 {
        put(&mut b, 76 + 4 * i, &1.0f32.to_le_bytes());
    }
    put(&mut b, 108, &352.0f32.to_le_bytes());
    put(&mut b, 112, &slope.to_le_bytes());
    put(&mut b, 116, &inter.to_le_bytes());
    b[344..348].copy_from_slice(b"n+1\0");
    b
}

fn write(dir: &Path, name: &str, parts: &[&[u8]]) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, parts.concat()).unwrap();
    p
}

#[test]
fn hand_made_headers_in_both_byte_orders() {
    let dir = tempfile::tempdir().unwrap();
    for be in [false, true] {
        let data: Vec<u8> = [-3i16, 7, 300, -32768]
            .iter()
            .flat_map(|x| if be { x.to_be_bytes() } else { x.to_le_bytes() })
            .collect();
        let h = n1(be, [3, 2, 2, 1, 1, 1, 1, 1], 4, 16, 0.0, 0.0);
        assert!(header::sniff(&h));
        let p = write(dir.path(), "h.nii", &[&h, &data]);
        let v = load(&p).unwrap();
        assert_eq!(
            v.data(),
            &Samples::I16(vec![-3, 7, 300, -32768].into()),
            "be={be}"
        );
        assert_eq!(v.dims(), Dims::new(2, 2, 1));
    }
    // uint32 becomes f32 with a warning; slope 1, inter 0 is no scaling.
    let h = n1(false, [2, 2, 1, 1, 1, 1, 1, 1], 768, 32, 1.0, 0.0);
    let data: Vec<u8> = [5u32, 4_000_000_000]
        .iter()
        .flat_map(|x| x.to_le_bytes())
        .collect();
    let v = load(&write(dir.path(), "u.nii", &[&h, &data])).unwrap();
    assert_eq!(v.data(), &Samples::F32(vec![5.0, 4e9].into()));
    assert!(v.warnings.iter().any(|w| w.contains("uint32")));
    // RGB24: 3 normalized channels.
    let h = n1(false, [2, 2, 1, 1, 1, 1, 1, 1], 128, 24, 0.0, 0.0);
    let v = load(&write(dir.path(), "rgb.nii", &[&h, &[1, 2, 3, 4, 5, 6]])).unwrap();
    assert_eq!((v.channels, v.normalized), (3, true));
    assert_eq!(v.data(), &Samples::U8(vec![1, 2, 3, 4, 5, 6].into()));
}

#[test]
fn hostile_headers_get_specific_errors() {
    let dir = tempfile::tempdir().unwrap();
    let body = [0u8; 64];
    let cases: Vec<(Vec<u8>, Check)> = vec![
        (
            n1(false, [9, 2, 2, 2, 1, 1, 1, 1], 2, 8, 0.0, 0.0),
            |e| matches!(e, FormatError::Invalid(m) if m.contains("dim[0] = 9")),
        ),
        (
            n1(true, [9, 2, 2, 2, 1, 1, 1, 1], 2, 8, 0.0, 0.0),
            |e| matches!(e, FormatError::Invalid(m) if m.contains("dim[0] = 9")),
        ),
        (
            n1(false, [3, 2, -5, 2, 1, 1, 1, 1], 2, 8, 0.0, 0.0),
            |e| matches!(e, FormatError::Invalid(m) if m.contains("dim[2] = -5 is negative")),
        ),
        (
            n1(false, [3, 2, 0, 2, 1, 1, 1, 1], 2, 8, 0.0, 0.0),
            |e| matches!(e, FormatError::Invalid(m) if m.contains("size 0")),
        ),
        (
            n1(false, [3, 2, 2, 2, 1, 1, 1, 1], 32, 64, 0.0, 0.0),
            |e| matches!(e, FormatError::Unsupported(m) if m.contains("complex64")),
        ),
        (
            n1(
                false,
                [3, 32767, 32767, 32767, 1, 1, 1, 1],
                64,
                64,
                0.0,
                0.0,
            ),
            |e| matches!(e, FormatError::TooLarge { .. }),
        ),
        (n1(false, [3, 8, 8, 8, 1, 1, 1, 1], 4, 16, 0.0, 0.0), |e| {
            matches!(
                e,
                FormatError::Truncated {
                    expected: 1376,
                    actual: 416,
                    ..
                }
            )
        }),
        (
            n1(false, [3, 2, 2, 2, 1, 1, 1, 1], 2, 8, 0.0, 0.0)[..200].to_vec(),
            |e| {
                matches!(
                    e,
                    FormatError::Truncated {
                        expected: 348,
                        actual: 264,
                        ..
                    }
                )
            },
        ),
        (
            {
                let mut h = n1(false, [3, 2, 2, 2, 1, 1, 1, 1], 2, 8, 0.0, 0.0);
                h[344..348].copy_from_slice(b"ni1\0");
                h
            },
            // A pair's header in a single file: read as a pair when named .hdr.
            |e| matches!(e, FormatError::Invalid(m) if m.contains(".hdr")),
        ),
        (
            b"not a nifti file at all".to_vec(),
            |e| matches!(e, FormatError::Invalid(m) if m.contains("sizeof_hdr")),
        ),
    ];
    for (i, (h, ok)) in cases.iter().enumerate() {
        let p = write(dir.path(), &format!("bad{i}.nii"), &[h, &body]);
        let e = load(&p).unwrap_err();
        assert!(ok(&e), "case {i}: {e}");
    }
    // 7D with overflowing dims 4..7.
    let h = n1(
        false,
        [7, 1, 1, 1, 32767, 32767, 32767, 32767],
        2,
        8,
        0.0,
        0.0,
    );
    let e = load(&write(dir.path(), "7d.nii", &[&h, &body])).unwrap_err();
    assert!(
        matches!(e, FormatError::Invalid(_) | FormatError::TooLarge { .. }),
        "{e}"
    );
}

#[test]
fn gzip_bomb_and_foreign_gz() {
    let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    e.write_all(&n1(false, [3, 4, 4, 4, 1, 1, 1, 1], 2, 8, 0.0, 0.0))
        .unwrap();
    let chunk = vec![0u8; 1 << 20];
    for _ in 0..100 {
        e.write_all(&chunk).unwrap();
    }
    let bomb = e.finish().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "bomb.nii.gz", &[&bomb]);
    let err = load(&p).unwrap_err();
    assert!(
        matches!(&err, FormatError::Invalid(m) if m.contains("more than the 416 bytes")),
        "{err}"
    );
    // A .gz that is not NIfTI is left to other loaders.
    let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    e.write_all(b"just some text").unwrap();
    let p = write(dir.path(), "notes.txt.gz", &[&e.finish().unwrap()]);
    assert!(NiftiLoader.claims_name(&p));
    assert!(matches!(load(&p), Err(FormatError::Incompatible(_))));
}

/// A 6×5×4 int16 volume `i + 10j + 100k` placed by `grid`.
fn placed(grid: Grid) -> Volume {
    let d = grid.dims;
    let mut s = Vec::new();
    for k in 0..d.d {
        for j in 0..d.h {
            for i in 0..d.w {
                s.push((i + 10 * j + 100 * k) as i16);
            }
        }
    }
    let mut v = Volume::with_levels(grid, 1, vec![Samples::I16(s.into())]).unwrap();
    v.normalized = false;
    v
}

fn nifti_round_trip(v: &Volume, gz: bool) -> Volume {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join(if gz { "rt.nii.gz" } else { "rt.nii" });
    let w = crate::formats::save_with_warnings(v, &p, &Default::default()).unwrap();
    assert!(w.is_empty(), "{w:?}");
    load(&p).unwrap()
}

fn corners_agree(a: &Grid, b: &Grid, tol: f64) {
    let d = a.dims.to_array().map(|n| n as f64 - 1.0);
    for c in 0..8 {
        let ijk = [0, 1, 2].map(|a| if c >> a & 1 == 1 { d[a] } else { 0.0 });
        let (p, q) = (a.world_from_voxel(ijk), b.world_from_voxel(ijk));
        for r in 0..3 {
            assert!((p[r] - q[r]).abs() <= tol, "corner {ijk:?}: {p:?} vs {q:?}");
        }
    }
}

#[test]
fn flipped_and_oblique_affines_survive_a_nifti_round_trip() {
    let d = Dims::new(6, 5, 4);
    // SPM/FSL's LAS layout.
    let las = Grid::from_columns(
        d,
        [[-2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 2.5]],
        [32.0, -40.0, -16.0],
        Frame::Ras,
    );
    // A 3.7° tilt about x and 1.2° about z, like a tilted MRA.
    let (t, u) = (3.7f64.to_radians(), 1.2f64.to_radians());
    let oblique = Grid::from_columns(
        d,
        [
            [0.9 * u.cos(), 0.9 * u.sin(), 0.0],
            [
                -0.9 * u.sin() * t.cos(),
                0.9 * u.cos() * t.cos(),
                0.9 * t.sin(),
            ],
            [0.0, -1.2 * t.sin(), 1.2 * t.cos()],
        ],
        [-90.5, 12.25, 40.0],
        Frame::Ras,
    );
    // The same anatomy in LPS comes back as RAS, at the same place.
    let lps = Grid::from_columns(
        d,
        [[1.0, 0.0, 0.0], [0.0, 0.0, -3.0], [0.0, 2.0, 0.0]],
        [10.0, 20.0, 30.0],
        Frame::Lps,
    );
    for (name, g) in [("las", las), ("oblique", oblique), ("lps", lps)] {
        for gz in [false, true] {
            let v = placed(g);
            let back = nifti_round_trip(&v, gz);
            assert_eq!(back.data(), v.data(), "{name}");
            assert_eq!(back.grid.frame, Frame::Ras, "{name}");
            assert_eq!(back.grid.axis_codes(), g.axis_codes(), "{name}");
            // The sform is f32: 1e-4 mm over these extents.
            // The LPS volume's expected RAS placement, by hand: x and y negated.
            let ras = if g.frame == Frame::Lps {
                Grid::from_columns(
                    d,
                    [0, 1, 2].map(|a| {
                        let c = g.column(a);
                        [-c[0], -c[1], c[2]]
                    }),
                    [-g.origin[0], -g.origin[1], g.origin[2]],
                    Frame::Ras,
                )
            } else {
                g
            };
            assert_eq!(g.in_frame(Frame::Ras), Some(ras), "{name}");
            corners_agree(&back.grid, &ras, 1e-4);
        }
    }
}

#[test]
fn the_qform_alone_places_a_volume_as_nibabel_does() {
    // Write a file, then clear its sform code: the reader falls back to the
    // qform (quaternion, qfac, pixdim), which must give the same affine.
    let d = Dims::new(6, 5, 4);
    let t = 20f64.to_radians();
    let g = Grid::from_columns(
        d,
        [
            [-1.5 * t.cos(), -1.5 * t.sin(), 0.0],
            [-2.0 * t.sin(), 2.0 * t.cos(), 0.0],
            [0.0, 0.0, -3.0],
        ],
        [5.0, -6.0, 7.0],
        Frame::Ras,
    );
    let v = placed(g);
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("q.nii");
    crate::formats::save(&v, &p, &Default::default()).unwrap();
    let mut b = std::fs::read(&p).unwrap();
    b[254..256].copy_from_slice(&0i16.to_le_bytes());
    std::fs::write(&p, &b).unwrap();
    let back = load(&p).unwrap();
    assert_eq!(back.grid.frame, Frame::Ras);
    corners_agree(&back.grid, &g, 1e-4);
    // Both codes 0: NIfTI's method 1, the pixdim diagonal with no frame.
    b[252..254].copy_from_slice(&0i16.to_le_bytes());
    std::fs::write(&p, &b).unwrap();
    let plain = load(&p).unwrap();
    assert_eq!(plain.grid.frame, Frame::None);
    assert_eq!(plain.grid.spacing, [1.5, 2.0, 3.0]);
    assert_eq!(plain.grid.origin, [0.0; 3]);
    assert!(plain.grid.is_axis_aligned_positive());
}

#[test]
fn the_writer_refuses_what_nifti_cannot_hold() {
    let v = Volume::new(Dims::new(2, 2, 2), 2, Samples::U8(vec![0; 16].into())).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let e = crate::formats::save(&v, &dir.path().join("x.nii"), &Default::default()).unwrap_err();
    assert!(e.to_string().contains("2 channels"), "{e}");
}

/// From `map_min` on, an uncompressed file's level 0 views the map (not
/// held in memory, so the cap does not refuse it) and reads as the read
/// file does; a gzipped one is decompressed as ever.
#[test]
fn large_uncompressed_files_are_mapped_and_read_alike() {
    let v = placed(Grid::unit(Dims::new(6, 5, 4)));
    let dir = tempfile::tempdir().unwrap();
    for name in ["m.nii", "m.nii.gz"] {
        let p = dir.path().join(name);
        crate::formats::save_with_warnings(&v, &p, &Default::default()).unwrap();
        let read = load(&p).unwrap();
        assert!(!read.data().is_mapped());
        let opts = LoadOptions {
            map_min: 0,
            max_bytes: 16,
            ..Default::default()
        };
        let got = NiftiLoader.load(&p, &opts);
        if name.ends_with(".gz") {
            assert!(matches!(got, Err(FormatError::TooLarge { .. })), "{name}");
            continue;
        }
        let mapped = got.unwrap();
        assert!(mapped.data().is_mapped(), "{name}");
        assert_eq!(mapped.data(), read.data());
        assert_eq!(mapped.data(), v.data());
        assert_eq!(mapped.bytes_in_memory(), 0);
        assert_eq!(
            mapped.grid.world_from_voxel_matrix(),
            read.grid.world_from_voxel_matrix()
        );
    }
}
