//! Legacy VTK (`# vtk DataFile Version x.y`) STRUCTURED_POINTS, ASCII or
//! BINARY (always big-endian), versions 1.0 to 5.1.
//!
//! The layout follows VTK's own vtkDataReader, keyword by keyword: the header
//! line, a title line, ASCII|BINARY, `DATASET STRUCTURED_POINTS` with
//! DIMENSIONS or EXTENT, SPACING (or its old name ASPECT_RATIO) and ORIGIN,
//! then POINT_DATA / CELL_DATA sections of SCALARS, COLOR_SCALARS, VECTORS,
//! NORMALS, TENSORS(6), TEXTURE_COORDINATES, GLOBAL_IDS, PEDIGREE_IDS,
//! EDGE_FLAGS, LOOKUP_TABLE and FIELD arrays. Binary values start after the
//! newline that ends their keyword line. Version 5.x METADATA blocks after an
//! array run to the next blank line and are skipped. A DIRECTION line (nine
//! numbers, row-major) is accepted although VTK itself neither writes nor
//! reads one in legacy files.
//!
//! Quirks kept from VTK: ASCII COLOR_SCALARS are floats 0-1 turned into
//! bytes by `(unsigned char)(255·v + 0.5)`, BINARY ones are bytes; `long` is
//! 8 bytes, as VTK reads it on 64-bit Linux and macOS; `vtkIdType` arrays
//! are 4-byte ints in the file.

use super::elements::{
    finite_floats, grid_counts, invalid, truncated, unit_to_u8, Budget, IDENTITY,
};
use super::legacy_values::{decode_name, text, Cursor};
use super::parse::{Array, Association, ImageData, LookupTable, Result, Scalar, VtkError};

pub(super) fn read(bytes: &[u8], budget: &mut Budget) -> Result<ImageData> {
    let (c, version, header, binary) = preamble(bytes)?;
    let mut r = Reader {
        c,
        binary,
        arrays: Vec::new(),
        luts: Vec::new(),
        skipped: Vec::new(),
    };
    r.structured_points()?;
    let (g, section) = r.geometry(budget)?;
    let extent = g.extent.ok_or_else(|| invalid("no DIMENSIONS or EXTENT"))?;
    let (point_dims, points, cells) = grid_counts(&extent)?;
    r.attributes(section, points, cells, budget)?;
    Ok(ImageData {
        extent,
        point_dims,
        origin: g.origin,
        spacing: g.spacing,
        direction: g.direction,
        arrays: r.arrays,
        lookup_tables: r.luts,
        version,
        header,
        storage: if binary {
            "legacy BINARY (big-endian)".into()
        } else {
            "legacy ASCII".into()
        },
        skipped: r.skipped,
    })
}

/// The version line, the title and ASCII or BINARY: the cursor after
/// them, the version, the title, and whether the data is binary.
fn preamble(bytes: &[u8]) -> Result<(Cursor<'_>, String, String, bool)> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let start = bytes
        .iter()
        .position(|b| !b.is_ascii_whitespace())
        .unwrap_or(bytes.len());
    let mut c = Cursor {
        b: bytes,
        pos: start,
    };
    let first = c.line().unwrap_or_default();
    const MAGIC: &[u8] = b"# vtk DataFile Version";
    if first.len() < MAGIC.len() || !first[..MAGIC.len()].eq_ignore_ascii_case(MAGIC) {
        return Err(invalid("first line is not \"# vtk DataFile Version x.y\""));
    }
    let version = text(&first[MAGIC.len()..]).trim().to_string();
    let header = text(c.line().ok_or_else(|| truncated("no title line"))?).to_string();
    let mode = c
        .token()
        .ok_or_else(|| truncated("no ASCII/BINARY line"))?
        .to_ascii_lowercase();
    let binary = if mode.starts_with(b"ascii") {
        false
    } else if mode.starts_with(b"binary") {
        true
    } else {
        return Err(invalid(format!(
            "file type `{}`, not ASCII or BINARY",
            text(&mode)
        )));
    };
    Ok((c, version, header, binary))
}

/// The grid keywords of STRUCTURED_POINTS, as read.
struct Geometry {
    extent: Option<[i64; 6]>,
    origin: [f64; 3],
    spacing: [f64; 3],
    direction: [[f64; 3]; 3],
}

