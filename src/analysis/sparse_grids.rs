//! Checks of the volumes VDB and NanoVDB grids hold: a fog volume's
//! densities and background, and a level set's narrow band. The grid's
//! class and background come from the file (`class`, `background` in the
//! volume's metadata), so these run only where the file says what it is.

use super::{field::Field, Finding, Severity};
use crate::volume::{kind, Volume};

/// OpenVDB's default half-width of a level set's narrow band, in voxels:
/// what its tools build and what filtering and ray-marching a level set
/// assume is there.
pub const LEVEL_SET_HALF_WIDTH: f64 = 3.0;

fn background(v: &Volume) -> Option<f64> {
    v.metadata
        .iter()
        .find(|(k, _)| k == "background")
        .and_then(|(_, b)| b.split(',').next()?.trim().parse().ok())
}

/// Fog and level-set findings (none for other volumes).
pub fn check(v: &Volume) -> Vec<Finding> {
    let mut out = Vec::new();
    if kind::is_fog(v) {
        let f = Field::channel(v, 0);
        let (mut n, mut worst, mut at) = (0u64, 0.0f64, None);
        for (i, x) in f.values().enumerate() {
            if x < 0.0 {
                n += 1;
                if x < worst {
                    worst = x;
                    at = Some(f.ijk(i));
                }
            }
        }
        if n > 0 {
            let mut fi = Finding::new(
                "negative-density",
                Severity::Warn,
                format!("{n} voxels of this fog volume have a negative density (lowest {worst})"),
                worst,
                0.0,
            )
            .advise("clamp the density at 0 when writing the grid: a negative extinction adds light, and renderers differ in what they do with it");
            fi.voxel = at;
            out.push(fi);
        }
        if let Some(b) = background(v).filter(|&b| b != 0.0) {
            out.push(
                Finding::new(
                    "fog-background",
                    Severity::Warn,
                    format!("the fog volume's background is {b}, not 0"),
                    b,
                    0.0,
                )
                .advise("set the background to 0: outside the grid's nodes every renderer then sees empty space, and the grid's bounds are where the fog ends"),
            );
        }
    }
    if kind::is_level_set(v) {
        if let Some(b) = background(v) {
            let voxel = v.grid.spacing[0];
            let width = b.abs() / voxel;
            let thin = width < LEVEL_SET_HALF_WIDTH - 1e-3;
            out.push(
                Finding::new(
                    "level-set-band",
                    if thin { Severity::Warn } else { Severity::Info },
                    format!(
                        "the level set's narrow band is {width:.3} voxels wide on each side of the surface (background {b} at voxel size {voxel})"
                    ),
                    width,
                    LEVEL_SET_HALF_WIDTH,
                )
                .advise(if thin {
                    "rebuild the level set with a half-width of at least 3 voxels: normals, filtering and ray-marching read distances up to 3 voxels from the surface"
                } else {
                    "the band is wide enough for normals, filtering and ray-marching"
                }),
            );
        }
    }
    out
}
