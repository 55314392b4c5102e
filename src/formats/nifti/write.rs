//! The NIfTI-1 writer: a single `.nii` (or `.nii.gz`) file whose sform and
//! qform both hold the volume's placement, so that every reader (nibabel,
//! FSL, ITK, Slicer) finds the same geometry whichever it prefers.
//!
//! The world of NIfTI is RAS: an LPS volume's affine is turned into RAS
//! (x and y negated), which is the same placement. A volume with no frame
//! (a texture) is written with both codes 0 and its spacing in pixdim
//! (NIfTI's method 1), which reads back as it was. The qform cannot hold
//! shear; where the affine has some, the sform (which can) is what readers
//! following nibabel's rule use, and a warning says the qform is its nearest
//! rotation.
//!
//! Channels: one channel of any sample type, or 3/4 channels of 8-bit
//! normalized colour (RGB24, RGBA32). NIfTI keeps vectors as separate
//! volumes along a fifth axis, which this writer does not do.

use super::super::{FormatError, Result};
use crate::volume::{Frame, Grid, Samples, Volume};

/// The header, one extension flag word and the data.
pub fn encode(v: &Volume, warnings: &mut Vec<String>) -> Result<Vec<u8>> {
    let c = v.channels;
    let (datatype, bitpix, data): (i16, i16, std::borrow::Cow<[u8]>) = match (v.data(), c) {
        (Samples::U8(_), 1) => (2, 8, v.data().as_bytes().into()),
        (Samples::U8(_), 3) => (128, 24, v.data().as_bytes().into()),
        (Samples::U8(_), 4) => (2304, 32, v.data().as_bytes().into()),
        (Samples::I8(_), 1) => (256, 8, v.data().as_bytes().into()),
        (Samples::U16(_), 1) => (512, 16, v.data().as_bytes().into()),
        (Samples::I16(_), 1) => (4, 16, v.data().as_bytes().into()),
        (Samples::F32(_), 1) => (16, 32, v.data().as_bytes().into()),
        (Samples::F16(_), 1) => (
            16,
            32,
            v.data()
                .convert(crate::volume::SampleType::F32, false)
                .as_bytes()
                .to_vec()
                .into(),
        ),
        (_, _) => {
            return Err(FormatError::Unsupported(format!(
                "writing {c} channels of {} to NIfTI (it takes one channel, or RGB/RGBA of 8-bit colour)",
                v.sample_type()
            )))
        }
    };
    if c == 1 && v.normalized && !v.sample_type().is_float() {
        warnings.push(
            "NIfTI integers are physical values: the normalized samples are written as their stored integers"
                .into(),
        );
    }
    let g = &v.grid;
    let d = v.dims();
    let mut h = vec![0u8; 352];
    let put_i16 = |h: &mut [u8], at: usize, x: i16| h[at..at + 2].copy_from_slice(&x.to_le_bytes());
    let put_i32 = |h: &mut [u8], at: usize, x: i32| h[at..at + 4].copy_from_slice(&x.to_le_bytes());
    let put_f32 =
        |h: &mut [u8], at: usize, x: f64| h[at..at + 4].copy_from_slice(&(x as f32).to_le_bytes());
    put_i32(&mut h, 0, 348);
    h[38] = b'r';
    let dims = [3, d.w, d.h, d.d, 1, 1, 1, 1];
    for (i, &n) in dims.iter().enumerate() {
        let n = i16::try_from(n).map_err(|_| {
            FormatError::Unsupported(format!("a NIfTI-1 axis of {n} voxels (at most 32767)"))
        })?;
        put_i16(&mut h, 40 + 2 * i, n);
    }
    put_i16(&mut h, 70, datatype);
    put_i16(&mut h, 72, bitpix);
    let ras = ras_grid(g, warnings);
    let (rot, qfac) = quaternion(&ras);
    let pixdim = [
        qfac,
        g.spacing[0],
        g.spacing[1],
        g.spacing[2],
        1.0,
        1.0,
        1.0,
        1.0,
    ];
    for (i, &p) in pixdim.iter().enumerate() {
        put_f32(&mut h, 76 + 4 * i, p);
    }
    let extension = v
        .recipe
        .as_ref()
        .map(super::extension::recipe_extension)
        .unwrap_or_default();
    if !extension.is_empty() {
        h[348] = 1;
    }
    put_f32(&mut h, 108, (352 + extension.len()) as f64);
    put_f32(&mut h, 112, 1.0);
    h[123] = 2; // xyzt_units: millimetres
    let descrip = b"volscope";
    h[148..148 + descrip.len()].copy_from_slice(descrip);
    if let Some(ras) = ras {
        // 2: aligned to another file or an anatomical truth, as nibabel writes.
        put_i16(&mut h, 252, 2);
        put_i16(&mut h, 254, 2);
        for (i, q) in rot.iter().enumerate() {
            put_f32(&mut h, 256 + 4 * i, *q);
        }
        for a in 0..3 {
            put_f32(&mut h, 268 + 4 * a, ras.origin[a]);
        }
        let m = ras.world_from_voxel_matrix();
        for (r, row) in m.iter().take(3).enumerate() {
            for (k, &x) in row.iter().enumerate() {
                put_f32(&mut h, 280 + 16 * r + 4 * k, x);
            }
        }
    }
    h[344..348].copy_from_slice(b"n+1\0");
    h.extend_from_slice(&extension);
    h.extend_from_slice(&data);
    Ok(h)
}