impl Reader<'_> {
    /// DATASET STRUCTURED_POINTS, the only dataset read.
    fn structured_points(&mut self) -> Result<()> {
        match self.keyword().as_deref() {
            Some("dataset") => {}
            Some("field") => {
                return Err(VtkError::Unsupported(
                    "legacy file of FIELD data only, no dataset".into(),
                ))
            }
            Some(k) => return Err(invalid(format!("expected DATASET, found `{k}`"))),
            None => return Err(truncated("no DATASET line")),
        }
        let kind = self.c.token().ok_or_else(|| truncated("no dataset type"))?;
        if !kind.eq_ignore_ascii_case(b"structured_points") {
            return Err(VtkError::Unsupported(format!(
                "legacy DATASET {}; only STRUCTURED_POINTS is read",
                text(kind).to_ascii_uppercase()
            )));
        }
        Ok(())
    }

    /// The grid keywords up to the first POINT_DATA or CELL_DATA, which is
    /// returned with them.
    fn geometry(&mut self, budget: &mut Budget) -> Result<(Geometry, Option<String>)> {
        let mut g = Geometry {
            extent: None,
            origin: [0.0; 3],
            spacing: [1.0; 3],
            direction: IDENTITY,
        };
        while let Some(k) = self.keyword() {
            match k.as_str() {
                "dimensions" => {
                    let d = self.ints::<3>("DIMENSIONS")?;
                    if d.iter().any(|&v| v < 1) {
                        return Err(invalid(format!("DIMENSIONS {d:?}")));
                    }
                    g.extent = Some([0, d[0] - 1, 0, d[1] - 1, 0, d[2] - 1]);
                }
                "extent" => g.extent = Some(self.ints::<6>("EXTENT")?),
                "spacing" | "aspect_ratio" => g.spacing = self.floats("SPACING")?,
                "origin" => g.origin = self.floats("ORIGIN")?,
                "direction" => {
                    let d: [f64; 9] = self.floats("DIRECTION")?;
                    g.direction = [[d[0], d[1], d[2]], [d[3], d[4], d[5]], [d[6], d[7], d[8]]];
                }
                "field" => self.field(None, budget)?,
                "point_data" | "cell_data" => return Ok((g, Some(k))),
                _ => {
                    return Err(invalid(format!(
                        "unrecognised keyword `{k}` in STRUCTURED_POINTS"
                    )))
                }
            }
        }
        Ok((g, None))
    }

    /// The POINT_DATA and CELL_DATA sections from `section` on, each
    /// checked against the grid's `points` or `cells`.
    fn attributes(
        &mut self,
        section: Option<String>,
        points: u64,
        cells: u64,
        budget: &mut Budget,
    ) -> Result<()> {
        let mut current: Option<(Association, u64)> = None;
        let mut next = section;
        while let Some(k) = next.take().or_else(|| self.keyword()) {
            if k == "point_data" || k == "cell_data" {
                let (assoc, want) = if k == "point_data" {
                    (Association::Point, points)
                } else {
                    (Association::Cell, cells)
                };
                let n = self.ints::<1>(&k.to_ascii_uppercase())?[0];
                if u64::try_from(n).ok() != Some(want) {
                    return Err(invalid(format!(
                        "{} {n}, but the grid has {want}",
                        k.to_ascii_uppercase()
                    )));
                }
                current = Some((assoc, want));
                continue;
            }
            let (assoc, n) =
                current.ok_or_else(|| invalid(format!("`{k}` before POINT_DATA or CELL_DATA")))?;
            self.attribute(&k, assoc, n, budget)?;
        }
        Ok(())
    }
}

/// The cursor and what has been read so far; the array readers are in
/// `super::legacy_values`.
pub(super) struct Reader<'a> {
    pub(super) c: Cursor<'a>,
    pub(super) binary: bool,
    arrays: Vec<Array>,
    luts: Vec<LookupTable>,
    pub(super) skipped: Vec<String>,
}

