//! The volume shaders as they run: whole WGSL files composed in a fixed
//! order, never edited. A module is the common prelude
//! (volume_common.wgsl), one volume source (one texture, the brick pool or
//! chunks), and the pipeline's body; the compute body has a target-format
//! declaration and the non-composite modes before it. Variants within a
//! module are `override` constants (channel mode, classification, filter,
//! flags, projection, render mode, depth cue, table read, workgroup shape,
//! the bench's ablations and the tests' count of skipped samples), set when
//! a pipeline is built (`renderer::Pipelines`).

use super::TargetFormat;

/// Frame block, bindings, sampling and classification, shared by both
/// paths.
pub const COMMON: &str = include_str!("../../shaders/volume_common.wgsl");
/// `sample_coord` and `volume_dims` over the single 3D texture.
pub const SOURCE_TEXTURE: &str = include_str!("../../shaders/source_texture.wgsl");
/// The same over the brick pool and its page table ([`super::paging`]).
pub const SOURCE_PAGED: &str = include_str!("../../shaders/source_paged.wgsl");
/// The same over chunk textures ([`super::chunks`]).
pub const SOURCE_CHUNKS: &str = include_str!("../../shaders/source_chunks.wgsl");
/// `sample_coord` of the two sources above, which read level by level.
pub const SOURCE_LEVELS: &str = include_str!("../../shaders/source_levels.wgsl");
/// The raster path's vertex and fragment stages.
pub const RASTER: &str = include_str!("../../shaders/slice_raster.wgsl");
/// Projections, the iso-surface and lighting of the compute path.
pub const MODES: &str = include_str!("../../shaders/volume_modes.wgsl");
/// The compute path's march.
pub const COMPUTE: &str = include_str!("../../shaders/slice_compute.wgsl");

/// Where a compute module reads the volume from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum VolumeSource {
    /// One 3D texture (group 0).
    Texture,
    /// The brick pool (group 2).
    Paged,
    /// This many chunk textures (group 2).
    Chunks(usize),
}

/// The output image's declaration for target format `f`.
pub fn target(f: TargetFormat) -> &'static str {
    match f {
        TargetFormat::Rgba8 => include_str!("../../shaders/target_rgba8.wgsl"),
        TargetFormat::Rgba16f => include_str!("../../shaders/target_rgba16f.wgsl"),
        TargetFormat::Rgba32f => include_str!("../../shaders/target_rgba32f.wgsl"),
    }
}

/// The raster module.
pub fn raster() -> String {
    [COMMON, SOURCE_TEXTURE, RASTER].join("\n")
}

/// The compute module for target format `f` reading `source`.
pub fn compute(f: TargetFormat, source: VolumeSource) -> String {
    let levelled;
    let source = match source {
        VolumeSource::Texture => SOURCE_TEXTURE,
        VolumeSource::Paged => {
            levelled = format!("{SOURCE_PAGED}\n{SOURCE_LEVELS}");
            &levelled
        }
        VolumeSource::Chunks(n) => {
            levelled = format!("{}\n{SOURCE_CHUNKS}\n{SOURCE_LEVELS}", chunk_bindings(n));
            &levelled
        }
    };
    [COMMON, source, target(f), MODES, COMPUTE].join("\n")
}

/// The declarations of `n` chunk textures (group 2, bindings 1 to n) and
/// the `chunk_sample` that picks one: the bind group holds one texture a
/// chunk (WGSL has no arrays of textures without a device feature), so
/// these are declared per chunk count, as the layout is.
pub fn chunk_bindings(n: usize) -> String {
    let mut s = String::new();
    for i in 0..n {
        s += &format!(
            "@group(2) @binding({}) var chunk_{i}: texture_3d<f32>;\n",
            i + 1
        );
    }
    s += "fn chunk_sample(i: u32, t: vec3<f32>) -> vec4<f32> {\n    switch i {\n";
    for i in 0..n {
        s += &format!(
            "        case {i}u: {{ return textureSampleLevel(chunk_{i}, volume_smp, t, 0.0); }}\n"
        );
    }
    s + "        default: { return vec4<f32>(0.0); }\n    }\n}\n"
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_module_parses_and_reads_the_volume_through_its_source() {
        let single = "textureSampleLevel(volume_tex";
        for f in TargetFormat::ALL {
            let t = compute(f, VolumeSource::Texture);
            assert_eq!(t.matches(single).count(), 1, "{f:?}");
            assert!(t.contains(f.wgsl()));
            // The pool falls back to the single texture where nothing is
            // resident yet; chunks never read it.
            let p = compute(f, VolumeSource::Paged);
            assert!(p.contains("fn sample_level(t: vec3<f32>, want: u32)"));
            assert_eq!(p.matches(single).count(), 1);
            let c = compute(f, VolumeSource::Chunks(3));
            assert_eq!(c.matches(single).count(), 0);
            assert!(c.contains("var chunk_2: texture_3d<f32>;"));
            for src in [t, p, c] {
                naga::front::wgsl::parse_str(&src).unwrap();
            }
        }
        naga::front::wgsl::parse_str(&raster()).unwrap();
    }
}
