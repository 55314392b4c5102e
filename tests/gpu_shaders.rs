//! Every shader under shaders/ parsed and validated with naga, as the
//! pipelines compose them; no GPU needed.

use volscope::render::fog_pass::FOG_WGSL;
use volscope::render::probe::PROBE_WGSL;
use volscope::render::scene_pass::SCENE_WGSL;
use volscope::render::wgsl::{self, VolumeSource, COMMON, MODES, SOURCE_TEXTURE};
use volscope::render::{plane::PLANE_WGSL, TargetFormat};

fn validate(name: &str, src: &str) {
    let module = naga::front::wgsl::parse_str(src)
        .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(src)));
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(&module)
    .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(src)));
}

#[test]
fn every_wgsl_file_validates_as_composed() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".wgsl"))
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "fog.wgsl",
            "plane.wgsl",
            "resolve.wgsl",
            "scene.wgsl",
            "slice_compute.wgsl",
            "slice_raster.wgsl",
            "source_chunks.wgsl",
            "source_levels.wgsl",
            "source_paged.wgsl",
            "source_texture.wgsl",
            "target_rgba16f.wgsl",
            "target_rgba32f.wgsl",
            "target_rgba8.wgsl",
            "texel_probe.wgsl",
            "volume_common.wgsl",
            "volume_modes.wgsl"
        ],
        "a shader file was added or removed: validate it here"
    );
    validate("volume_common.wgsl", &format!("{COMMON}\n{SOURCE_TEXTURE}"));
    validate("slice_raster.wgsl", &wgsl::raster());
    validate(
        "volume_modes.wgsl",
        &format!("{COMMON}\n{SOURCE_TEXTURE}\n{MODES}"),
    );
    // Every compute module the renderer composes: each target format over
    // one texture, the brick pool, and 1, 3 and 34 chunks.
    for f in TargetFormat::ALL {
        for source in [
            VolumeSource::Texture,
            VolumeSource::Paged,
            VolumeSource::Chunks(1),
            VolumeSource::Chunks(3),
            VolumeSource::Chunks(34),
        ] {
            validate(
                &format!("slice_compute.wgsl ({}, {source:?})", f.wgsl()),
                &wgsl::compute(f, source),
            );
        }
    }
    validate("plane.wgsl", PLANE_WGSL);
    validate("fog.wgsl", FOG_WGSL);
    validate("scene.wgsl", SCENE_WGSL);
    validate("texel_probe.wgsl", PROBE_WGSL);
    validate("resolve.wgsl", volscope::render::promote::RESOLVE_WGSL);
}

#[test]
fn no_shader_source_is_edited_before_it_runs() {
    // Composition only: every module is whole files joined in order, so
    // each file's text is in the module as written.
    let m = wgsl::compute(TargetFormat::Rgba16f, VolumeSource::Paged);
    for file in [
        COMMON,
        wgsl::SOURCE_PAGED,
        wgsl::SOURCE_LEVELS,
        MODES,
        wgsl::COMPUTE,
    ] {
        assert!(m.contains(file));
    }
    let r = wgsl::raster();
    for file in [COMMON, SOURCE_TEXTURE, wgsl::RASTER] {
        assert!(r.contains(file));
    }
}

#[test]
fn uniform_blocks_match_their_rust_mirrors() {
    // naga's layout of `struct Frame` / `struct Plane` must equal the Rust
    // structs' sizes (the Rust side asserts each at compile time).
    let size = |n: usize| n as u32;
    for (src, name, size) in [
        (
            wgsl::raster(),
            "Frame",
            size(std::mem::size_of::<volscope::render::uniforms::FrameUniforms>()),
        ),
        (
            PLANE_WGSL.to_string(),
            "Plane",
            size(std::mem::size_of::<volscope::render::plane::PlaneUniforms>()),
        ),
        (SCENE_WGSL.to_string(), "Scene", 288),
        (FOG_WGSL.to_string(), "Fog", 240),
    ] {
        let module = naga::front::wgsl::parse_str(&src).unwrap();
        let ty = module
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some(name))
            .map(|(_, t)| t)
            .unwrap();
        match &ty.inner {
            naga::TypeInner::Struct { span, .. } => assert_eq!(*span, size, "{name}"),
            _ => panic!("{name} is not a struct"),
        }
    }
}
