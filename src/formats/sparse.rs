//! What OpenVDB and NanoVDB grids share once read: which grid to open,
//! how `info` lists them, and the dense volume of a grid's active box.
//!
//! A sparse grid's integer coordinates can be negative; volscope indexes
//! from 0, so voxel 0 is the box minimum (`index_origin`) and the volume's
//! world transform is the grid's composed with that offset.

use super::{FormatError, Result};
use crate::volume::{ActiveStats, Dims, Frame, Grid, Samples, SourceFacts, Volume};
use serde_json::json;

/// A grid whose dense box is over the memory cap: the box, and the cube
/// of f32 voxels the cap would hold, so the user knows how far off it is.
pub fn too_large(dims: [u64; 3], needed: u64, cap: u64) -> FormatError {
    // A hostile box's sides can multiply past u64 (a fuzz find).
    let voxels = dims.iter().fold(1u64, |a, &n| a.saturating_mul(n));
    let per_voxel = (needed / voxels.max(1)).max(4);
    let side = ((cap / per_voxel) as f64).cbrt().floor() as u64;
    FormatError::TooLarge {
        what: format!(
            "the grid's dense {}x{}x{} box (the cap holds about {side}³ voxels of it)",
            dims[0], dims[1], dims[2]
        ),
        needed,
        cap,
    }
}

/// One grid of a file, as `info` lists it and as the choice rule needs it.
#[derive(Debug, Clone)]
pub struct GridSummary {
    /// The grid's name (names repeat in real files).
    pub name: String,
    /// Value type as the format names it ("float", "Fp8", "vec3s"...).
    pub value_type: String,
    /// "fog volume", "level set", "staggered" or "unknown".
    pub class: String,
    /// Active voxels, tiles counted by the voxels they cover.
    pub active_voxels: u64,
    /// Inclusive active (or index) bounding box; None when empty.
    pub bbox: Option<([i32; 3], [i32; 3])>,
    /// The value where no node exists.
    pub background: Vec<f32>,
    /// World size of one voxel.
    pub voxel_size: [f64; 3],
    /// The transform's kind ("UniformScaleTranslateMap"...).
    pub map: String,
    /// Row-major world = M · [i, j, k, 1] for the grid's own coordinates.
    pub world_from_index: [[f64; 4]; 4],
    /// A float grid (float, half, double or a quantised float).
    pub is_float: bool,
    /// A points grid: particles, not voxels.
    pub is_points: bool,
}

impl GridSummary {
    /// The object `info --json` lists under `grids`.
    pub fn to_json(&self) -> serde_json::Value {
        json!({
            "name": self.name,
            "type": self.value_type,
            "class": self.class,
            "active_voxels": self.active_voxels,
            "bbox": self.bbox.map(|(a, b)| [a, b]),
            "background": self.background,
            "voxel_size": self.voxel_size,
            "map": self.map,
            "world_from_index": self.world_from_index,
        })
    }
}

/// The grid to open: `choice` is a name (the first grid of that name) or a
/// 0-based index; without it, the first fog volume, else the first float
/// grid, else the first grid (whose load then says what is wrong with it).
pub fn pick(grids: &[GridSummary], choice: Option<&str>) -> Result<usize> {
    let list = || {
        grids
            .iter()
            .enumerate()
            .map(|(i, g)| format!("{i} {}", g.name))
            .collect::<Vec<_>>()
            .join(", ")
    };
    if grids.is_empty() {
        return Err(FormatError::invalid("the file holds no grids"));
    }
    if let Some(c) = choice {
        if let Some(i) = grids.iter().position(|g| g.name == c) {
            return Ok(i);
        }
        return match c.parse::<usize>() {
            Ok(i) if i < grids.len() => Ok(i),
            _ => Err(FormatError::invalid(format!(
                "--grid {c}: no grid of that name or index (the file has {})",
                list()
            ))),
        };
    }
    let usable = |g: &&GridSummary| g.active_voxels > 0 && !g.is_points;
    if let Some(i) = grids
        .iter()
        .position(|g| usable(&g) && g.class == "fog volume")
    {
        return Ok(i);
    }
    if let Some(i) = grids.iter().position(|g| usable(&g) && g.is_float) {
        return Ok(i);
    }
    Ok(grids.iter().position(|g| usable(&g)).unwrap_or(0))
}

