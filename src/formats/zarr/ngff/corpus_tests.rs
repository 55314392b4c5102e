//! The real-formats corpus's OME-Zarr stores against what ome-zarr-py and
//! the stores' own JSON say (skipped with a message where ../shared is absent).

use super::*;

fn read_json(path: &Path) -> Value {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_slice(&bytes).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// A group's attributes and Zarr format, as a store reader would hand them over.
fn group_attrs(dir: &Path) -> (Value, u8) {
    let v3 = dir.join("zarr.json");
    if v3.exists() {
        let meta = read_json(&v3);
        return (meta.get("attributes").cloned().unwrap_or(json!({})), 3);
    }
    let zattrs = dir.join(".zattrs");
    (
        if zattrs.exists() {
            read_json(&zattrs)
        } else {
            json!({})
        },
        2,
    )
}

fn array_shape(dir: &Path) -> Vec<u64> {
    let meta = dir.join(".zarray");
    let meta = if meta.exists() {
        read_json(&meta)
    } else {
        read_json(&dir.join("zarr.json"))
    };
    meta["shape"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_u64().unwrap())
        .collect()
}

fn f64s(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// Scale and translation of each dataset per ome-zarr-py's `coordinateTransformations`
/// (or the raw JSON's): lists of plain scale/translation steps, sequences flattened.
fn expected_levels(transforms: &[Value], n: usize) -> Vec<(Vec<f64>, Vec<f64>)> {
    fn walk(t: &Value, s: &mut [f64], tr: &mut [f64]) {
        match t["type"].as_str().unwrap() {
            "scale" => {
                for (i, k) in f64s(&t["scale"]).into_iter().enumerate() {
                    (s[i], tr[i]) = (s[i] * k, tr[i] * k);
                }
            }
            "translation" => {
                for (i, k) in f64s(&t["translation"]).into_iter().enumerate() {
                    tr[i] += k;
                }
            }
            "sequence" => t["transformations"]
                .as_array()
                .unwrap()
                .iter()
                .for_each(|x| walk(x, s, tr)),
            other => panic!("test walker: {other}"),
        }
    }
    let level = |list: &Value| {
        let (mut s, mut t) = (vec![1.0; n], vec![0.0; n]);
        list.as_array()
            .unwrap()
            .iter()
            .for_each(|x| walk(x, &mut s, &mut t));
        (s, t)
    };
    transforms.iter().map(level).collect()
}

fn expected_axes(axes: &Value) -> Vec<(String, String, Option<String>)> {
    let one = |a: &Value| {
        let s = |k: &str| a[k].as_str().map(str::to_string);
        (s("name").unwrap(), s("type").unwrap(), s("unit"))
    };
    axes.as_array().unwrap().iter().map(one).collect()
}

fn our_axes(axes: &[Axis]) -> Vec<(String, String, Option<String>)> {
    let kind = |k: &AxisKind| match k {
        AxisKind::Space => "space".to_string(),
        AxisKind::Time => "time".to_string(),
        AxisKind::Channel => "channel".to_string(),
        AxisKind::Other(s) => s.clone(),
    };
    axes.iter()
        .map(|a| (a.name.clone(), kind(&a.kind), a.unit.clone()))
        .collect()
}

/// The store root an entry lives in: the nearest enclosing folder named `*.zarr`.
fn store_root(file: &Path) -> PathBuf {
    let named = |p: &&Path| p.extension().is_some_and(|e| e == "zarr");
    file.ancestors().find(named).unwrap_or(file).to_path_buf()
}

/// Opens an entry as a viewer would: the store root, then series "0" for bioformats2raw.
fn open_image(root: &Path) -> (PathBuf, Image) {
    let (attrs, format) = group_attrs(root);
    match parse_attributes(&attrs, format).unwrap() {
        Node::Image(img) => (root.to_path_buf(), img),
        Node::Bioformats2Raw { layout, series } => {
            println!("  bioformats2raw layout {layout}, series listed: {series:?}; probing 0");
            let series0 = root.join(series.first().map_or("0", String::as_str));
            let (attrs, format) = group_attrs(&series0);
            (series0, image(&attrs, format))
        }
        other => panic!("{}: {other:?}", root.display()),
    }
}

#[test]
fn real_formats_corpus() {
    let base = Path::new(CORPUS);
    if !base.join("manifest.json").exists() {
        println!("skipping: {CORPUS} is absent");
        return;
    }
    let manifest = read_json(&base.join("manifest.json"));
    let entries = manifest["entries"].as_array().unwrap();
    let ome: Vec<&Value> = entries
        .iter()
        .filter(|e| e["file"].as_str().is_some_and(|f| f.contains("ome-zarr/")))
        .collect();
    assert_eq!(ome.len(), 5);
    for entry in ome {
        let file = base.join(entry["file"].as_str().unwrap());
        println!("{}", file.display());
        let (image_dir, img) = open_image(&store_root(&file));
        assert_eq!(
            image_dir, file,
            "the entry is the image reached from its store root"
        );
        let mut ms = img.multiscales[0].clone();
        println!("  {:?} warnings {:?}", ms.version, ms.warnings);
        let shapes: Vec<Vec<u64>> = ms
            .levels
            .iter()
            .map(|l| array_shape(&image_dir.join(&l.path)))
            .collect();
        ms.resolve_ndim(shapes[0].len()).unwrap();
        let dims = &entry["dims"];
        let want_shapes: Vec<Vec<u64>> = serde_json::from_value(dims["levels"].clone()).unwrap();
        assert_eq!(shapes, want_shapes);
        let n = shapes[0].len();
        let raw = &entry["multiscales_raw"];
        let (axes, transforms) = reference_axes_and_transforms(entry, &ms, &shapes);
        assert_eq!(our_axes(&ms.axes), expected_axes(&axes));
        let want = match transforms {
            Some(t) => expected_levels(&t, n),
            None => vec![(vec![1.0; n], vec![0.0; n]); shapes.len()],
        };
        assert_eq!(want.len(), ms.levels.len());
        for (lv, (s, t)) in ms.levels.iter().zip(&want) {
            assert!(close(&lv.scale, s), "{}: {:?} vs {s:?}", lv.path, lv.scale);
            assert!(
                close(&lv.translation, t),
                "{}: {:?} vs {t:?}",
                lv.path,
                lv.translation
            );
        }
        println!("  levels {:?}", ms.levels);
        println!("  shape factors {:?}", level_factors(&shapes));
        let world = ms.world_affine(0).unwrap();
        println!("  world_affine(0) {world:?}");
        check_world_matrix(entry, &ms, &world);
        check_store_specifics(&file, &ms, &img, raw);
    }
}

/// The axes and per-level transforms to expect: ome-zarr-py's where it
/// read the file, else the stored JSON's.
fn reference_axes_and_transforms(
    entry: &Value,
    ms: &Multiscale,
    shapes: &[Vec<u64>],
) -> (Value, Option<Vec<Value>>) {
    let node = entry["ome_zarr_py"]["nodes"].get(0);
    // ome-zarr-py is the reference where it read the file; it fails on the SpatialData
    // version string and reports default t,c,z,y,x axes for the 3-D 0.6 store (both
    // noted in the manifest), so those two are checked against the stored JSON.
    let trusted = node.filter(|n| n["axes"].as_array().map(Vec::len) == Some(ms.axes.len()));
    let raw = &entry["multiscales_raw"];
    let stored = || {
        let t = raw["datasets"].as_array().unwrap();
        Some(
            t.iter()
                .map(|d| d["coordinateTransformations"].clone())
                .collect(),
        )
    };
    match trusted {
        Some(node) => {
            assert_eq!(node["n_levels"].as_u64(), Some(ms.levels.len() as u64));
            assert_eq!(node["level_shapes"], json!(shapes));
            let t = node["coordinateTransformations"].as_array().cloned();
            (node["axes"].clone(), t)
        }
        None if raw.get("coordinateSystems").is_some() => {
            let cs = raw["coordinateSystems"].as_array().unwrap();
            let out = &raw["datasets"][0]["coordinateTransformations"][0]["output"];
            let sys = cs.iter().find(|c| &c["name"] == out).unwrap();
            (sys["axes"].clone(), stored())
        }
        None => (raw["axes"].clone(), stored()),
    }
}

/// The manifest's world matrix, where it gives one, against ours. Its
/// matrix is in array-axis order of the space axes; ours is x, y, z.
fn check_world_matrix(entry: &Value, ms: &Multiscale, world: &[[f64; 4]; 4]) {
    if let Some(m) = entry["world_from_voxel"]["matrix"].as_array() {
        let m: Vec<Vec<f64>> = m.iter().map(f64s).collect();
        let k = ms.spatial_axes().len();
        for p in 0..k {
            for q in 0..k {
                assert_eq!(world[k - 1 - p][k - 1 - q], m[p][q]);
            }
            assert_eq!(world[k - 1 - p][3], m[p][3]);
        }
    }
}

#[allow(
    clippy::approx_constant,
    reason = "the store writes 1/√2 rounded to 0.7071"
)]
fn check_store_specifics(file: &Path, ms: &Multiscale, img: &Image, raw: &Value) {
    let name = file.to_string_lossy();
    if name.ends_with("ng_anisotropic_rotation_0.6.ome.zarr") {
        assert_eq!(ms.version_text, "0.6.dev1");
        assert_eq!(ms.coordinate_system.as_deref(), Some("physical"));
        assert_eq!(ms.levels[0].scale, [2.0, 0.5, 0.25]);
        let af = ms.affine.as_ref().expect("physical -> world affine");
        assert_eq!(af.output, "world");
        let want: Vec<Vec<f64>> = raw["coordinateTransformations"][0]["affine"]
            .as_array()
            .unwrap()
            .iter()
            .map(f64s)
            .collect();
        assert_eq!(af.matrix, want);
        let r = 0.7071;
        assert_matrix(
            ms.world_affine(0).unwrap(),
            [
                [0.25, 0.0, 0.0, 0.0],
                [0.0, -0.5 * r, 2.0 * r, 0.0],
                [0.0, -0.5 * r, -2.0 * r, 0.0],
                [0.0, 0.0, 0.0, 1.0],
            ],
        );
    } else if name.ends_with("viv_blobs_image_v04.ome.zarr") {
        assert_eq!(ms.version, Version::V0_4);
        assert!(ms
            .warnings
            .iter()
            .any(|w| w.contains("0.4-dev-spatialdata")));
        assert_eq!(ms.name.as_deref(), Some("/images/blobs_image"));
        let labels: Vec<_> = img
            .omero
            .as_ref()
            .unwrap()
            .channels
            .iter()
            .map(|c| c.label.clone())
            .collect();
        assert_eq!(
            labels,
            [Some("0".into()), Some("1".into()), Some("2".into())]
        );
    } else if name.ends_with("data.zarr/0") {
        assert_eq!(ms.version, Version::V0_1);
        assert!(ms.warnings.is_empty());
    } else {
        assert!(ms.warnings.is_empty(), "{:?}", ms.warnings);
        assert_eq!(ms.name.as_deref(), Some("image"));
        assert_eq!(ms.levels[2].path, "scale2/image");
    }
}

#[test]
fn real_formats_plain_zarr_groups_are_not_ngff() {
    let dir = Path::new(CORPUS).join("ome-zarr");
    if !dir.exists() {
        println!("skipping: {} is absent", dir.display());
        return;
    }
    for store in ["wk_simple_zarr3_dataset", "wk_simple_zarr_dataset"] {
        let (attrs, format) = group_attrs(&dir.join(store));
        assert_eq!(
            parse_attributes(&attrs, format).unwrap(),
            Node::NotNgff,
            "{store}"
        );
    }
    // Level subgroups of the neuroglancer stores carry only xarray dimension names.
    let (attrs, format) = group_attrs(&dir.join("ng_simple_0.4.ome.zarr/scale0"));
    assert_eq!(parse_attributes(&attrs, format).unwrap(), Node::NotNgff);
}
