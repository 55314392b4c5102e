//! MRC geometry and refusals on headers written here field by field; the
//! real maps (EMDB, MAPMAN, GEMMI, Chimera) are checked against mrcfile and
//! gemmi by `scripts/conformance ../shared/data/real-formats`.

use super::*;

/// A little-endian MRC2014 file: `n` storage dims, `map` axes, `start`,
/// sampling `m`, cell `cella`, mode 2 samples `0, 1, 2, …`.
fn file(
    n: [i32; 3],
    map: [i32; 3],
    start: [i32; 3],
    m: [i32; 3],
    cella: [f32; 3],
    mode: i32,
    nsymbt: i32,
) -> Vec<u8> {
    let mut b = vec![0u8; header::LEN];
    let mut put = |word: usize, x: i32| b[word * 4..word * 4 + 4].copy_from_slice(&x.to_le_bytes());
    for a in 0..3 {
        put(a, n[a]);
        put(4 + a, start[a]);
        put(7 + a, m[a]);
        put(10 + a, cella[a].to_bits() as i32);
        put(13 + a, 90f32.to_bits() as i32);
        put(16 + a, map[a]);
    }
    put(3, mode);
    put(22, 1);
    put(23, nsymbt);
    b[208..212].copy_from_slice(b"MAP ");
    b[212] = 0x44;
    b[213] = 0x44;
    b.extend(std::iter::repeat_n(0xEE, nsymbt as usize));
    let count = (n[0] * n[1] * n[2]) as usize;
    for i in 0..count {
        match mode {
            0 => b.push(i as u8),
            1 | 6 => b.extend((i as u16).to_le_bytes()),
            _ => b.extend((i as f32).to_le_bytes()),
        }
    }
    b
}

fn load_bytes(bytes: &[u8], name: &str) -> Result<Volume> {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join(name);
    std::fs::write(&p, bytes).unwrap();
    MrcLoader.load(&p, &LoadOptions::default())
}

#[test]
fn columns_along_y_are_transposed_to_x_fastest() {
    // 2 columns along Y, 3 rows along X, 4 sections along Z.
    let b = file(
        [2, 3, 4],
        [2, 1, 3],
        [5, -7, 1],
        [10, 20, 40],
        [30.0, 40.0, 80.0],
        2,
        80,
    );
    let v = load_bytes(&b, "t.ccp4").unwrap();
    assert_eq!(v.dims(), Dims::new(3, 2, 4));
    // Storage element (c, r, s) = c + 2r + 6s sits at x = r, y = c, z = s.
    for (c, r, s) in [(0u32, 0u32, 0u32), (1, 0, 0), (0, 2, 0), (1, 2, 3)] {
        let want = (c + 2 * r + 6 * s) as f32;
        assert_eq!(v.value(r, c, s, 0), want, "storage ({c}, {r}, {s})");
    }
    // Index origin in x, y, z order: nrstart (rows run along X), ncstart.
    assert_eq!(v.source.index_origin, Some([-7, 5, 1]));
    // Voxel size = cell / sampling along X, Y, Z (30/10, 40/20, 80/40);
    // voxel 0 at (start · size), the origin being 0.
    assert_eq!(v.grid.spacing, [3.0, 2.0, 2.0]);
    assert_eq!(v.grid.origin, [-21.0, 10.0, 2.0]);
    assert!(!v.normalized);
}

#[test]
fn symmetry_records_are_skipped_and_integer_modes_kept() {
    let b = file(
        [4, 2, 2],
        [1, 2, 3],
        [0; 3],
        [4, 2, 2],
        [4.0, 2.0, 2.0],
        1,
        160,
    );
    let v = load_bytes(&b, "t.map").unwrap();
    assert_eq!(v.sample_type(), SampleType::I16);
    assert_eq!(v.value(3, 1, 1, 0), 15.0);
    let b = file(
        [4, 2, 2],
        [1, 2, 3],
        [0; 3],
        [4, 2, 2],
        [4.0, 2.0, 2.0],
        0,
        0,
    );
    let v = load_bytes(&b, "t.mrc").unwrap();
    assert_eq!(v.sample_type(), SampleType::I8);
}

#[test]
fn stacks_are_frames() {
    let b = file(
        [2, 2, 3],
        [1, 2, 3],
        [0; 3],
        [2, 2, 1],
        [2.0, 2.0, 1.0],
        2,
        0,
    );
    let v = load_bytes(&b, "t.mrcs").unwrap();
    assert_eq!(v.dims(), Dims::new(2, 2, 1));
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("t.mrcs");
    std::fs::write(&p, &b).unwrap();
    let o = LoadOptions {
        frame: 2,
        ..LoadOptions::default()
    };
    let v = MrcLoader.load(&p, &o).unwrap();
    assert_eq!(v.value(0, 0, 0, 0), 8.0);
    assert!(v.warnings.iter().any(|w| w.contains("3 volumes")));
}

#[test]
fn complex_modes_bad_axes_and_short_files_are_refused() {
    let b = file([2, 2, 2], [1, 2, 3], [0; 3], [2; 3], [2.0; 3], 4, 0);
    let e = load_bytes(&b, "t.mrc").unwrap_err().to_string();
    assert!(e.contains("complex"), "{e}");
    let b = file([2, 2, 2], [1, 1, 3], [0; 3], [2; 3], [2.0; 3], 2, 0);
    let e = load_bytes(&b, "t.mrc").unwrap_err().to_string();
    assert!(e.contains("permutation"), "{e}");
    let mut b = file([2, 2, 2], [1, 2, 3], [0; 3], [2; 3], [2.0; 3], 2, 0);
    b.truncate(b.len() - 1);
    let e = load_bytes(&b, "t.mrc").unwrap_err().to_string();
    assert!(e.contains("bytes"), "{e}");
    // A header promising 2^31 sections is refused by the cap, not allocated.
    let b = file([1, 1, 1], [1, 2, 3], [0; 3], [1; 3], [1.0; 3], 2, 0);
    let mut big = b.clone();
    big[8..12].copy_from_slice(&i32::MAX.to_le_bytes());
    big[0..4].copy_from_slice(&i32::MAX.to_le_bytes());
    let e = load_bytes(&big, "t.mrc").unwrap_err().to_string();
    assert!(e.contains("memory cap") || e.contains("bytes"), "{e}");
}
