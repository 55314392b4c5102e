use super::*;
use serde_json::json;
use std::path::{Path, PathBuf};

const CORPUS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/data/real-formats");

pub(super) fn image(attrs: &Value, zarr_format: u8) -> Image {
    match parse_attributes(attrs, zarr_format) {
        Ok(Node::Image(img)) => img,
        other => panic!("expected an image, got {other:?}"),
    }
}

pub(super) fn first(attrs: &Value, zarr_format: u8) -> Multiscale {
    image(attrs, zarr_format).multiscales.remove(0)
}

pub(super) fn err(attrs: &Value, zarr_format: u8) -> NgffError {
    match parse_attributes(attrs, zarr_format) {
        Err(e) => e,
        Ok(n) => panic!("expected an error, got {n:?}"),
    }
}

pub(super) fn names(axes: &[Axis]) -> Vec<&str> {
    axes.iter().map(|a| a.name.as_str()).collect()
}

pub(super) fn close(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-9)
}

pub(super) fn assert_matrix(got: [[f64; 4]; 4], want: [[f64; 4]; 4]) {
    for r in 0..4 {
        assert!(close(&got[r], &want[r]), "row {r}: {got:?} vs {want:?}");
    }
}

/// A minimal 0.4 multiscale around the given axes and per-dataset transforms.
pub(super) fn v04(axes: Value, transforms: Value) -> Value {
    json!({"multiscales": [{"version": "0.4", "axes": axes,
        "datasets": [{"path": "0", "coordinateTransformations": transforms}]}]})
}

pub(super) fn yx() -> Value {
    json!([{"name": "y", "type": "space"}, {"name": "x", "type": "space"}])
}

#[test]
fn v01_has_no_axes_and_takes_the_last_n_defaults() {
    let attrs = json!({"multiscales": [{"version": "0.1",
        "datasets": [{"path": "0"}, {"path": "1"}]}]});
    let mut ms = first(&attrs, 2);
    assert_eq!(ms.version, Version::V0_1);
    assert!(ms.axes.is_empty() && ms.levels[0].scale.is_empty());
    assert!(ms.warnings.is_empty(), "{:?}", ms.warnings);
    assert_eq!(ms.world_affine(0), None);
    let mut three = ms.clone();
    ms.resolve_ndim(5).unwrap();
    assert_eq!(names(&ms.axes), ["t", "c", "z", "y", "x"]);
    assert_eq!(ms.axes[0].kind, AxisKind::Time);
    assert_eq!(ms.axes[1].kind, AxisKind::Channel);
    assert_eq!(ms.levels[1].scale, vec![1.0; 5]);
    assert_eq!(ms.levels[1].translation, vec![0.0; 5]);
    three.resolve_ndim(3).unwrap();
    assert_eq!(names(&three.axes), ["z", "y", "x"]);
    assert!(three.clone().resolve_ndim(6).is_err());
    assert!(three.resolve_ndim(4).is_err(), "now 3 axes are known");
    assert_eq!(names(&default_axes(2)), ["y", "x"]);
    assert_eq!(names(&default_axes(4)), ["c", "z", "y", "x"]);
    assert_eq!(default_axes(9).len(), 5);
}

#[test]
fn v02_two_d() {
    let attrs = json!({"multiscales": [{"version": "0.2", "name": "n",
        "datasets": [{"path": "0"}]}]});
    let mut ms = first(&attrs, 2);
    assert_eq!(
        (ms.version.clone(), ms.name.as_deref()),
        (Version::V0_2, Some("n"))
    );
    ms.resolve_ndim(2).unwrap();
    assert_eq!(names(&ms.axes), ["y", "x"]);
    let w = ms.world_affine(0).unwrap();
    assert_matrix(
        w,
        [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ],
    );
}

#[test]
fn v03_string_axes_infer_kinds() {
    let attrs = json!({"multiscales": [{"version": "0.3", "axes": ["t", "c", "y", "x"],
        "datasets": [{"path": "0"}, {"path": "1"}]}]});
    let mut ms = first(&attrs, 2);
    assert_eq!(ms.version, Version::V0_3);
    let kinds: Vec<_> = ms.axes.iter().map(|a| a.kind.clone()).collect();
    use AxisKind::*;
    assert_eq!(kinds, [Time, Channel, Space, Space]);
    assert_eq!(
        ms.levels[1].scale,
        vec![1.0; 4],
        "≤0.3: no implied downsampling"
    );
    ms.resolve_ndim(4).unwrap();
    assert!(ms.resolve_ndim(5).is_err());
}

