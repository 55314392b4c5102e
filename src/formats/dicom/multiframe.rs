//! Where the frames of one file sit: NumberOfFrames gives the depth, and the
//! z positions come from GridFrameOffsetVector (RT dose) or from the
//! per-frame functional groups (enhanced CT/MR). A single-frame file is the
//! one-frame case of the same thing. Frames are put in ascending z order.

use super::geometry::{self, dot};
use super::header::{functional, per_frame, Header, Object};
use super::values::Rescale;
use dicom_dictionary_std::tags;
use dicom_object::InMemDicomObject;

/// The geometry and value scale of a file's frames, in output order.
#[derive(Debug, Clone, PartialEq)]
pub struct Frames {
    /// Output slice k is frame `order[k]` of the file.
    pub order: Vec<usize>,
    /// Distance between slices along the normal.
    pub z_spacing: f64,
    /// Position of the first voxel of the first output slice.
    pub origin: [f64; 3],
    /// Row and column direction cosines.
    pub orientation: Option<[f64; 6]>,
    /// World step from one output slice to the next, where positions give it.
    pub step: Option<[f64; 3]>,
    /// [between rows (y), between columns (x)].
    pub pixel_spacing: Option<[f64; 2]>,
    /// Rescale per output slice.
    pub rescale: Vec<Rescale>,
    /// Window centre and width.
    pub window: Option<(f64, f64)>,
    /// What was odd about the geometry.
    pub warnings: Vec<String>,
}

/// The file-level value scale: DoseGridScaling for RT dose, else
/// RescaleSlope/RescaleIntercept (1 and 0 when absent).
pub fn file_rescale(h: &Header) -> Rescale {
    match h.dose_scaling {
        Some(s) => Rescale {
            slope: s,
            intercept: 0.0,
        },
        None => Rescale {
            slope: h.slope,
            intercept: h.intercept,
        },
    }
}

fn arr<const N: usize>(v: Option<Vec<f64>>) -> Option<[f64; N]> {
    v?.get(..N)?.try_into().ok()
}

/// Lay out the frames of one parsed file.
pub fn layout(obj: &Object, h: &Header) -> Frames {
    let n = h.frames as usize;
    let base = file_rescale(h);
    let mut f = Frames {
        order: (0..n).collect(),
        z_spacing: h
            .spacing_between
            .or(h.slice_thickness)
            .filter(|s| *s > 0.0)
            .unwrap_or(1.0),
        origin: h.position.unwrap_or([0.0; 3]),
        orientation: h.orientation,
        step: None,
        pixel_spacing: h.pixel_spacing,
        rescale: vec![base; n],
        window: h.window,
        warnings: Vec::new(),
    };
    let mut points = per_frame(obj).and_then(|pf| functional_groups(obj, pf, n, &mut f));
    if points.is_none() {
        if let Some(off) = &h.grid_offsets {
            points = grid_offsets(h, off, n, &mut f);
        }
    }
    if let Some(p) = points {
        place(&mut f, &p);
    } else if n > 1 && h.grid_offsets.is_none() && per_frame(obj).is_none() {
        f.warnings.push(format!(
            "no per-frame positions: frames kept in file order, z spacing {} from {}",
            geometry::num(f.z_spacing),
            if h.spacing_between.is_some() {
                "SpacingBetweenSlices"
            } else if h.slice_thickness.is_some() {
                "SliceThickness"
            } else {
                "nothing (set to 1)"
            }
        ));
    }
    f
}

