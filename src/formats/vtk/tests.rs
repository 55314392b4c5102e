//! VTK image data written by VTK 9.7 (tests/data/vtk, made by its
//! make_vtk_fixtures.py) against what VTK's own readers report there
//! (expected.json): every array's every value, the geometry, point and
//! cell association. The real corpus is checked by `scripts/conformance
//! ../shared/data/real-formats`.

use super::*;
use std::path::PathBuf;

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/vtk")
}

fn arr_f64(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn every_array_reads_as_vtk_reads_it() {
    let text = std::fs::read_to_string(dir().join("expected.json")).unwrap();
    let doc: serde_json::Value = serde_json::from_str(&text).unwrap();
    let files = doc["files"].as_object().unwrap();
    assert_eq!(files.len(), 5);
    for (name, e) in files {
        let pdims: Vec<u32> = arr_f64(&e["dims"]).iter().map(|&x| x as u32).collect();
        let origin = arr_f64(&e["origin"]);
        let spacing = arr_f64(&e["spacing"]);
        let ext = arr_f64(&e["extent"]);
        let dir_m: Vec<Vec<f64>> = e["direction"]
            .as_array()
            .unwrap()
            .iter()
            .map(arr_f64)
            .collect();
        for a in e["arrays"].as_array().unwrap() {
            let aname = a["name"].as_str().unwrap();
            let opts = LoadOptions {
                array: Some(aname.into()),
                ..LoadOptions::default()
            };
            let v = VtkLoader
                .load(&dir().join(name), &opts)
                .unwrap_or_else(|err| panic!("{name} {aname}: {err}"));
            let cell = a["association"] == "cell";
            let want: Vec<u32> = pdims
                .iter()
                .map(|&n| if cell && n > 1 { n - 1 } else { n })
                .collect();
            assert_eq!(v.dims().to_array().to_vec(), want, "{name} {aname}");
            let comps = a["components"].as_u64().unwrap() as usize;
            assert_eq!(v.channels as usize, comps.min(4), "{name} {aname}");
            // Values: as stored for 8/16-bit and f32, f32-rounded otherwise.
            let want_vals = arr_f64(&a["values"]);
            let data = v.data();
            assert_eq!(data.len(), want_vals.len(), "{name} {aname}");
            let norm = v.normalized;
            for (i, w) in want_vals.iter().enumerate() {
                let g = data.get(i, false) as f64;
                let w = if norm { *w } else { *w as f32 as f64 };
                assert_eq!(g, w, "{name} {aname} value {i}");
            }
            // Voxel 0's world point: origin + D·diag(spacing)·(extent min + ½ for cells).
            let shift: Vec<f64> = (0..3)
                .map(|c| ext[2 * c] + if cell && pdims[c] > 1 { 0.5 } else { 0.0 })
                .collect();
            let w0 = v.grid.world_from_voxel([0.0; 3]);
            for r in 0..3 {
                let want: f64 = origin[r]
                    + (0..3)
                        .map(|c| dir_m[r][c] * spacing[c] * shift[c])
                        .sum::<f64>();
                assert!(
                    (w0[r] - want).abs() < 1e-9,
                    "{name} {aname}: world[{r}] {} != {want}",
                    w0[r]
                );
            }
            assert_eq!(
                v.source.index_origin,
                Some([ext[0] as i64, ext[2] as i64, ext[4] as i64])
            );
        }
    }
}

#[test]
fn the_default_array_is_the_first_point_array() {
    let v = VtkLoader
        .load(
            &dir().join("legacy_ascii_cell_lut.vtk"),
            &LoadOptions::default(),
        )
        .unwrap();
    assert_eq!(v.source.chosen.as_ref().unwrap().1, "pts");
    let e = VtkLoader
        .load(
            &dir().join("vti_ascii.vti"),
            &LoadOptions {
                array: Some("nope".into()),
                ..LoadOptions::default()
            },
        )
        .unwrap_err()
        .to_string();
    assert!(e.contains("\"gray\"") && e.contains("\"area\""), "{e}");
}

#[test]
fn cut_files_are_errors_and_flipped_bits_never_panic() {
    let bytes = std::fs::read(dir().join("vti_appended_raw_u16x2_zlib_u64.vti")).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("d.vti");
    // Every cut before the appended data's end loses samples.
    for k in 0..90 {
        std::fs::write(&p, &bytes[..bytes.len() * k / 100]).unwrap();
        assert!(
            VtkLoader.load(&p, &LoadOptions::default()).is_err(),
            "cut at {k}%"
        );
    }
    let mut rng = 0x2545F4914F6CDD1Du64;
    let mut refused = 0;
    for _ in 0..300 {
        let mut b = bytes.clone();
        for _ in 0..4 {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            let i = (rng % b.len() as u64) as usize;
            b[i] ^= 1 << (rng % 8);
        }
        std::fs::write(&p, &b).unwrap();
        refused += VtkLoader.load(&p, &LoadOptions::default()).is_err() as u32;
    }
    // Flips in the compressed payload break zlib's checksum at least.
    assert!(refused > 0);
}