#[test]
fn v04_composes_dataset_and_global_transforms() {
    let attrs = json!({
        "multiscales": [{
            "version": "0.4", "name": "img",
            "axes": [
                {"name": "t", "type": "time", "unit": "millisecond"},
                {"name": "c", "type": "channel"},
                {"name": "z", "type": "space", "unit": "micrometer"},
                {"name": "y", "type": "space", "unit": "micrometer"},
                {"name": "x", "type": "space", "unit": "micrometer"}
            ],
            "datasets": [
                {"path": "0", "coordinateTransformations": [
                    {"type": "scale", "scale": [1, 1, 0.5, 0.5, 0.5]},
                    {"type": "translation", "translation": [0, 0, 1, 2, 3]}]},
                {"path": "1", "coordinateTransformations": [
                    {"type": "scale", "scale": [1, 1, 0.5, 1, 1]}]}
            ],
            "coordinateTransformations": [{"type": "scale", "scale": [0.1, 1, 2, 1, 1]},
                {"type": "translation", "translation": [5, 0, 0, 0, 0]}]
        }],
        "omero": {"channels": [
            {"label": "DAPI", "color": "0000FF", "active": true,
             "window": {"start": 10, "end": 500, "min": 0, "max": 65535}},
            {"color": "#ff8000", "window": {"start": 1, "end": 2}},
            {"label": ["bad"], "color": "FF00", "active": "yes", "window": 7},
            null
        ]}
    });
    let img = image(&attrs, 2);
    let ms = &img.multiscales[0];
    assert_eq!(ms.version, Version::V0_4);
    assert!(ms.warnings.is_empty(), "{:?}", ms.warnings);
    assert_eq!(ms.axes[0].unit.as_deref(), Some("millisecond"));
    assert_eq!(ms.axes[1].unit, None);
    assert!(close(&ms.levels[0].scale, &[0.1, 1.0, 1.0, 0.5, 0.5]));
    assert!(close(&ms.levels[0].translation, &[5.0, 0.0, 2.0, 2.0, 3.0]));
    assert!(close(&ms.levels[1].scale, &[0.1, 1.0, 1.0, 1.0, 1.0]));
    assert!(close(&ms.levels[1].translation, &[5.0, 0.0, 0.0, 0.0, 0.0]));
    assert_eq!(ms.spatial_axes(), [2, 3, 4]);
    // x, y, z order: x = 0.5 i + 3, y = 0.5 j + 2, z = 1 k + 2.
    assert_matrix(
        ms.world_affine(0).unwrap(),
        [
            [0.5, 0.0, 0.0, 3.0],
            [0.0, 0.5, 0.0, 2.0],
            [0.0, 0.0, 1.0, 2.0],
            [0.0, 0.0, 0.0, 1.0],
        ],
    );
    assert_eq!(ms.world_affine(2), None);
    let ch = &img.omero.as_ref().unwrap().channels;
    assert_eq!(ch.len(), 4, "malformed channels keep their index");
    assert_eq!(ch[0].label.as_deref(), Some("DAPI"));
    assert_eq!(ch[0].color, Some([0, 0, 255]));
    assert_eq!(ch[0].active, Some(true));
    let win = Window {
        start: 10.0,
        end: 500.0,
        min: 0.0,
        max: 65535.0,
    };
    assert_eq!(ch[0].window, Some(win));
    assert_eq!(ch[1].color, Some([255, 128, 0]));
    assert_eq!(
        ch[1].window.as_ref().map(|w| (w.min, w.max)),
        Some((1.0, 2.0))
    );
    let empty = Channel {
        label: None,
        color: None,
        window: None,
        active: None,
    };
    assert_eq!(ch[2], empty);
    assert_eq!(ch[3], empty);
    assert!(img.labels.is_empty());
}