/// The grid in RAS, or None for a volume with no anatomical frame (written
/// with codes 0: its spacing, no rotation).
fn ras_grid(g: &Grid, warnings: &mut Vec<String>) -> Option<Grid> {
    let Some(ras) = g.in_frame(Frame::Ras) else {
        if g.frame != Frame::None {
            warnings.push(format!(
                "the frame {} has no NIfTI code: written without orientation (spacing only)",
                g.frame.name()
            ));
        } else if !g.is_axis_aligned_positive() {
            warnings.push(
                "a rotation without an anatomical frame cannot be written to NIfTI: spacing only"
                    .into(),
            );
        }
        return None;
    };
    Some(ras)
}

/// quatern_b/c/d and qfac of the grid's rotation (nifti1_io's
/// mat44_to_quatern on the nearest rotation of the unit columns).
fn quaternion(g: &Option<Grid>) -> ([f64; 3], f64) {
    let Some(g) = g else {
        return ([0.0; 3], 1.0);
    };
    let mut r = crate::volume::nearest_rotation(g.directions);
    let det = glam::DMat3::from_cols_array_2d(&r).determinant();
    let qfac = if det < 0.0 { -1.0 } else { 1.0 };
    if qfac < 0.0 {
        r[2] = r[2].map(|x| -x);
    }
    // r[col][row]; m(row, col) below.
    let m = |row: usize, col: usize| r[col][row];
    let trace = m(0, 0) + m(1, 1) + m(2, 2) + 1.0;
    let (a, b, c, d);
    if trace > 0.5 {
        let s = 0.5 * trace.sqrt();
        a = s;
        b = 0.25 * (m(2, 1) - m(1, 2)) / s;
        c = 0.25 * (m(0, 2) - m(2, 0)) / s;
        d = 0.25 * (m(1, 0) - m(0, 1)) / s;
    } else {
        let xd = 1.0 + m(0, 0) - (m(1, 1) + m(2, 2));
        let yd = 1.0 + m(1, 1) - (m(0, 0) + m(2, 2));
        let zd = 1.0 + m(2, 2) - (m(0, 0) + m(1, 1));
        if xd > 1.0 {
            let s = 0.5 * xd.sqrt();
            b = s;
            c = 0.25 * (m(0, 1) + m(1, 0)) / s;
            d = 0.25 * (m(0, 2) + m(2, 0)) / s;
            a = 0.25 * (m(2, 1) - m(1, 2)) / s;
        } else if yd > 1.0 {
            let s = 0.5 * yd.sqrt();
            c = s;
            b = 0.25 * (m(0, 1) + m(1, 0)) / s;
            d = 0.25 * (m(1, 2) + m(2, 1)) / s;
            a = 0.25 * (m(0, 2) - m(2, 0)) / s;
        } else {
            let s = 0.5 * zd.sqrt();
            d = s;
            b = 0.25 * (m(0, 2) + m(2, 0)) / s;
            c = 0.25 * (m(1, 2) + m(2, 1)) / s;
            a = 0.25 * (m(1, 0) - m(0, 1)) / s;
        }
    }
    // a is implied non-negative by the format.
    let sign = if a < 0.0 { -1.0 } else { 1.0 };
    ([b * sign, c * sign, d * sign], qfac)
}