/// The dense box of one grid, as read.
pub struct DenseBox {
    /// The grid's coordinates of voxel 0.
    pub min: [i32; 3],
    /// Voxels along x, y, z.
    pub dims: [u32; 3],
    /// 1 or 3.
    pub channels: u8,
    /// x fastest, channels interleaved.
    pub values: Vec<f32>,
    /// Over active voxels.
    pub active_stats: Option<(f64, f64, f64)>,
}

/// The volume of grid `index` of `grids`, from its dense box.
pub fn to_volume(
    format: &str,
    grids: &[GridSummary],
    index: usize,
    dense: DenseBox,
    extra: Vec<(String, String)>,
) -> Result<Volume> {
    let g = &grids[index];
    let [w, h, d] = dense.dims;
    let dims = Dims::new(w, h, d);
    let m = g.world_from_index;
    let min = dense.min.map(f64::from);
    let cols = [0, 1, 2].map(|c| [m[0][c], m[1][c], m[2][c]]);
    let origin =
        [0, 1, 2].map(|r| m[r][0] * min[0] + m[r][1] * min[1] + m[r][2] * min[2] + m[r][3]);
    let grid = Grid::from_columns(dims, cols, origin, Frame::None);
    let mut v = Volume::with_levels(
        grid,
        dense.channels,
        vec![Samples::F32(dense.values.into())],
    )?;
    v.normalized = false;
    v.format = format.into();
    v.metadata.push(("grid".into(), g.name.clone()));
    v.metadata.push(("value type".into(), g.value_type.clone()));
    v.metadata.push(("class".into(), g.class.clone()));
    v.metadata.push((
        "background".into(),
        g.background
            .iter()
            .map(|b| b.to_string())
            .collect::<Vec<_>>()
            .join(", "),
    ));
    if !g.map.is_empty() {
        v.metadata.push(("transform".into(), g.map.clone()));
    }
    v.metadata.extend(extra);
    let t = g.value_type.to_ascii_lowercase();
    if t.starts_with("int") || t.starts_with("uint") {
        v.warnings.push(format!(
            "{} values are held as f32, which is exact only up to 16777216 (2^24) in magnitude",
            g.value_type
        ));
    } else if t.starts_with("double") || t.starts_with("vec3d") {
        v.warnings.push(format!(
            "{} values are held as f32 (about 7 significant digits, range ±3.4e38)",
            g.value_type
        ));
    }
    if grids.len() > 1 {
        v.warnings.push(format!(
            "the file holds {} grids; showing {} \"{}\" (choose with --grid NAME|N)",
            grids.len(),
            index,
            g.name
        ));
    }
    v.source = SourceFacts {
        index_origin: Some(dense.min.map(i64::from)),
        active_voxels: Some(g.active_voxels),
        active_stats: dense
            .active_stats
            .map(|(min, max, mean)| ActiveStats { min, max, mean }),
        chosen: Some((index, g.name.clone())),
        contents_kind: "grids",
        contents: grids.iter().map(GridSummary::to_json).collect(),
    };
    Ok(v)
}

/// Checks shared by the VDB and NanoVDB tests against their reference
/// readers' JSON: probes in the grid's own coordinates and the world
/// point of voxel 0.
#[cfg(test)]
pub(crate) mod reference {
    use crate::volume::Volume;
    use serde_json::Value;

    /// A JSON number, or a bool as 0 or 1.
    pub fn num(v: &Value) -> f64 {
        match v {
            Value::Bool(b) => *b as u8 as f64,
            x => x.as_f64().unwrap(),
        }
    }