impl Reader<'_> {
    fn keyword(&mut self) -> Option<String> {
        self.c.token().map(|t| text(t).to_ascii_lowercase())
    }

    fn word(&mut self, what: &str) -> Result<String> {
        self.c
            .token()
            .map(|t| text(t).to_string())
            .ok_or_else(|| truncated(format!("{what} ends early")))
    }

    fn ints<const N: usize>(&mut self, what: &str) -> Result<[i64; N]> {
        let mut out = [0i64; N];
        for o in out.iter_mut() {
            let t = self.word(what)?;
            *o = t
                .parse()
                .map_err(|_| invalid(format!("{what}: `{t}` is not an integer")))?;
        }
        Ok(out)
    }

    fn count(&mut self, what: &str) -> Result<u32> {
        let v = self.ints::<1>(what)?[0];
        u32::try_from(v)
            .ok()
            .filter(|&v| v > 0)
            .ok_or_else(|| invalid(format!("{what}: count {v}")))
    }

    fn floats<const N: usize>(&mut self, what: &str) -> Result<[f64; N]> {
        let mut toks = Vec::with_capacity(N);
        for _ in 0..N {
            toks.push(
                self.c
                    .token()
                    .ok_or_else(|| truncated(format!("{what} ends early")))?,
            );
        }
        finite_floats(&toks, what)
    }

    /// One attribute keyword inside a POINT_DATA / CELL_DATA section.
    fn attribute(
        &mut self,
        k: &str,
        assoc: Association,
        n: u64,
        budget: &mut Budget,
    ) -> Result<()> {
        let (comps, kind) = match k {
            "scalars" => (0, "scalars"),
            "color_scalars" => (0, "color_scalars"),
            "vectors" => (3, "vectors"),
            "normals" => (3, "normals"),
            "tensors" => (9, "tensors"),
            "tensors6" => (6, "tensors"),
            "texture_coordinates" => (0, "texture_coordinates"),
            "global_ids" => (1, "global_ids"),
            "pedigree_ids" => (1, "pedigree_ids"),
            "edge_flags" => (1, "edge_flags"),
            "lookup_table" => return self.lookup_table(assoc, budget),
            "field" => return self.field(Some((assoc, n)), budget),
            _ => return Err(invalid(format!("unsupported attribute `{k}`"))),
        };
        let name = decode_name(&self.word(k)?);
        let what = format!("{k} '{name}'");
        let mut lut = None;
        let (comps, ty) = match k {
            "scalars" => {
                let ty = self.word(&what)?;
                let mut key = self.word(&what)?;
                let mut comps = 1;
                if !key.eq_ignore_ascii_case("lookup_table") {
                    comps = key
                        .parse::<u32>()
                        .ok()
                        .filter(|&c| c > 0)
                        .ok_or_else(|| invalid(format!("{what}: components `{key}`")))?;
                    key = self.word(&what)?;
                }
                if !key.eq_ignore_ascii_case("lookup_table") {
                    return Err(invalid(format!("{what}: no LOOKUP_TABLE line")));
                }
                lut = Some(self.word(&what)?);
                (comps, ty)
            }
            "color_scalars" => {
                let comps = self.count(&what)?;
                (
                    comps,
                    if self.binary {
                        "unsigned_char"
                    } else {
                        "float"
                    }
                    .to_string(),
                )
            }
            "texture_coordinates" => {
                let dim = self.count(&what)?;
                if dim > 3 {
                    return Err(invalid(format!("{what}: dimension {dim}")));
                }
                (dim, self.word(&what)?)
            }
            _ => (comps, self.word(&what)?),
        };
        let Some((mut data, mut vtk_type)) = self.values(&ty, n, comps, &what, budget)? else {
            self.skipped.push(format!("{what} (strings)"));
            return Ok(());
        };
        if let (true, Scalar::F32(v)) = (k == "color_scalars", &data) {
            data = Scalar::U8(v.iter().map(|&x| unit_to_u8(x)).collect());
            vtk_type = "unsigned char";
        }
        self.arrays.push(Array {
            name,
            association: assoc,
            components: comps,
            kind: kind.to_string(),
            vtk_type: vtk_type.to_string(),
            data,
            lookup_table: lut,
        });
        Ok(())
    }

    /// `LOOKUP_TABLE name size`, then size RGBA entries.
    fn lookup_table(&mut self, assoc: Association, budget: &mut Budget) -> Result<()> {
        let name = self.word("LOOKUP_TABLE")?;
        let size = u64::try_from(self.ints::<1>("LOOKUP_TABLE")?[0])
            .map_err(|_| invalid("LOOKUP_TABLE size"))?;
        let what = format!("lookup table '{name}'");
        let (data, _) = self
            .values(
                if self.binary {
                    "unsigned_char"
                } else {
                    "float"
                },
                size,
                4,
                &what,
                budget,
            )?
            .ok_or_else(|| invalid(&what))?;
        let bytes: Vec<u8> = match data {
            Scalar::U8(v) => v,
            Scalar::F32(v) => v.iter().map(|&x| unit_to_u8(x)).collect(),
            _ => return Err(invalid(what)),
        };
        let rgba = bytes
            .chunks_exact(4)
            .map(|c| [c[0], c[1], c[2], c[3]])
            .collect();
        self.luts.push(LookupTable {
            name,
            association: assoc,
            rgba,
        });
        Ok(())
    }

    /// `FIELD name count` and its arrays. Inside a section, arrays with one
    /// tuple per point or cell are kept; dataset-level ones are noted only.
    fn field(&mut self, section: Option<(Association, u64)>, budget: &mut Budget) -> Result<()> {
        let fname = self.word("FIELD")?;
        let count =
            u64::try_from(self.ints::<1>("FIELD")?[0]).map_err(|_| invalid("FIELD array count"))?;
        for _ in 0..count {
            let first = self.word("FIELD")?;
            if first == "NULL_ARRAY" {
                continue;
            }
            let name = decode_name(&first);
            let what = format!("field array '{name}'");
            let comps = self.count(&what)?;
            let tuples = u64::try_from(self.ints::<1>(&what)?[0])
                .map_err(|_| invalid(format!("{what}: tuples")))?;
            let ty = self.word(&what)?;
            let Some((data, vtk_type)) = self.values(&ty, tuples, comps, &what, budget)? else {
                self.skipped.push(format!("{what} (strings)"));
                continue;
            };
            match section {
                Some((association, n)) if n == tuples => self.arrays.push(Array {
                    name,
                    association,
                    components: comps,
                    kind: "field".into(),
                    vtk_type: vtk_type.into(),
                    data,
                    lookup_table: None,
                }),
                Some(_) => self.skipped.push(format!(
                    "{what} in FIELD {fname}: {tuples} tuples, not one per grid element"
                )),
                None => self
                    .skipped
                    .push(format!("dataset {what} in FIELD {fname}")),
            }
        }
        Ok(())
    }
}
