//! NGFF metadata that is wrong: errors that name the field, and hostile
//! JSON (huge arrays, deep nesting) that must end in an error, never a panic.

use super::tests::{err, v04, yx};
use super::*;
use serde_json::json;

/// Each attribute set fails with an error that holds its text.
fn expect_errors(cases: Vec<(Value, &str)>) {
    for (attrs, want) in cases {
        let text = err(&attrs, 2).to_string();
        assert!(text.contains(want), "{text:?} lacks {want:?}");
    }
}

#[test]
fn scale_errors_name_the_field() {
    let s = |scale: Value| json!([{"type": "scale", "scale": scale}]);
    expect_errors(vec![
        (
            v04(json!("yx"), s(json!([1, 1]))),
            "multiscales[0].axes: expected a list",
        ),
        (
            v04(yx(), s(json!([1, 1, 1]))),
            "scale: has 3 values, expected 2",
        ),
        (v04(yx(), s(json!([1, 0]))), "scale[1]: is zero"),
        (
            v04(yx(), s(json!([1, "2"]))),
            "scale[1]: expected a number, found a string",
        ),
    ]);
}

#[test]
fn axis_errors_name_the_field() {
    let s = |scale: Value| json!([{"type": "scale", "scale": scale}]);
    expect_errors(vec![
        (
            v04(
                json!([{"name": "t", "type": "time"}, {"name": "t2", "type": "time"},
            {"name": "y", "type": "space"}, {"name": "x", "type": "space"}]),
                s(json!([1, 1, 1, 1])),
            ),
            "more than one time axis",
        ),
        (
            v04(
                json!([{"name": "c", "type": "channel"}, {"name": "d", "type": "channel"},
            {"name": "y", "type": "space"}, {"name": "x", "type": "space"}]),
                s(json!([1, 1, 1, 1])),
            ),
            "more than one channel axis",
        ),
        (
            v04(
                json!([{"name": "c", "type": "channel"}, {"name": "x", "type": "space"}]),
                s(json!([1, 1])),
            ),
            "has 1 space axes",
        ),
        (
            v04(
                json!([{"name": "a", "type": "space"}, {"name": "b", "type": "space"},
            {"name": "c", "type": "space"}, {"name": "d", "type": "space"}]),
                s(json!([1, 1, 1, 1])),
            ),
            "has 4 space axes",
        ),
        (
            v04(
                json!([{"name": "x", "type": "space"}, {"name": "x", "type": "space"}]),
                s(json!([1, 1])),
            ),
            "axis name 'x' repeats",
        ),
        (
            v04(json!([{"type": "space"}, {"name": "x"}]), s(json!([1, 1]))),
            "axes[0].name: missing",
        ),
        (
            v04(
                json!([{"name": "y", "unit": 3}, {"name": "x"}]),
                s(json!([1, 1])),
            ),
            "unit: expected a string",
        ),
    ]);
}

#[test]
fn transform_and_structure_errors_name_the_field() {
    expect_errors(vec![
        (
            v04(yx(), json!([{"type": "scale", "path": "s.bin"}])),
            "parameters in an array",
        ),
        (
            v04(yx(), json!({"type": "scale"})),
            "coordinateTransformations: expected a list",
        ),
        (v04(yx(), json!([{"scale": [1, 1]}])), "[0].type: missing"),
        (
            json!({"multiscales": [{"version": "0.4", "axes": yx()}]}),
            "datasets: missing",
        ),
        (
            json!({"multiscales": [{"version": "0.4", "datasets": []}]}),
            "datasets: is empty",
        ),
        (json!({"multiscales": []}), "multiscales: is empty"),
        (json!({"multiscales": {}}), "multiscales: expected a list"),
        (
            json!({"multiscales": [{"version": 4, "datasets": [{"path": "0"}]}]}),
            "version: expected a string",
        ),
        (
            json!({"multiscales": [{"datasets": [{"path": 0}]}]}),
            "datasets[0].path: expected a string",
        ),
        (
            json!({"bioformats2raw.layout": "3"}),
            "bioformats2raw.layout: expected an integer",
        ),
        (json!({"ome": []}), "ome: expected an object"),
        (json!([]), "attributes: expected an object"),
    ]);
}

#[test]
fn missing_zarr_format_and_overflow_are_named() {
    let e = parse_attributes(&json!({}), 4).unwrap_err().to_string();
    assert!(e.contains("zarr_format"), "{e}");
    let big = json!([{"type": "scale", "scale": [1e300, 1e300]}]);
    let mut attrs = v04(yx(), big.clone());
    attrs["multiscales"][0]["coordinateTransformations"] = big;
    let e = err(&attrs, 2).to_string();
    assert!(e.contains("overflows"), "{e}");
}