    /// A JSON array of integers.
    pub fn ints(v: &Value) -> Vec<i64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_i64().unwrap())
            .collect()
    }

    /// Every probe inside the box reads the reference's value (channels
    /// in turn for vectors), and voxel 0 sits where `world` puts the box
    /// minimum `lo`.
    pub fn probes_and_world(v: &Volume, probes: &Value, world: &Value, lo: &[i64], what: &str) {
        let dims = v.dims().to_array();
        for p in probes.as_array().unwrap() {
            let ijk = ints(&p["ijk"]);
            let at: Vec<i64> = (0..3).map(|a| ijk[a] - lo[a]).collect();
            if (0..3).any(|a| at[a] < 0 || at[a] >= dims[a] as i64) {
                continue;
            }
            let want: Vec<f64> = match &p["value"] {
                Value::Array(xs) => xs.iter().map(num).collect(),
                x => vec![num(x)],
            };
            for (c, w) in want.iter().enumerate() {
                let got = v.value(at[0] as u32, at[1] as u32, at[2] as u32, c as u8);
                assert_eq!(got, *w as f32, "{what} at {ijk:?} channel {c}");
            }
        }
        let w0 = v.grid.world_from_voxel([0.0; 3]);
        for r in 0..3 {
            let row: Vec<f64> = world[r].as_array().unwrap().iter().map(num).collect();
            let want =
                row[0] * lo[0] as f64 + row[1] * lo[1] as f64 + row[2] * lo[2] as f64 + row[3];
            assert!((w0[r] - want).abs() < 1e-9, "{what}: world {w0:?}");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_box_whose_voxel_count_overflows_still_gets_its_message() {
        // A fuzz find: the sides' product overflowed u64.
        let e = too_large([1 << 30, 1 << 30, 1 << 30], u64::MAX, 64 << 20);
        let s = e.to_string();
        assert!(s.contains("1073741824x1073741824x1073741824"), "{s}");
        assert!(s.contains("the cap holds about"), "{s}");
    }

    fn g(name: &str, class: &str, float: bool, active: u64) -> GridSummary {
        GridSummary {
            name: name.into(),
            value_type: if float { "float" } else { "int32" }.into(),
            class: class.into(),
            active_voxels: active,
            bbox: Some(([0; 3], [1; 3])),
            background: vec![0.0],
            voxel_size: [1.0; 3],
            map: String::new(),
            world_from_index: [
                [1.0, 0.0, 0.0, 0.0],
                [0.0, 1.0, 0.0, 0.0],
                [0.0, 0.0, 1.0, 0.0],
                [0.0, 0.0, 0.0, 1.0],
            ],
            is_float: float,
            is_points: false,
        }
    }

    #[test]
    fn the_default_is_the_first_fog_volume_else_the_first_float_grid() {
        let grids = [
            g("mask", "unknown", false, 5),
            g("heat", "unknown", true, 5),
            g("density", "fog volume", true, 5),
        ];
        assert_eq!(pick(&grids, None).unwrap(), 2);
        assert_eq!(pick(&grids[..2], None).unwrap(), 1);
        // An empty fog grid is passed over.
        let grids = [
            g("density", "fog volume", true, 0),
            g("heat", "unknown", true, 5),
        ];
        assert_eq!(pick(&grids, None).unwrap(), 1);
    }

    #[test]
    fn a_name_picks_the_first_of_that_name_and_a_number_an_index() {
        let grids = [
            g("density", "fog volume", true, 5),
            g("density", "fog volume", true, 7),
        ];
        assert_eq!(pick(&grids, Some("density")).unwrap(), 0);
        assert_eq!(pick(&grids, Some("1")).unwrap(), 1);
        let e = pick(&grids, Some("7")).unwrap_err().to_string();
        assert!(e.contains("0 density, 1 density"), "{e}");
    }

    #[test]
    fn integer_and_double_grids_say_they_are_held_as_f32() {
        let dense = || DenseBox {
            min: [0; 3],
            dims: [1, 1, 1],
            channels: 1,
            values: vec![0.0],
            active_stats: None,
        };
        let v = to_volume(
            "vdb",
            &[g("labels", "unknown", false, 1)],
            0,
            dense(),
            Vec::new(),
        )
        .unwrap();
        assert!(
            v.warnings
                .iter()
                .any(|w| w.contains("int32") && w.contains("2^24")),
            "{:?}",
            v.warnings
        );
        let v = to_volume(
            "vdb",
            &[g("d", "fog volume", true, 1)],
            0,
            dense(),
            Vec::new(),
        )
        .unwrap();
        assert!(v.warnings.is_empty(), "{:?}", v.warnings);
    }

    #[test]
    fn voxel_zero_is_the_box_minimum_in_world_space() {
        let mut s = g("d", "fog volume", true, 8);
        s.world_from_index = [
            [0.5, 0.0, 0.0, 4.0],
            [0.0, 0.5, 0.0, 0.0],
            [0.0, 0.0, 0.5, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ];
        let dense = DenseBox {
            min: [-2, 0, 4],
            dims: [2, 2, 2],
            channels: 1,
            values: vec![0.0; 8],
            active_stats: None,
        };
        let v = to_volume("vdb", &[s], 0, dense, Vec::new()).unwrap();
        assert_eq!(v.source.index_origin, Some([-2, 0, 4]));
        assert_eq!(v.grid.world_from_voxel([0.0; 3]), [3.0, 0.0, 2.0]);
        assert_eq!(v.grid.world_from_voxel([1.0, 1.0, 1.0]), [3.5, 0.5, 2.5]);
    }
}