#[test]
fn v05_reads_under_ome() {
    let attrs = json!({"ome": {"version": "0.5", "multiscales": [{"axes": yx(),
        "datasets": [{"path": "s0", "coordinateTransformations": [
            {"type": "scale", "scale": [2, 3]}]}]}],
        "omero": {"channels": [{"label": "a"}]}}});
    let img = image(&attrs, 3);
    let ms = &img.multiscales[0];
    assert_eq!(
        (ms.version.clone(), ms.version_text.as_str()),
        (Version::V0_5, "0.5")
    );
    assert_eq!(ms.levels[0].scale, [2.0, 3.0]);
    assert!(ms.warnings.is_empty(), "{:?}", ms.warnings);
    assert_eq!(img.omero.unwrap().channels[0].label.as_deref(), Some("a"));
    // The same keys in the wrong place for the format are read, with a warning.
    let ms = first(&attrs, 2);
    assert!(
        ms.warnings.iter().any(|w| w.contains("Zarr v2")),
        "{:?}",
        ms.warnings
    );
    let top = attrs["ome"].clone();
    let ms = first(&top, 3);
    assert!(
        ms.warnings.iter().any(|w| w.contains("Zarr v3")),
        "{:?}",
        ms.warnings
    );
}

/// RFC-5 layout: physical axes from the datasets' output system, a sequence with rotation.
fn rfc5(global: Value) -> Value {
    let zyx = json!([{"name": "z", "type": "space", "unit": "micrometer"},
        {"name": "y", "type": "space", "unit": "micrometer"},
        {"name": "x", "type": "space", "unit": "micrometer"}]);
    json!({"ome": {"version": "0.6.dev2", "multiscales": [{
        "coordinateSystems": [{"name": "world", "axes": zyx}, {"name": "physical", "axes": zyx}],
        "datasets": [
            {"path": "s0", "coordinateTransformations": [{"type": "scale", "scale": [4, 2, 1],
                "input": "s0", "output": "physical"}]},
            {"path": "s1", "coordinateTransformations": [{"type": "sequence",
                "input": "s1", "output": "physical", "transformations": [
                    {"type": "scale", "scale": [4, 4, 2]},
                    {"type": "translation", "translation": [0, 0.5, 0.5]}]}]}],
        "coordinateTransformations": global}]}})
}

#[test]
fn v06_sequence_with_rotation_stays_separate() {
    // Rotation by 90° about z (in z,y,x order: y' = -x, x' = y), then a shift along z.
    let global = json!([{"type": "sequence", "input": "physical", "output": "world",
        "transformations": [
            {"type": "rotation", "rotation": [[1, 0, 0], [0, 0, -1], [0, 1, 0]]},
            {"type": "translation", "translation": [10, 0, 0]}]}]);
    let ms = first(&rfc5(global), 3);
    assert_eq!(ms.version, Version::V0_6Dev);
    assert_eq!(ms.coordinate_system.as_deref(), Some("physical"));
    assert!(ms.warnings.is_empty(), "{:?}", ms.warnings);
    assert_eq!(ms.levels[0].scale, [4.0, 2.0, 1.0]);
    assert_eq!(ms.levels[1].scale, [4.0, 4.0, 2.0]);
    assert_eq!(ms.levels[1].translation, [0.0, 0.5, 0.5]);
    let af = ms.affine.as_ref().unwrap();
    assert_eq!(af.output, "world");
    assert_eq!(af.matrix[1], [0.0, 0.0, -1.0, 0.0]);
    assert_eq!(af.matrix[0], [1.0, 0.0, 0.0, 10.0]);
    // Level 1: x' = y_phys = 4 j + 0.5; y' = -x_phys = -(2 i + 0.5); z' = 4 k + 10.
    assert_matrix(
        ms.world_affine(1).unwrap(),
        [
            [0.0, 4.0, 0.0, 0.5],
            [-2.0, 0.0, 0.0, -0.5],
            [0.0, 0.0, 4.0, 10.0],
            [0.0, 0.0, 0.0, 1.0],
        ],
    );
}

