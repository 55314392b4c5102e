use super::*;
use std::path::PathBuf;

/// Says whether an error is the one a hostile case expects.
pub(super) type Check = fn(&FormatError) -> bool;

pub(super) fn fixture(name: &str) -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data")).join(name)
}

/// The fixtures' pattern: i + 10j + 100k.
pub(super) fn pattern(i: u32, j: u32, k: u32) -> f32 {
    (i + 10 * j + 100 * k) as f32
}

pub(super) fn check_pattern(v: &Volume, offset: f32) {
    assert_eq!(v.dims(), Dims::new(5, 4, 3));
    for k in 0..3 {
        for j in 0..4 {
            for i in 0..5 {
                for c in 0..v.channels {
                    let want = pattern(i, j, k) + offset + c as f32;
                    let got = v.data().get(v.index(i, j, k, c), false);
                    assert_eq!(got, want, "voxel ({i},{j},{k}) channel {c}");
                }
            }
        }
    }
}

pub(super) fn load(p: &Path) -> Result<Volume> {
    NrrdLoader.load(p, &LoadOptions::default())
}

pub(super) fn write_nrrd(dir: &Path, name: &str, header: &str, data: &[u8]) -> PathBuf {
    let p = dir.join(name);
    let mut b = header.as_bytes().to_vec();
    b.extend_from_slice(data);
    std::fs::write(&p, b).unwrap();
    p
}

pub(super) fn gz(data: &[u8]) -> Vec<u8> {
    let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    e.write_all(data).unwrap();
    e.finish().unwrap()
}

#[test]
fn pynrrd_raw_uint8_with_space_directions() {
    let v = load(&fixture("nrrd_u8_raw.nrrd")).unwrap();
    assert_eq!(v.sample_type(), SampleType::U8);
    assert_eq!(v.channels, 1);
    assert!(!v.normalized);
    assert_eq!(v.grid.spacing, [0.5, 1.5, 2.5]);
    assert_eq!(v.grid.origin, [10.0, 20.0, 30.0]);
    check_pattern(&v, 0.0);
}

#[test]
fn pynrrd_gzip_big_endian_int16() {
    let v = load(&fixture("nrrd_i16_gzip.nrrd")).unwrap();
    assert_eq!(v.sample_type(), SampleType::I16);
    assert_eq!(v.grid.spacing, [0.5, 1.5, 2.5]);
    check_pattern(&v, -100.0);
}

#[test]
fn pynrrd_detached_float() {
    let v = load(&fixture("nrrd_f32_detached.nhdr")).unwrap();
    assert_eq!(v.sample_type(), SampleType::F32);
    assert_eq!(v.grid.spacing, [2.0, 3.0, 4.0]);
    assert_eq!(v.grid.origin, [0.0; 3]);
    assert!(v.format.contains("detached"));
    check_pattern(&v, 0.5);
}

#[test]
fn pynrrd_ascii_uint16() {
    let v = load(&fixture("nrrd_u16_ascii.nrrd")).unwrap();
    assert_eq!(v.sample_type(), SampleType::U16);
    check_pattern(&v, 1000.0);
}

#[test]
fn pynrrd_double_becomes_f32_with_a_warning() {
    let v = load(&fixture("nrrd_f64_gzip.nrrd")).unwrap();
    assert_eq!(v.sample_type(), SampleType::F32);
    assert!(
        v.warnings.iter().any(|w| w.contains("float64")),
        "{:?}",
        v.warnings
    );
    check_pattern(&v, 0.25);
}

#[test]
fn pynrrd_rgb_first_axis_is_channels() {
    let v = load(&fixture("nrrd_rgb_u8.nrrd")).unwrap();
    assert_eq!(v.channels, 3);
    assert!(v.normalized, "RGB-color integers are colour");
    assert_eq!(v.semantics, ChannelSemantics::ColourOpacity);
    check_pattern(&v, 0.0);
}

