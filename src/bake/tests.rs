use super::*;
use std::sync::atomic::{AtomicU32, Ordering};

#[test]
fn every_kind_bakes_with_defaults_and_is_finite() {
    for kind in Kind::ALL {
        let opts = BakeOptions {
            size: Some(kind.default_size().min(24)),
            ..Default::default()
        };
        let v = bake(kind, &opts, None).unwrap();
        let f = kind.default_format();
        assert_eq!(v.channels, f.channels(), "{kind}");
        assert_eq!(v.sample_type(), f.sample_type(), "{kind}");
        assert_eq!(v.semantics, kind.semantics(), "{kind}");
        assert!(v.normalized, "{kind}");
        assert_eq!(v.grid.spacing, [1.0; 3]);
        assert!(v.metadata.iter().any(|(k, _)| k == "domain"));
        let st = v.stats();
        assert!(st.iter().all(|s| s.nan == 0 && s.inf == 0), "{kind}");
        // Every default bake has some structure, not a constant.
        assert!(st[0].max > st[0].min, "{kind} is constant");
    }
}

#[test]
fn every_kind_converts_to_every_format_it_fits() {
    for kind in Kind::ALL {
        for format in TexelFormat::ALL {
            let opts = BakeOptions {
                size: Some(9),
                format: Some(format),
                ..Default::default()
            };
            let r = bake(kind, &opts, None);
            if kind.channels() > format.channels() {
                assert_eq!(r.unwrap_err(), BakeError::Format { kind, format });
                continue;
            }
            let v = r.unwrap();
            assert_eq!(v.sample_type(), format.sample_type());
            assert_eq!(v.channels, format.channels());
            assert_eq!(v.normalized, !format.sample_type().is_float());
            assert_eq!(v.data().len(), 9 * 9 * 9 * format.channels() as usize);
        }
    }
}

#[test]
fn scalar_kinds_replicate_into_rgba() {
    let opts = |format| BakeOptions {
        size: Some(12),
        format: Some(format),
        ..Default::default()
    };
    let r = bake(Kind::PointLight, &opts(TexelFormat::R8), None).unwrap();
    let q = bake(Kind::PointLight, &opts(TexelFormat::Rgba8), None).unwrap();
    assert_eq!(q.semantics, ChannelSemantics::Scalar);
    let (Samples::U8(r), Samples::U8(q)) = (r.data(), q.data()) else {
        panic!("u8 expected")
    };
    for (a, px) in r.iter().zip(q.chunks_exact(4)) {
        assert_eq!(px, [*a; 4]);
    }
}

#[test]
fn float_and_unorm_formats_agree() {
    let opts = |format| BakeOptions {
        size: Some(16),
        format: Some(format),
        ..Default::default()
    };
    for kind in [Kind::Turbulence, Kind::SpecularLut, Kind::MarschnerLobb] {
        let f = bake(kind, &opts(TexelFormat::R32f), None).unwrap();
        let u = bake(kind, &opts(TexelFormat::R16), None).unwrap();
        let h = bake(kind, &opts(TexelFormat::R16f), None).unwrap();
        for i in 0..f.data().len() {
            let x = f.data().get(i, false);
            assert!((u.data().get(i, true) - x).abs() <= 0.5 / 65535.0 + 1e-7);
            assert!((h.data().get(i, false) - x).abs() <= 1.0 / 2048.0);
        }
    }
}