#[test]
fn v06_diagonal_global_folds_into_levels() {
    let global = json!([{"type": "scale", "scale": [10, 10, 10],
        "input": "physical", "output": "world"},
        {"type": "scale", "scale": [7, 7, 7], "input": "elsewhere", "output": "other"}]);
    let ms = first(&rfc5(global), 3);
    assert_eq!(ms.affine, None);
    assert_eq!(ms.levels[0].scale, [40.0, 20.0, 10.0]);
    assert_eq!(ms.levels[1].translation, [0.0, 5.0, 5.0]);
    assert!(
        ms.warnings.iter().any(|w| w.contains("off the chain")),
        "{:?}",
        ms.warnings
    );
}

#[test]
fn v06_refusals() {
    for ty in [
        "displacements",
        "coordinates",
        "bijection",
        "byDimension",
        "mapAxis",
        "inverseOf",
    ] {
        let e = first_err(rfc5(
            json!([{"type": ty, "input": "physical", "output": "world"}]),
        ));
        let text = e.to_string();
        assert!(
            matches!(e, NgffError::Unsupported { .. }) && text.contains(ty),
            "{text}"
        );
    }
    let e = first_err(rfc5(
        json!([{"type": "affine", "path": "coordinateTransformations/a",
        "input": "physical", "output": "world"}]),
    ));
    assert!(e.to_string().contains("path"), "{e}");
    // Per-level rotation is outside the 0.6 multiscale rules.
    let mut attrs = rfc5(json!([]));
    attrs["ome"]["multiscales"][0]["datasets"][0]["coordinateTransformations"] =
        json!([{"type": "rotation", "rotation": [[0, 1, 0], [1, 0, 0], [0, 0, 1]]}]);
    assert!(matches!(first_err(attrs), NgffError::Unsupported { .. }));
    // A world map coupling a channel with space cannot be shown as a spatial affine.
    let cyx = json!([{"name": "c", "type": "channel"}, {"name": "y", "type": "space"},
        {"name": "x", "type": "space"}]);
    let attrs = json!({"ome": {"version": "0.6", "multiscales": [{
        "coordinateSystems": [{"name": "w", "axes": cyx}, {"name": "p", "axes": cyx}],
        "datasets": [{"path": "0", "coordinateTransformations": [
            {"type": "identity", "input": "0", "output": "p"}]}],
        "coordinateTransformations": [{"type": "affine", "input": "p", "output": "w",
            "affine": [[1, 0, 0, 0], [0, 1, 2, 3], [0.5, 4, 5, 6]]}]}]}});
    let e = first_err(attrs.clone());
    assert!(e.to_string().contains("mixing"), "{e}");
    let mut fine = attrs;
    fine["ome"]["multiscales"][0]["coordinateTransformations"][0]["affine"][2][0] = json!(0);
    let ms = first(&fine, 3);
    assert_eq!(ms.affine.as_ref().unwrap().matrix[1], [0.0, 1.0, 2.0, 3.0]);
    // c, y, x -> x, y: x' = 5 i + 4 j + 6, y' = 2 i + 1 j + 3.
    assert_matrix(
        ms.world_affine(0).unwrap(),
        [
            [5.0, 4.0, 0.0, 6.0],
            [2.0, 1.0, 0.0, 3.0],
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ],
    );
}

pub(super) fn first_err(attrs: Value) -> NgffError {
    err(&attrs, 3)
}

#[test]
fn versions() {
    let cases = [
        ("0.4", Version::V0_4, false),
        ("0.4-dev-spatialdata", Version::V0_4, true),
        ("0.5-dev", Version::V0_5, true),
        ("0.6", Version::V0_6Dev, false),
        ("0.6.dev1", Version::V0_6Dev, false),
        ("0.45", Version::Other("0.45".into()), true),
        ("1.0", Version::Other("1.0".into()), true),
        ("", Version::Other(String::new()), true),
    ];
    for (text, want, warns) in cases {
        let (v, w) = Version::parse(text);
        assert_eq!((v, w.is_some()), (want, warns), "{text}");
    }
    let attrs = json!({"multiscales": [{"axes": yx(), "datasets": [{"path": "0",
        "coordinateTransformations": [{"type": "scale", "scale": [1, 1]}]}]}]});
    let ms = first(&attrs, 2);
    assert!(matches!(ms.version, Version::Other(_)));
    assert_eq!(
        ms.levels[0].scale,
        [1.0, 1.0],
        "layout inferred from the fields"
    );
}