/// A 3-axis file with no kinds and no space fields whose fastest axis has
/// 3 elements is an RGB image of 5×4 pixels, as VTK reads it (pynrrd wrote
/// it: channel c of pixel (i, j) = i + 10j + 100c).
#[test]
fn pynrrd_three_axes_without_kinds_or_space_is_an_image_with_channels() {
    let v = load(&fixture("nrrd_rgb_image_u8.nrrd")).unwrap();
    assert_eq!((v.dims(), v.channels), (Dims::new(5, 4, 1), 3));
    for j in 0..4 {
        for i in 0..5 {
            for c in 0..3u8 {
                let want = (i + 10 * j + 100 * c as u32) as f32;
                assert_eq!(v.value(i, j, 0, c), want, "({i},{j}) channel {c}");
            }
        }
    }
    // The same file with a space field is a volume of 3 voxels along x:
    // the rule is exactly no kinds, no space fields, a fastest axis of 2–4.
    let text = std::fs::read(fixture("nrrd_rgb_image_u8.nrrd")).unwrap();
    let at = text.windows(9).position(|w| w == b"encoding:").unwrap();
    let mut spaced = text[..at].to_vec();
    spaced.extend_from_slice(
        b"space: left-posterior-superior\nspace directions: (1,0,0) (0,1,0) (0,0,1)\n",
    );
    spaced.extend_from_slice(&text[at..]);
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("spaced.nrrd");
    std::fs::write(&p, spaced).unwrap();
    let s = load(&p).unwrap();
    assert_eq!((s.dims(), s.channels), (Dims::new(3, 5, 4), 1));
    // A fastest axis of 5 stays space.
    let five = String::from_utf8_lossy(&text).replace("sizes: 3 5 4", "sizes: 5 3 4");
    std::fs::write(&p, five.as_bytes()).unwrap();
    assert_eq!(load(&p).unwrap().channels, 1);
}

#[test]
fn the_registry_picks_nrrd_by_magic() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("no_extension");
    std::fs::copy(fixture("nrrd_u8_raw.nrrd"), &p).unwrap();
    let v = crate::formats::load(&p, &LoadOptions::default()).unwrap();
    assert_eq!(v.format, "nrrd");
}

fn test_volume(ty: SampleType, channels: u8) -> Volume {
    let dims = Dims::new(3, 4, 5);
    let n = dims.sample_count(channels).unwrap();
    let f: Vec<f32> = (0..n).map(|i| (i as f32 * 7.0) % 200.0 - 50.0).collect();
    let s = match ty {
        SampleType::U8 => Samples::U8(f.iter().map(|&x| (x + 50.0) as u8).collect()),
        SampleType::I8 => Samples::I8(f.iter().map(|&x| (x * 0.5) as i8).collect()),
        SampleType::U16 => Samples::U16(f.iter().map(|&x| (x * 300.0 + 20000.0) as u16).collect()),
        SampleType::I16 => Samples::I16(f.iter().map(|&x| (x * 100.0) as i16).collect()),
        SampleType::F16 => Samples::F16(f.iter().map(|&x| half::f16::from_f32(x / 8.0)).collect()),
        SampleType::F32 => Samples::F32(f.iter().map(|&x| x / 3.0).collect()),
    };
    let mut v = Volume::new(dims, channels, s).unwrap();
    v.grid.spacing = [0.25, 1.5, 3.0];
    v.grid.origin = [-12.5, 0.0, 7.125];
    v
}

fn round_trip(v: &Volume, gzip: bool) -> Volume {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("rt.nrrd");
    std::fs::write(&p, encode(v, gzip).unwrap()).unwrap();
    load(&p).unwrap()
}

#[test]
fn writer_round_trips_every_type_and_channel_count() {
    for gzip in [false, true] {
        for ty in [
            SampleType::U8,
            SampleType::I8,
            SampleType::U16,
            SampleType::I16,
            SampleType::F32,
        ] {
            for c in 1..=4 {
                let v = test_volume(ty, c);
                let back = round_trip(&v, gzip);
                assert_eq!(back.dims(), v.dims());
                assert_eq!(back.channels, c);
                assert_eq!(back.data(), v.data(), "{ty} x{c} gzip={gzip}");
                assert_eq!(back.grid.spacing, v.grid.spacing);
                assert_eq!(back.grid.origin, v.grid.origin);
            }
        }
    }
}

