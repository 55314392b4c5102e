//! Grid transforms: the serialised `math::MapBase` subclasses of OpenVDB's `math/Maps.h`,
//! turned into one world-from-index matrix for the linear maps.
//!
//! Each map writes its own fields, so a reader must know every map it meets to find the
//! bytes after it. Linear maps become a 4×4 matrix; the frustum map is parsed (so the rest of
//! the grid stays readable) but flagged non-linear, since no matrix describes it.

use super::bytes::Reader;
use super::parse::VdbError;

/// A grid's index-to-world mapping (its map's name is read separately, by the caller).
#[derive(Clone, Debug)]
pub(super) struct Transform {
    /// False for the frustum map, whose matrix below is only its affine second map.
    pub linear: bool,
    /// Row-major, column-vector convention: world = M · [i, j, k, 1].
    pub matrix: [[f64; 4]; 4],
    /// Lengths of the index axes in world units (OpenVDB's `voxelSize()` for linear maps).
    pub voxel_size: [f64; 3],
}

/// Reads a map name and the map that follows it.
pub(super) fn read_transform(r: &mut Reader) -> Result<Transform, VdbError> {
    let map_type = r.string("map type")?;
    if map_type == "NonlinearFrustumMap" {
        let _bbox: [f64; 6] = r.f64s("frustum bounding box")?;
        let _taper_depth: [f64; 2] = r.f64s("frustum taper and depth")?;
        let second = r.string("frustum second map type")?;
        let matrix = read_linear(r, &second)?;
        return Ok(Transform {
            linear: false,
            voxel_size: axis_lengths(&matrix),
            matrix,
        });
    }
    let matrix = read_linear(r, &map_type)?;
    Ok(Transform {
        linear: true,
        voxel_size: axis_lengths(&matrix),
        matrix,
    })
}

/// Reads one linear map's fields and returns its matrix in the column-vector convention.
fn read_linear(r: &mut Reader, map_type: &str) -> Result<[[f64; 4]; 4], VdbError> {
    let mut m = identity();
    match map_type {
        // Both store a Mat4d in OpenVDB's row-vector convention (p' = p · M), so transpose.
        "AffineMap" | "UnitaryMap" => {
            let v: [f64; 16] = r.f64s("affine matrix")?;
            for (row, out) in m.iter_mut().enumerate() {
                for (col, x) in out.iter_mut().enumerate() {
                    *x = v[col * 4 + row];
                }
            }
        }
        // scale, voxel size, inverse scale, inverse scale squared, inverse twice scale
        "ScaleMap" | "UniformScaleMap" => {
            let v: [f64; 15] = r.f64s("scale map")?;
            set_scale(&mut m, [v[0], v[1], v[2]]);
        }
        // translation, then the five scale vectors
        "ScaleTranslateMap" | "UniformScaleTranslateMap" => {
            let v: [f64; 18] = r.f64s("scale-translate map")?;
            set_scale(&mut m, [v[3], v[4], v[5]]);
            set_translation(&mut m, [v[0], v[1], v[2]]);
        }
        "TranslationMap" => {
            let v: [f64; 3] = r.f64s("translation map")?;
            set_translation(&mut m, v);
        }
        other => {
            return Err(VdbError::Unsupported(format!(
                "transform map {other:?} is not one this reader knows"
            )))
        }
    }
    Ok(m)
}

fn identity() -> [[f64; 4]; 4] {
    let mut m = [[0.0; 4]; 4];
    for (i, row) in m.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    m
}

fn set_scale(m: &mut [[f64; 4]; 4], s: [f64; 3]) {
    for (i, v) in s.into_iter().enumerate() {
        m[i][i] = v;
    }
}

fn set_translation(m: &mut [[f64; 4]; 4], t: [f64; 3]) {
    for (i, v) in t.into_iter().enumerate() {
        m[i][3] = v;
    }
}

/// World length of each index axis: the norms of the matrix's first three columns.
fn axis_lengths(m: &[[f64; 4]; 4]) -> [f64; 3] {
    let mut out = [0.0; 3];
    for (c, v) in out.iter_mut().enumerate() {
        *v = (0..3).map(|r| m[r][c] * m[r][c]).sum::<f64>().sqrt();
    }
    out
}
