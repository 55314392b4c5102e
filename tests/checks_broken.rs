//! Deliberately broken variants of the baked volumes fail with the right
//! finding.

use volscope::analysis::{check, CheckOptions, Expect, Severity};
use volscope::bake::{bake, BakeOptions, Kind};
use volscope::volume::{ChannelSemantics, Dims, Samples, Volume};

fn opts(expect: Expect) -> CheckOptions {
    CheckOptions {
        expect: Some(expect),
        ..Default::default()
    }
}

fn tube() -> Volume {
    let mut v = bake(
        Kind::TubeLight,
        &BakeOptions {
            size: Some(32),
            ..Default::default()
        },
        None,
    )
    .unwrap();
    v.semantics = ChannelSemantics::Bx2Vector;
    v
}

fn bytes(v: &Volume) -> Vec<u8> {
    match v.data() {
        Samples::U8(b) => b.clone().into_vec(),
        other => panic!("expected u8 samples, got {:?}", other.sample_type()),
    }
}

#[test]
fn the_clean_tube_light_passes() {
    let r = check(&tube(), &opts(Expect::Vector));
    assert!(r.worst() < Some(Severity::Warn), "{:#?}", r.findings);
}

#[test]
fn vectors_scaled_to_0_9_fail_the_length_check() {
    let v = tube();
    let mut b = bytes(&v);
    for px in b.chunks_exact_mut(4) {
        for c in &mut px[..3] {
            let x = (*c as f64 / 255.0) * 2.0 - 1.0;
            *c = ((0.9 * x) * 127.5 + 127.5).round() as u8;
        }
    }
    let mut s = Volume::new(v.dims(), 4, Samples::U8(b.into())).unwrap();
    s.semantics = ChannelSemantics::Bx2Vector;
    let r = check(&s, &opts(Expect::Vector));
    let f = r.get("vector-length").unwrap();
    assert_eq!(f.severity, Severity::Error, "{f:?}");
    assert!((f.value - 0.1).abs() < 0.01, "{f:?}");
}

#[test]
fn a_y_flipped_tube_light_is_named_a_y_flip() {
    let v = tube();
    let d = v.dims();
    let b = bytes(&v);
    let row = (d.w * 4) as usize;
    let mut flipped = vec![0u8; b.len()];
    for k in 0..d.d as usize {
        for j in 0..d.h as usize {
            let src = (k * d.h as usize + j) * row;
            let dst = (k * d.h as usize + (d.h as usize - 1 - j)) * row;
            flipped[dst..dst + row].copy_from_slice(&b[src..src + row]);
        }
    }
    let mut s = Volume::new(d, 4, Samples::U8(flipped.into())).unwrap();
    s.semantics = ChannelSemantics::Bx2Vector;
    let r = check(&s, &opts(Expect::Vector));
    let f = r.get("axis-flip").expect("a flip is found");
    assert_eq!(f.severity, Severity::Error);
    assert!(f.advice.contains("Y flip"), "{f:?}");
}

#[test]
fn noise_without_a_periodic_lattice_has_a_seam() {
    let o = BakeOptions {
        size: Some(32),
        periodic: false,
        ..Default::default()
    };
    let r = check(&bake(Kind::Noise, &o, None).unwrap(), &opts(Expect::Noise));
    let f = r.get("tiling").unwrap();
    assert_eq!(f.severity, Severity::Warn, "{f:?}");
    let periodic = BakeOptions {
        size: Some(32),
        ..Default::default()
    };
    let r = check(
        &bake(Kind::Noise, &periodic, None).unwrap(),
        &opts(Expect::Noise),
    );
    assert_eq!(r.get("tiling").unwrap().severity, Severity::Info);
}

#[test]
fn a_sphere_sampled_at_texel_corners_is_half_a_texel_off() {
    // The chapter's loop, but starting at x = -1 instead of -1 + 1/N.
    let n = 32u32;
    let mut d = Vec::new();
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let c = |x: u32| -1.0 + 2.0 * x as f32 / n as f32;
                let r2 = c(i) * c(i) + c(j) * c(j) + c(k) * c(k);
                d.push(if r2 > 1.0 {
                    0
                } else {
                    (255.0 * (1.0 - r2)) as u8
                });
            }
        }
    }
    let v = Volume::new(Dims::new(n, n, n), 1, Samples::U8(d.into())).unwrap();
    let r = check(&v, &opts(Expect::Attenuation));
    let f = r.get("centre-offset").expect("offset found");
    assert_eq!(f.severity, Severity::Warn);
    assert!(f.advice.contains("half a texel"), "{f:?}");
    assert!(
        r.get("symmetry").is_none(),
        "a shifted sphere is not mirror-symmetric"
    );
}

#[test]
fn attenuation_that_does_not_reach_zero_warns() {
    let o = BakeOptions {
        size: Some(32),
        radius: Some(2.0),
        ..Default::default()
    };
    let r = check(
        &bake(Kind::PointLight, &o, None).unwrap(),
        &opts(Expect::Attenuation),
    );
    let f = r.get("edge-nonzero").unwrap();
    assert_eq!(f.severity, Severity::Warn, "{f:?}");
}