#[test]
fn writer_keeps_colour_normalization() {
    let mut v = test_volume(SampleType::U8, 4);
    v.normalized = true;
    let back = round_trip(&v, true);
    assert!(back.normalized);
    assert_eq!(back.value(1, 2, 3, 3), v.value(1, 2, 3, 3));
    let mut s = test_volume(SampleType::U16, 2);
    s.normalized = false;
    assert!(!round_trip(&s, false).normalized);
}

#[test]
fn writer_stores_f16_as_exact_float() {
    let v = test_volume(SampleType::F16, 1);
    let back = round_trip(&v, false);
    assert_eq!(back.sample_type(), SampleType::F32);
    assert_eq!(back.data(), &v.data().convert(SampleType::F32, false));
}

#[test]
fn writer_output_is_gzip_when_asked() {
    let v = test_volume(SampleType::U8, 1);
    let raw = encode(&v, false).unwrap();
    let z = encode(&v, true).unwrap();
    let text = String::from_utf8_lossy(&z);
    assert!(text.contains("encoding: gzip"));
    let body = &z[z.windows(2).position(|w| w == b"\n\n").unwrap() + 2..];
    assert_eq!(&body[..2], &[0x1f, 0x8b]);
    assert!(raw.ends_with(v.data().as_bytes()));
}

#[test]
fn writer_keeps_scalar_normalization_and_semantics_in_pairs() {
    let mut v = test_volume(SampleType::U16, 1);
    v.normalized = true;
    let back = round_trip(&v, false);
    assert!(back.normalized);
    assert_eq!(back.value(1, 2, 3, 0), v.value(1, 2, 3, 0));
    let mut t = test_volume(SampleType::U8, 4);
    t.semantics = crate::volume::ChannelSemantics::Bx2Vector;
    let back = round_trip(&t, true);
    assert_eq!(back.semantics, crate::volume::ChannelSemantics::Bx2Vector);
}

/// u16 samples `i + 10j + 100k (+ 1000c)`, `comps` per voxel, little-endian.
fn pattern_bytes(d: Dims, comps: u32) -> Vec<u8> {
    let mut b = Vec::new();
    for k in 0..d.d {
        for j in 0..d.h {
            for i in 0..d.w {
                for c in 0..comps {
                    b.extend_from_slice(
                        &((pattern(i, j, k) as u32 + 1000 * c) as u16).to_le_bytes(),
                    );
                }
            }
        }
    }
    b
}

#[test]
fn a_coronal_permuted_affine_is_kept_in_lps() {
    let dir = tempfile::tempdir().unwrap();
    let h = "NRRD0004\ntype: ushort\ndimension: 3\nspace: left-posterior-superior\nsizes: 5 4 3\n\
space directions: (5.2,0,0) (0,0,-3.75) (0,3.75,0)\nkinds: domain domain domain\nendian: little\n\
encoding: raw\nspace origin: (-80.6,-120,120)\n\n";
    let p = write_nrrd(
        dir.path(),
        "coronal.nrrd",
        h,
        &pattern_bytes(Dims::new(5, 4, 3), 1),
    );
    let v = load(&p).unwrap();
    check_pattern(&v, 0.0);
    assert_eq!(v.grid.frame, Frame::Lps);
    // Voxel (0, 1, 2): 3.75 mm down for j, 7.5 mm back for k.
    let w = v.grid.world_from_voxel([0.0, 1.0, 2.0]);
    assert!(
        (w[0] + 80.6).abs() < 1e-12
            && (w[1] + 112.5).abs() < 1e-12
            && (w[2] - 116.25).abs() < 1e-12,
        "{w:?}"
    );
    assert_eq!(v.grid.axis_codes(), Some(['L', 'I', 'P']));
    // The writer keeps it: the same affine and frame come back.
    let back = round_trip(&v, false);
    assert_eq!(back.grid.frame, Frame::Lps);
    assert_eq!(
        back.grid.world_from_voxel_matrix(),
        v.grid.world_from_voxel_matrix()
    );
}

