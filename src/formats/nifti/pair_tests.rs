//! Header/image pairs written by nibabel (tests/data/pairs, made by its
//! make_pair_fixtures.py) against nibabel's own reading of them in
//! expected.json: shape, placement, orientation and values.

use super::pair::PairLoader;
use crate::formats::{LoadOptions, Loader};
use std::path::{Path, PathBuf};

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/pairs")
}

fn expected() -> serde_json::Map<String, serde_json::Value> {
    let text = std::fs::read_to_string(dir().join("expected.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn f(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap()
}

#[test]
fn pairs_read_as_nibabel_reads_them_from_either_file() {
    let all = expected();
    assert_eq!(all.len(), 6);
    for (name, e) in &all {
        let hdr = dir().join(e["header"].as_str().unwrap());
        let img = dir().join(e["image"].as_str().unwrap());
        for path in [&hdr, &img] {
            let v = PairLoader
                .load(path, &LoadOptions::default())
                .unwrap_or_else(|err| panic!("{name}: {err}"));
            let class = e["class"].as_str().unwrap();
            let want_format = match class {
                "AnalyzeImage" => "analyze",
                "Nifti1Pair" => "nifti1-pair",
                _ => "nifti2-pair",
            };
            assert_eq!(v.format, want_format, "{name}");
            let shape: Vec<u32> = e["shape"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_u64().unwrap() as u32)
                .collect();
            assert_eq!(v.dims().to_array().to_vec(), shape, "{name}");
            let m = v.grid.world_from_voxel_matrix();
            for (r, row) in e["affine"].as_array().unwrap().iter().take(3).enumerate() {
                for (c, x) in row.as_array().unwrap().iter().enumerate() {
                    assert!(
                        (m[r][c] - f(x)).abs() < 1e-6,
                        "{name}: affine[{r}][{c}] {} != {}",
                        m[r][c],
                        f(x)
                    );
                }
            }
            let codes: String = v.grid.axis_codes().unwrap().iter().collect();
            let want: String = e["axcodes"]
                .as_array()
                .unwrap()
                .iter()
                .map(|c| c.as_str().unwrap())
                .collect();
            assert_eq!(codes, want, "{name}");
            for p in e["probes"].as_array().unwrap() {
                let ijk: Vec<u32> = p["ijk"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|x| x.as_u64().unwrap() as u32)
                    .collect();
                let got = v.value(ijk[0], ijk[1], ijk[2], 0) as f64;
                let got = if v.normalized { got * 255.0 } else { got };
                assert_eq!(got, f(&p["value"]), "{name} at {ijk:?}");
            }
            let st = &v.stats()[0];
            assert_eq!(st.min, f(&e["min"]), "{name}");
            assert_eq!(st.max, f(&e["max"]), "{name}");
            // numpy sums float32 data in float32: its mean is good to ~1e-7.
            assert!(
                (st.mean - f(&e["mean"])).abs() < 1e-6 * f(&e["mean"]).abs().max(1.0),
                "{name}"
            );
        }
    }
}

#[test]
fn a_missing_partner_is_named() {
    let tmp = tempfile::tempdir().unwrap();
    let hdr = tmp.path().join("lonely.hdr");
    std::fs::copy(dir().join("analyze_i16.hdr"), &hdr).unwrap();
    let e = PairLoader
        .load(&hdr, &LoadOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("lonely.img") && e.contains("missing"), "{e}");
    let img = tmp.path().join("orphan.img");
    std::fs::copy(dir().join("analyze_i16.img"), &img).unwrap();
    let e = PairLoader
        .load(&img, &LoadOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("orphan.hdr") && e.contains("missing"), "{e}");
}

#[test]
fn a_short_image_file_is_an_error_not_a_panic() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::copy(
        dir().join("nifti1_pair_f32.hdr"),
        tmp.path().join("cut.hdr"),
    )
    .unwrap();
    let bytes = std::fs::read(dir().join("nifti1_pair_f32.img")).unwrap();
    std::fs::write(tmp.path().join("cut.img"), &bytes[..bytes.len() - 3]).unwrap();
    let e = PairLoader
        .load(&tmp.path().join("cut.hdr"), &LoadOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("bytes"), "{e}");
}

#[test]
fn the_registry_opens_pairs_by_name_and_single_files_refuse_pair_headers() {
    let v =
        crate::formats::load(&dir().join("nifti2_pair_i16.img"), &LoadOptions::default()).unwrap();
    assert_eq!(v.format, "nifti2-pair");
    let tmp = tempfile::tempdir().unwrap();
    let nii = tmp.path().join("wrong.nii");
    std::fs::copy(dir().join("nifti1_pair_f32.hdr"), &nii).unwrap();
    let e = crate::formats::load(&nii, &LoadOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("pair"), "{e}");
}
