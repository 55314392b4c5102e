//! Every pipeline variant the renderer can select, built on the test
//! adapter (lavapipe in CI): each target format over each volume source
//! (one texture, the brick pool, chunks) with each table read, and each
//! value of every override a frame sets (channel mode, classification,
//! filter, flags, projection, render mode), plus the bench's ablations and
//! other workgroup shapes. A variant that fails to build is an error of its
//! scope, so each must come back Ok.

mod gpu_common;
use gpu_common::ctx;
use volscope::render::pipelines::Pipelines;
use volscope::render::renderer::TableRead;
use volscope::render::uniforms::FrameUniforms;
use volscope::render::wgsl::VolumeSource;
use volscope::render::TargetFormat;

/// The frame block's override fields of a variant: `modes` (channel mode,
/// classification, filter, flags), projection (1 perspective) and render
/// mode.
fn frame(modes: [u32; 4], perspective: bool, render_mode: u32) -> FrameUniforms {
    let mut u: FrameUniforms = bytemuck::Zeroable::zeroed();
    u.modes = modes;
    u.eye[3] = f32::from(u8::from(perspective));
    u.mode[0] = render_mode;
    u
}

/// The base variant and each override's every value with the others at
/// the base: channel modes 0-8, post and pre-integrated, three filters,
/// flags (premultiplied, mirror-once, brick skipping, 1-4 channels), both
/// projections, render modes 0-5, and MIP and MinIP skipping bricks, MIP
/// depth-cued.
fn variants(compute: bool) -> Vec<FrameUniforms> {
    let base = [0u32, 0, 1, 1 << 8];
    let mut out = vec![frame(base, false, 0)];
    for c in 0..=8 {
        out.push(frame([c, base[1], base[2], base[3]], false, 0));
    }
    for f in 0..=2 {
        out.push(frame([base[0], 1, f, base[3]], false, 0));
    }
    for flags in [1, 14, 16, 2 << 8, 4 << 8 | 16 | 1] {
        out.push(frame([base[0], base[1], base[2], flags], false, 0));
    }
    out.push(frame(base, true, 0));
    if compute {
        for m in 1..=5 {
            out.push(frame(base, m % 2 == 0, m));
        }
        // MIP and MinIP skipping bricks by their bounds, and depth-cued
        // MIP (DEPTH_CUED), which bakes its own pipeline.
        let skipping = [base[0], base[1], base[2], base[3] | 16];
        out.push(frame(skipping, true, 1));
        out.push(frame(skipping, false, 2));
        let mut cued = frame(skipping, true, 1);
        cued.mode_params[1] = 2.0;
        out.push(cued);
    }
    out
}

fn sources() -> [VolumeSource; 4] {
    [
        VolumeSource::Texture,
        VolumeSource::Paged,
        VolumeSource::Chunks(1),
        VolumeSource::Chunks(3),
    ]
}

#[test]
fn every_variant_the_renderer_can_select_builds() {
    let c = ctx();
    let mut built = 0;
    for table in TableRead::ALL {
        let p = Pipelines::new(c, [8, 8], table, Vec::new())
            .unwrap_or_else(|e| panic!("table {}: {e}", table.name()));
        for f in TargetFormat::ALL {
            for (i, source) in sources().into_iter().enumerate() {
                // Every override value on one module a format, the base
                // variant on the rest.
                let all = i == TargetFormat::ALL.iter().position(|x| *x == f).unwrap();
                let vs = if all {
                    variants(true)
                } else {
                    variants(true)[..1].to_vec()
                };
                for u in &vs {
                    c.scoped("a compute variant", || p.compute(c, f, source, u))
                        .unwrap_or_else(|e| {
                            panic!("{f:?} {source:?} table {} {:?}: {e}", table.name(), u.modes)
                        });
                    built += 1;
                }
            }
            if f == TargetFormat::Rgba32f && !c.caps.f32_blendable {
                continue;
            }
            for u in variants(false) {
                c.scoped("a raster variant", || p.raster(c, f, &u))
                    .and_then(|r| r)
                    .unwrap_or_else(|e| panic!("raster {f:?} {:?}: {e}", u.modes));
                built += 1;
            }
        }
    }
    // The bench's ablations and other workgroup shapes.
    for (wg, ablate) in [
        ([8, 8], 1),
        ([8, 8], 2),
        ([8, 8], 4),
        ([8, 8], 12),
        ([16, 16], 0),
        ([8, 16], 0),
    ] {
        let p = Pipelines::new(
            c,
            wg,
            TableRead::Texture,
            vec![("ABLATE", f64::from(ablate))],
        )
        .unwrap_or_else(|e| panic!("{wg:?} ablate {ablate}: {e}"));
        for source in sources() {
            c.scoped("an ablated variant", || {
                p.compute(c, TargetFormat::Rgba16f, source, &variants(true)[0])
            })
            .unwrap_or_else(|e| panic!("{wg:?} ablate {ablate} {source:?}: {e}"));
            built += 1;
        }
    }
    eprintln!("{built} pipelines built");
    assert!(built > 150, "{built}");
}

#[test]
fn an_override_the_modules_do_not_declare_is_refused() {
    // A misspelt override is an error when the pipelines are built, not a
    // variant silently left at its default.
    let c = ctx();
    let p = Pipelines::new(c, [8, 8], TableRead::Texture, vec![("ABLATES", 1.0)]);
    assert!(p.is_err(), "an unknown override was accepted");
}