#[test]
fn bad_options_are_refused_with_reasons() {
    let o = |f: fn(&mut BakeOptions)| {
        let mut o = BakeOptions::default();
        f(&mut o);
        o
    };
    assert_eq!(
        bake(Kind::Sphere, &o(|o| o.size = Some(0)), None).unwrap_err(),
        BakeError::Size(0)
    );
    assert_eq!(
        bake(Kind::Sphere, &o(|o| o.size = Some(MAX_SIZE + 1)), None).unwrap_err(),
        BakeError::Size(MAX_SIZE + 1)
    );
    for (kind, opts) in [
        (Kind::Noise, o(|o| o.frequency = 0)),
        (Kind::Turbulence, o(|o| o.octaves = 0)),
        (Kind::Turbulence, o(|o| o.octaves = 17)),
        (
            Kind::Marble,
            o(|o| {
                o.frequency = 4096;
                o.octaves = 16
            }),
        ),
        (Kind::SpecularLut, o(|o| o.kmax = f64::NAN)),
        (Kind::SpecularLut, o(|o| o.kmax = 0.5)),
        (Kind::TubeLight, o(|o| o.radius = Some(0.0))),
        (Kind::TubeLight, o(|o| o.a = [f64::INFINITY, 0.0, 0.0])),
        (Kind::PointLight, o(|o| o.radius = Some(f64::NAN))),
        (Kind::PointLight, o(|o| o.falloff_k = -1.0)),
    ] {
        let e = bake(kind, &opts, None).unwrap_err();
        assert!(matches!(e, BakeError::Option(_)), "{kind}: {e}");
    }
}

#[test]
fn progress_is_called_once_per_slice() {
    let count = AtomicU32::new(0);
    let p = || {
        count.fetch_add(1, Ordering::Relaxed);
    };
    let opts = BakeOptions {
        size: Some(20),
        ..Default::default()
    };
    bake(Kind::Noise, &opts, Some(&p)).unwrap();
    assert_eq!(count.load(Ordering::Relaxed), 20);
    bake(Kind::Sphere, &opts, Some(&p)).unwrap();
    assert_eq!(count.load(Ordering::Relaxed), 40);
}

#[test]
fn default_volume_is_periodic_turbulence() {
    let v = default_volume();
    assert_eq!(v.dims(), Dims::new(64, 64, 64));
    assert_eq!(v.channels, 1);
    assert!(v
        .metadata
        .iter()
        .any(|(k, val)| k == "kind" && val == "turbulence"));
    assert!(v
        .metadata
        .iter()
        .any(|(k, val)| k == "periodic" && val == "true"));
}

#[test]
fn names_round_trip() {
    for k in Kind::ALL {
        assert_eq!(Kind::parse(k.name()), Some(k));
    }
    for f in TexelFormat::ALL {
        assert_eq!(TexelFormat::parse(&f.name().to_uppercase()), Some(f));
    }
    assert_eq!(Kind::parse("cube"), None);
    assert_eq!(TexelFormat::parse("bc1"), None);
}

#[test]
fn raw_output_is_the_bare_voxels_x_fastest() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("tube.raw");
    let opts = BakeOptions {
        size: Some(10),
        ..Default::default()
    };
    let v = bake(Kind::TubeLight, &opts, None).unwrap();
    crate::formats::save(&v, &p, &crate::formats::SaveOptions::default()).unwrap();
    let bytes = std::fs::read(&p).unwrap();
    assert_eq!(bytes.len(), 10 * 10 * 10 * 4);
    assert_eq!(bytes, v.data().as_bytes());
    // x fastest: voxel (i,j,k) channel c at ((k*10 + j)*10 + i)*4 + c.
    let (i, j, k) = (7, 2, 5);
    for c in 0..4u8 {
        let b = bytes[((k * 10 + j) * 10 + i) * 4 + c as usize];
        assert_eq!(b as f32 / 255.0, v.value(i as u32, j as u32, k as u32, c));
    }
    // And it reads back through the raw loader.
    let lo = crate::formats::LoadOptions {
        raw: Some(crate::formats::RawLayout {
            dims: Dims::new(10, 10, 10),
            sample_type: SampleType::U8,
            channels: 4,
            big_endian: false,
        }),
        ..Default::default()
    };
    let back = crate::formats::load(&p, &lo).unwrap();
    assert_eq!(back.data(), v.data());
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, vec![std::ffi::OsString::from("tube.raw")]);
}