#[test]
fn hostile_json_never_panics() {
    let huge: Vec<Value> = (0..200_000).map(|i| json!(i)).collect();
    let axes: Vec<Value> = (0..100_000)
        .map(|i| json!({"name": i.to_string()}))
        .collect();
    let datasets: Vec<Value> = (0..20_000)
        .map(|i| json!({"path": i.to_string()}))
        .collect();
    let mut deep = json!({"type": "scale", "scale": [1, 1]});
    for _ in 0..100 {
        deep = json!({"type": "sequence", "transformations": [deep]});
    }
    let values = vec![
        Value::Null,
        json!(1),
        json!("multiscales"),
        json!([{}]),
        json!({"multiscales": null}),
        json!({"multiscales": [null]}),
        json!({"multiscales": [[]]}),
        json!({"multiscales": [{"datasets": "0"}]}),
        json!({"multiscales": [{"datasets": [null]}]}),
        json!({"multiscales": [{"axes": 5, "datasets": [{"path": "0"}]}]}),
        json!({"multiscales": [{"axes": [null, null], "datasets": [{"path": "0"}]}]}),
        json!({"multiscales": [{"axes": axes, "datasets": [{"path": "0"}]}]}),
        json!({"multiscales": [{"datasets": [{"path": "0",
            "coordinateTransformations": [{"type": "scale", "scale": huge}]}]}]}),
        json!({"multiscales": [{"datasets": [{"path": "0",
            "coordinateTransformations": [{"type": "affine", "affine": [[1]]}]}]}]}),
        json!({"multiscales": [{"datasets": [{"path": "0",
            "coordinateTransformations": [{"type": "rotation", "rotation": []}]}]}]}),
        json!({"multiscales": [{"datasets": [{"path": "0",
            "coordinateTransformations": [null, 3, {"type": null}]}]}]}),
        json!({"multiscales": [{"datasets": datasets}], "omero": huge}),
        v04(yx(), json!([deep])),
        v04(
            yx(),
            json!([{"type": "affine", "affine": [[1, 0, 0], [0, 1]]}]),
        ),
        v04(yx(), json!([{"type": "sequence", "transformations": []}])),
        v04(
            yx(),
            json!([{"type": "sequence", "transformations": {"a": 1}}]),
        ),
        json!({"multiscales": [{"version": "0.6", "coordinateSystems": [],
            "datasets": [{"path": "0"}]}]}),
        json!({"multiscales": [{"version": "0.6", "coordinateSystems": [{"name": 1}],
            "datasets": [{"path": "0"}]}]}),
        json!({"multiscales": [{"version": "0.6",
            "coordinateSystems": [{"name": "a", "axes": yx()}],
            "datasets": [{"path": "0", "coordinateTransformations": [{"type": "identity",
                "output": {"name": [1]}, "input": 7}]}],
            "coordinateTransformations": [{"type": "affine", "output": "nowhere",
                "affine": [[0, 1, 0], [1, 0, 0]]}, "junk"]}]}),
        json!({"multiscales": [{"axes": yx(), "datasets": [{"path": "0"}]}],
            "omero": {"channels": [1, "x", null, {"color": 5, "window": {"start": "a"},
                "label": {}, "active": 1}, {"color": "ééé"}, {"color": "+1+1+1"}]}}),
        json!({"ome": {"version": ["0.5"], "multiscales": []}}),
        json!({"ome": {"multiscales": [{"datasets": [{"path": "0"}]}], "omero": 5}}),
        json!({"bioformats2raw.layout": -1}),
        json!({"labels": {"a": 1}}),
    ];
    for v in &values {
        for format in [2, 3] {
            if let Ok(Node::Image(mut img)) = parse_attributes(v, format) {
                for ms in &mut img.multiscales {
                    let _ = ms.world_affine(0);
                    let _ = ms.resolve_ndim(3);
                    let _ = ms.world_affine(0);
                }
            }
        }
        let _ = (parse_labels(v), parse_series(v));
    }
    let deep_err = err(&v04(yx(), json!([deep_sequence(20)])), 2).to_string();
    assert!(deep_err.contains("nested deeper"), "{deep_err}");
}

fn deep_sequence(depth: usize) -> Value {
    let mut v = json!({"type": "identity"});
    for _ in 0..depth {
        v = json!({"type": "sequence", "transformations": [v]});
    }
    v
}