#[test]
fn kinds_or_none_directions_decide_the_non_spatial_axis() {
    let dir = tempfile::tempdir().unwrap();
    // No kinds: 'none' on the last axis makes it the series, not channels,
    // even though the first axis is small.
    let h =
        "NRRD0005\ntype: ushort\ndimension: 4\nspace: right-anterior-superior\nsizes: 2 4 3 2\n\
space directions: (1.5,0,0) (0,1.5,0) (0,0,1) none\nendian: little\nencoding: raw\n\n";
    let mut data = pattern_bytes(Dims::new(2, 4, 3), 1);
    data.extend(
        pattern_bytes(Dims::new(2, 4, 3), 1)
            .iter()
            .map(|b| b.wrapping_add(0)),
    );
    let p = write_nrrd(dir.path(), "series.nrrd", h, &data);
    let v = load(&p).unwrap();
    assert_eq!((v.dims(), v.channels), (Dims::new(2, 4, 3), 1));
    assert_eq!(v.grid.spacing, [1.5, 1.5, 1.0]);
    assert_eq!(v.grid.frame, Frame::Ras);
    assert!(
        v.warnings.iter().any(|w| w.contains("--frame")),
        "{:?}",
        v.warnings
    );
}

#[test]
fn more_than_four_components_load_one_at_a_time() {
    let dir = tempfile::tempdir().unwrap();
    let h = "NRRD0005\ntype: ushort\ndimension: 4\nspace: right-anterior-superior\nsizes: 7 5 4 3\n\
space directions: none (0.5,0,0) (0,0.5,0) (0,0,0.5)\nkinds: 3D-masked-symmetric-matrix space space space\n\
endian: little\nencoding: raw\n\n";
    let p = write_nrrd(
        dir.path(),
        "dti.nrrd",
        h,
        &pattern_bytes(Dims::new(5, 4, 3), 7),
    );
    for c in [0usize, 3, 6] {
        let opts = LoadOptions {
            component: c,
            ..Default::default()
        };
        let v = NrrdLoader.load(&p, &opts).unwrap();
        assert_eq!(v.channels, 1);
        check_pattern(&v, 1000.0 * c as f32);
        assert!(v.warnings[0].contains("7 components"), "{:?}", v.warnings);
    }
    let opts = LoadOptions {
        component: 7,
        ..Default::default()
    };
    let e = NrrdLoader.load(&p, &opts).unwrap_err();
    assert!(e.to_string().contains("--component 7"), "{e}");
}

#[test]
fn bzip2_lists_and_patterns_of_data_files() {
    let dir = tempfile::tempdir().unwrap();
    let d = Dims::new(5, 4, 3);
    let data = pattern_bytes(d, 1);
    let mut bz = bzip2::write::BzEncoder::new(Vec::new(), bzip2::Compression::fast());
    bz.write_all(&data).unwrap();
    let bz = bz.finish().unwrap();
    let head = "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 5 4 3\nendian: little\n";
    let p = write_nrrd(
        dir.path(),
        "b.nrrd",
        &format!("{head}encoding: bzip2\n\n"),
        &bz,
    );
    check_pattern(&load(&p).unwrap(), 0.0);
    // One slice a file, numbered from 1 (as VTK's quarter.%d).
    let slice = (d.w * d.h * 2) as usize;
    for k in 0..3 {
        std::fs::write(
            dir.path().join(format!("s{:03}.raw", k + 1)),
            &data[k * slice..(k + 1) * slice],
        )
        .unwrap();
    }
    let p = write_nrrd(
        dir.path(),
        "pat.nhdr",
        &format!("{head}encoding: raw\ndata file: s%03d.raw 1 3 1 2\n"),
        &[],
    );
    check_pattern(&load(&p).unwrap(), 0.0);
    // The same files named one per line, in reverse: the order is the list's.
    let p = write_nrrd(
        dir.path(),
        "list.nhdr",
        &format!("{head}encoding: raw\ndata file: LIST\ns001.raw\ns002.raw\ns003.raw\n"),
        &[],
    );
    check_pattern(&load(&p).unwrap(), 0.0);
    let p = write_nrrd(
        dir.path(),
        "rev.nhdr",
        &format!("{head}encoding: raw\ndata file: LIST\ns003.raw\ns002.raw\ns001.raw\n"),
        &[],
    );
    let v = load(&p).unwrap();
    assert_eq!(v.data().get(v.index(1, 2, 0, 0), false), pattern(1, 2, 2));
    // A missing file of the pattern is an error naming it.
    std::fs::remove_file(dir.path().join("s002.raw")).unwrap();
    let p = dir.path().join("pat.nhdr");
    let e = load(&p).unwrap_err().to_string();
    assert!(e.contains("s002.raw"), "{e}");
}