#[test]
fn tolerated_quirks_warn() {
    let attrs = v04(
        json!([{"name": "y"}, {"name": "x", "type": "space"}]),
        json!([
        {"type": "scale", "scale": [1, 1]}]),
    );
    let ms = first(&attrs, 2);
    assert_eq!(ms.axes[0].kind, AxisKind::Space);
    assert!(
        ms.warnings[0].contains("axes[0]: no type"),
        "{:?}",
        ms.warnings
    );
    let attrs = v04(
        json!([{"name": "x", "type": "space"}, {"name": "c", "type": "channel"},
        {"name": "y", "type": "SPACE"}]),
        json!([{"type": "scale", "scale": [1, 1, 1]}]),
    );
    let ms = first(&attrs, 2);
    assert_eq!(ms.axes[2].kind, AxisKind::Space);
    assert!(ms.warnings[0].contains("not ordered"), "{:?}", ms.warnings);
    let attrs = json!({"multiscales": [{"version": "0.4", "axes": yx(),
        "datasets": [{"path": "0"}]}]});
    let ms = first(&attrs, 2);
    assert_eq!(ms.levels[0].scale, [1.0, 1.0]);
    assert!(
        ms.warnings[0].contains("missing; scale 1 assumed"),
        "{:?}",
        ms.warnings
    );
    let attrs = json!({"multiscales": [{"version": "0.4", "datasets": [{"path": "0"}]}]});
    assert!(first(&attrs, 2).warnings[0].contains("no axes"));
}

#[test]
fn node_kinds() {
    let n = |v: Value, f| parse_attributes(&v, f).unwrap();
    assert_eq!(n(json!({"plate": {"rows": []}}), 2), Node::Plate);
    assert_eq!(
        n(json!({"ome": {"version": "0.5", "well": {}}}), 3),
        Node::Well
    );
    assert_eq!(
        n(json!({"labels": ["cells", 3, "nuclei"]}), 2),
        Node::Labels(vec!["cells".into(), "nuclei".into()])
    );
    let labels = json!({"ome": {"version": "0.5", "labels": ["a"]}});
    assert_eq!(n(labels.clone(), 3), Node::Labels(vec!["a".into()]));
    assert_eq!(parse_labels(&labels), ["a"]);
    assert!(parse_labels(&json!({"labels": "a"})).is_empty());
    let b2r = json!({"ome": {"version": "0.6.dev2", "bioformats2raw.layout": 3}});
    let want = Node::Bioformats2Raw {
        layout: 3,
        series: vec![],
    };
    assert_eq!(n(b2r, 3), want);
    let b2r = json!({"bioformats2raw.layout": 3, "series": ["0", "1"]});
    let want = Node::Bioformats2Raw {
        layout: 3,
        series: vec!["0".into(), "1".into()],
    };
    assert_eq!(n(b2r, 2), want);
    assert_eq!(
        parse_series(&json!({"ome": {"series": ["0", "2"]}})),
        ["0", "2"]
    );
    assert_eq!(n(json!({}), 2), Node::NotNgff);
    assert_eq!(
        n(json!({"_ARRAY_DIMENSIONS": ["y", "x"]}), 2),
        Node::NotNgff
    );
}

#[test]
fn units_and_factors() {
    assert_eq!(unit_symbol("micrometer"), "µm");
    assert_eq!(unit_symbol("nanometer"), "nm");
    assert_eq!(unit_symbol("angstrom"), "Å");
    assert_eq!(unit_symbol("millimeter"), "mm");
    assert_eq!(unit_symbol("second"), "s");
    assert_eq!(unit_symbol("furlong"), "furlong");
    let f = level_factors(&[vec![10, 10], vec![5, 5], vec![2, 2]]);
    assert_eq!(f, [vec![1.0, 1.0], vec![2.0, 2.0], vec![5.0, 5.0]]);
    let f = level_factors(&[vec![3, 64, 64], vec![3, 32, 32], vec![0, 16]]);
    assert_eq!(
        f,
        [vec![1.0, 1.0, 1.0], vec![1.0, 2.0, 2.0], vec![1.0, 4.0]]
    );
    assert!(level_factors(&[]).is_empty());
}

#[path = "corpus_tests.rs"]
mod corpus;
