use super::*;
use crate::bake::{bake, BakeOptions, Kind, TexelFormat};

fn baked(kind: Kind, format: TexelFormat) -> Volume {
    let o = BakeOptions {
        size: Some(16),
        format: Some(format),
        ..Default::default()
    };
    bake(kind, &o, None).unwrap()
}

/// The volume as a file with no room for a recipe (DDS, raw) gives it.
fn anonymous(mut v: Volume) -> Volume {
    v.recipe = None;
    v.metadata.clear();
    v.format = "dds".into();
    v
}

#[test]
fn the_recipe_decides_first() {
    let cases = [
        (Kind::Marble, TexelFormat::Rgba8, Use::Solid),
        (Kind::TubeLight, TexelFormat::Rgba8, Use::LightVector),
        (Kind::PointLight, TexelFormat::R8, Use::Attenuation),
        (Kind::Turbulence, TexelFormat::R8, Use::Solid),
        (Kind::SpecularLut, TexelFormat::R8, Use::Specular),
    ];
    for (kind, format, want) in cases {
        let v = baked(kind, format);
        assert!(v.recipe.is_some(), "{kind}");
        // The name says LUT, the recipe says otherwise: the recipe wins.
        assert_eq!(default_use(&v, "lut.ktx2", None), want, "{kind}");
    }
}

#[test]
fn without_a_recipe_the_data_decides() {
    let tube = anonymous(baked(Kind::TubeLight, TexelFormat::Rgba8));
    assert!(decodes_to_unit_vectors(&tube));
    assert_eq!(default_use(&tube, "tube.dds", None), Use::LightVector);
    let marble = anonymous(baked(Kind::Marble, TexelFormat::Rgba8));
    assert!(!decodes_to_unit_vectors(&marble));
    assert_eq!(default_use(&marble, "marble.dds", None), Use::Solid);
    let point = anonymous(baked(Kind::PointLight, TexelFormat::R8));
    assert_eq!(default_use(&point, "light.dds", None), Use::Attenuation);
    let noise = anonymous(baked(Kind::Turbulence, TexelFormat::R8));
    assert_eq!(default_use(&noise, "noise.dds", None), Use::Solid);
    let lut = anonymous(baked(Kind::SpecularLut, TexelFormat::R8));
    assert_eq!(default_use(&lut, "spec_lut.dds", None), Use::Specular);
    // A named function says what the file is for.
    let named = Analytic::named("tube-light").unwrap();
    assert_eq!(
        default_use(&marble, "m.dds", Some(&named)),
        Use::LightVector
    );
}

#[test]
fn densities_are_fog() {
    let mut ct = anonymous(baked(Kind::PointLight, TexelFormat::R8));
    ct.metadata.push(("modality".into(), "CT".into()));
    assert_eq!(default_use(&ct, "head.nii", None), Use::Fog);
    let mut smoke = anonymous(baked(Kind::Turbulence, TexelFormat::R32f));
    smoke.format = "vdb".into();
    assert_eq!(default_use(&smoke, "smoke.vdb", None), Use::Fog);
}

#[test]
fn every_use_has_a_stage_that_parses() {
    for u in Use::ALL {
        let s = u.stage();
        assert!(
            super::super::Placement::parse(s.placement).is_some(),
            "{u:?}"
        );
        assert_eq!(s.bump > 0.0, s.shape == Shape::Wall, "{u:?}");
    }
    assert_eq!(Use::LightVector.stage().shape, Shape::Wall);
    assert_eq!(Use::Solid.stage().shape, Shape::Vase);
    assert_eq!(Use::Attenuation.stage().shape, Shape::Floor);
}