/// From `map_min` on, raw data whose bytes are the samples views the map
/// (detached, and attached where the header's length leaves it aligned),
/// frames included, and reads as the read file does; a big-endian u16
/// file or an odd-length attached header is read, within the cap.
#[test]
fn large_raw_data_is_mapped_and_read_alike() {
    let dir = tempfile::tempdir().unwrap();
    let data: Vec<u8> = (0..96u32).map(|i| (i * 37 % 251) as u8).collect();
    std::fs::write(dir.path().join("d.raw"), &data).unwrap();
    let head = |ty: &str, end: &str, extra: &str| {
        format!(
            "NRRD0004\ntype: {ty}\ndimension: 4\nsizes: 2 2 2 3\nkinds: domain domain domain time\nendian: {end}\nencoding: raw\n{extra}"
        )
    };
    let mapped = |frame| LoadOptions {
        map_min: 0,
        max_bytes: 4,
        frame,
        ..Default::default()
    };
    let read = |frame| LoadOptions {
        frame,
        ..Default::default()
    };
    // Detached u16: offset 0, frames at 16-byte steps.
    let p = write_nrrd(
        dir.path(),
        "d.nhdr",
        &head("ushort", "little", "data file: d.raw\n\n"),
        &[],
    );
    for f in 0..3 {
        let m = NrrdLoader.load(&p, &mapped(f)).unwrap();
        let r = NrrdLoader.load(&p, &read(f)).unwrap();
        assert!(m.data().is_mapped() && !r.data().is_mapped(), "frame {f}");
        assert_eq!(m.data(), r.data(), "frame {f}");
        assert_eq!(m.data().as_bytes(), &data[f * 16..f * 16 + 16]);
        assert_eq!(m.bytes_in_memory(), 0);
    }
    let be = write_nrrd(
        dir.path(),
        "be.nhdr",
        &head("ushort", "big", "data file: d.raw\n\n"),
        &[],
    );
    let e = NrrdLoader.load(&be, &mapped(0)).unwrap_err();
    assert!(matches!(e, FormatError::TooLarge { .. }), "{e}");
    // Attached u8 is always aligned; attached u16 after an odd header is
    // not, and is read.
    let hu8 = head("uchar", "little", "\n");
    let p = write_nrrd(dir.path(), "a.nrrd", &hu8, &data[..72]);
    let m = NrrdLoader.load(&p, &mapped(2)).unwrap();
    assert!(m.data().is_mapped());
    assert_eq!(m.data(), NrrdLoader.load(&p, &read(2)).unwrap().data());
    let mut hodd = head("ushort", "little", "\n");
    if hodd.len() % 2 == 0 {
        hodd.insert_str(hodd.len() - 1, "#\n");
    }
    let p = write_nrrd(dir.path(), "odd.nrrd", &hodd, &data);
    let e = NrrdLoader.load(&p, &mapped(0)).unwrap_err();
    assert!(matches!(e, FormatError::TooLarge { .. }), "{e}");
    let lenient = LoadOptions {
        map_min: 0,
        ..Default::default()
    };
    let v = NrrdLoader.load(&p, &lenient).unwrap();
    assert!(!v.data().is_mapped());
    assert_eq!(v.data(), NrrdLoader.load(&p, &read(0)).unwrap().data());
}
