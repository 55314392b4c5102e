//! Every shader under shaders/ parsed and validated with naga, as the
//! pipelines compose them; no GPU needed.

use volscope::render::chunks::chunked_source;
use volscope::render::fog_pass::FOG_WGSL;
use volscope::render::probe::PROBE_WGSL;
use volscope::render::renderer::{
    ablation_patch, apply_patch, compute_source, compute_source_with, raster_source, TableRead,
    ABLATIONS, COMMON_WGSL, MODES_WGSL,
};
use volscope::render::scene_pass::SCENE_WGSL;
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
            "scene.wgsl",
            "slice_compute.wgsl",
            "slice_raster.wgsl",
            "texel_probe.wgsl",
            "volume_common.wgsl",
            "volume_modes.wgsl"
        ],
        "a shader file was added or removed: validate it here"
    );
    validate("volume_common.wgsl", COMMON_WGSL);
    validate("slice_raster.wgsl", &raster_source());
    validate("volume_modes.wgsl", &format!("{COMMON_WGSL}\n{MODES_WGSL}"));
    for f in TargetFormat::ALL {
        validate(
            &format!("slice_compute.wgsl ({})", f.wgsl()),
            &compute_source(f),
        );
    }
    validate("plane.wgsl", PLANE_WGSL);
    validate("fog.wgsl", FOG_WGSL);
    // The streamed march through the brick pool.
    validate(
        "slice_compute.wgsl (paged)",
        &volscope::render::paging::paged_source(&compute_source(TargetFormat::Rgba32f)),
    );
    // The chunked march for volumes past the 3D limit (1, 3 and 34 chunks).
    for n in [1, 3, 34] {
        validate(
            &format!("slice_compute.wgsl ({n} chunks)"),
            &chunked_source(&compute_source(TargetFormat::Rgba32f), n),
        );
    }
    // Every ablation of `volscope perf --ablate` finds its lines and still
    // validates.
    for name in ABLATIONS {
        let patch = ablation_patch(name).unwrap();
        let src = apply_patch(&compute_source(TargetFormat::Rgba32f), &patch)
            .unwrap_or_else(|| panic!("{name}: a replaced line is not in the source once"));
        validate(&format!("slice_compute.wgsl ({name})"), &src);
    }
    // Every table read, in the one-texture, paged and chunked marches.
    for t in TableRead::ALL {
        let src = apply_patch(&compute_source(TargetFormat::Rgba32f), t.patch())
            .unwrap_or_else(|| panic!("{}: a replaced line is not in the source once", t.name()));
        validate(&format!("slice_compute.wgsl (table {})", t.name()), &src);
        validate(
            &format!("slice_compute.wgsl (paged, table {})", t.name()),
            &volscope::render::paging::paged_source(&src),
        );
        validate(
            &format!("slice_compute.wgsl (3 chunks, table {})", t.name()),
            &chunked_source(&src, 3),
        );
    }
    validate("scene.wgsl", SCENE_WGSL);
    validate("texel_probe.wgsl", PROBE_WGSL);
    // Other workgroup shapes, as `volscope perf --workgroups` builds them.
    for wg in [[16, 16], [32, 8]] {
        validate(
            &format!("slice_compute.wgsl ({wg:?})"),
            &compute_source_with(TargetFormat::Rgba32f, wg),
        );
    }
}

#[test]
fn uniform_blocks_match_their_rust_mirrors() {
    // naga's layout of `struct Frame` / `struct Plane` must equal the Rust
    // structs' sizes (the Rust side asserts each at compile time).
    let size = |n: usize| n as u32;
    for (src, name, size) in [
        (
            raster_source(),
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