/// Orientation, spacing, window and rescale from the functional groups of
/// an enhanced object (`pf` the per-frame items), and each frame's
/// position; None, with a warning, where there is not an item per frame.
fn functional_groups(
    obj: &Object,
    pf: &[InMemDicomObject],
    n: usize,
    f: &mut Frames,
) -> Option<Vec<[f64; 3]>> {
    if pf.len() > n {
        f.warnings.push(format!(
            "the per-frame functional groups have {} items for {n} frame{}: the first {n} are used",
            pf.len(),
            if n == 1 { "" } else { "s" }
        ));
    }
    let pf = &pf[..pf.len().min(n)];
    if pf.len() != n {
        f.warnings.push(format!(
            "the per-frame functional groups have {} items for {n} frames: frame positions ignored",
            pf.len()
        ));
        return None;
    }
    let fg = |i: usize, seq, tag| functional(obj, pf.get(i), seq, tag);
    let first = |seq, tag| fg(0, seq, tag).and_then(|v| v.first().copied());
    f.orientation = arr(fg(
        0,
        tags::PLANE_ORIENTATION_SEQUENCE,
        tags::IMAGE_ORIENTATION_PATIENT,
    ))
    .or(f.orientation);
    f.pixel_spacing =
        arr(fg(0, tags::PIXEL_MEASURES_SEQUENCE, tags::PIXEL_SPACING)).or(f.pixel_spacing);
    if let Some(t) = first(tags::PIXEL_MEASURES_SEQUENCE, tags::SPACING_BETWEEN_SLICES)
        .or_else(|| first(tags::PIXEL_MEASURES_SEQUENCE, tags::SLICE_THICKNESS))
        .filter(|t| *t > 0.0)
    {
        f.z_spacing = t;
    }
    let (c, w) = (
        fg(0, tags::FRAME_VOILUT_SEQUENCE, tags::WINDOW_CENTER),
        fg(0, tags::FRAME_VOILUT_SEQUENCE, tags::WINDOW_WIDTH),
    );
    if let (Some(c), Some(w)) = (c, w) {
        if let (Some(&c), Some(&w)) = (c.first(), w.first()) {
            f.window = Some((c, w));
        }
    }
    let pvt = tags::PIXEL_VALUE_TRANSFORMATION_SEQUENCE;
    for (i, r) in f.rescale.iter_mut().enumerate() {
        if let Some(s) = fg(i, pvt, tags::RESCALE_SLOPE).and_then(|v| v.first().copied()) {
            r.slope = s;
        }
        if let Some(b) = fg(i, pvt, tags::RESCALE_INTERCEPT).and_then(|v| v.first().copied()) {
            r.intercept = b;
        }
    }
    (0..n)
        .map(|i| {
            arr(fg(
                i,
                tags::PLANE_POSITION_SEQUENCE,
                tags::IMAGE_POSITION_PATIENT,
            ))
        })
        .collect()
}

/// Each frame's position from GridFrameOffsetVector (RT dose); None, with
/// a warning where there are several frames, where it does not have one
/// value per frame.
fn grid_offsets(h: &Header, off: &[f64], n: usize, f: &mut Frames) -> Option<Vec<[f64; 3]>> {
    if off.len() != n {
        if n > 1 {
            f.warnings.push(format!(
                "GridFrameOffsetVector has {} values for {n} frames: frames kept in file order, z spacing {}",
                off.len(),
                geometry::num(f.z_spacing)
            ));
        }
        return None;
    }
    let ipp = h.position.unwrap_or([0.0; 3]);
    let nrm = f
        .orientation
        .as_ref()
        .and_then(geometry::normal)
        .unwrap_or([0.0, 0.0, 1.0]);
    let z0 = dot(ipp, nrm);
    // PS3.3 C.8.8.3.2: offsets are relative to the image position when the
    // first is 0, else absolute z values.
    let rel = off.first() == Some(&0.0);
    Some(
        off.iter()
            .map(|&o| {
                let z = if rel { z0 + o } else { o };
                let d = z - z0;
                [
                    ipp[0] + d * nrm[0],
                    ipp[1] + d * nrm[1],
                    ipp[2] + d * nrm[2],
                ]
            })
            .collect(),
    )
}

/// Sort frames by their position along the normal and take the spacing
/// from the positions.
fn place(f: &mut Frames, p: &[[f64; 3]]) {
    let nrm = f
        .orientation
        .as_ref()
        .and_then(geometry::normal)
        .unwrap_or([0.0, 0.0, 1.0]);
    let z: Vec<f64> = p.iter().map(|q| dot(*q, nrm)).collect();
    let mut order: Vec<usize> = (0..p.len()).collect();
    order.sort_by(|&a, &b| z[a].total_cmp(&z[b]));
    let zs: Vec<f64> = order.iter().map(|&i| z[i]).collect();
    if zs.windows(2).any(|w| (w[1] - w[0]).abs() < 1e-4) {
        f.warnings.push(
            "several frames share one position (a 4D or multi-echo object): frames kept in file order"
                .into(),
        );
        return;
    }
    let name = |k: usize| format!("frame {}", order[k] + 1);
    if let Some((s, w)) = geometry::spacing(&zs, &name) {
        f.z_spacing = s;
        f.warnings.extend(w);
    }
    f.origin = p[order[0]];
    f.step = step_between(p[order[0]], p[order[order.len() - 1]], order.len());
    f.rescale = order.iter().map(|&i| f.rescale[i]).collect();
    f.order = order;
}

/// The mean step between `n` slices from the first position to the last
/// (the affine's k column); None for a single slice.
pub fn step_between(first: [f64; 3], last: [f64; 3], n: usize) -> Option<[f64; 3]> {
    (n >= 2).then(|| [0, 1, 2].map(|a| (last[a] - first[a]) / (n - 1) as f64))
}
