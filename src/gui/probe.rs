//! What the pointer is over: voxel index, texture coordinate and world
//! position (through [`crate::volume::Grid`]'s conversions only), raw and
//! decoded values, the decoded vector for vector semantics, and the
//! trilinear value at the sub-voxel point.

use crate::volume::{ChannelSemantics, Samples, Volume};

/// The probe's reading at one point.
#[derive(Debug, Clone, PartialEq)]
pub struct Probe {
    /// Nearest voxel (i, j, k).
    pub ijk: [u32; 3],
    /// Texture coordinate (s, t, r) of the point.
    pub str_: [f64; 3],
    /// World position of the point.
    pub world: [f64; 3],
    /// Stored values of the nearest voxel, as text ("200", "0x3c00 (1.0)").
    pub raw: Vec<String>,
    /// The nearest voxel's values as a shader reads them.
    pub decoded: Vec<f32>,
    /// Decoded vector and its length, for vector semantics.
    pub vector: Option<([f32; 3], f32)>,
    /// Trilinear interpolation of each channel at the point (clamp to edge).
    pub trilinear: Vec<f32>,
    /// A, B and A − B at the voxel while a comparison is loaded.
    pub compare: Option<super::compare::CompareProbe>,
}

/// Probe at texture coordinate `str_`; None when the point is outside the
/// volume's box.
pub fn probe(vol: &Volume, str_: [f64; 3]) -> Option<Probe> {
    if !str_.iter().all(|s| (0.0..=1.0).contains(s)) {
        return None;
    }
    let g = &vol.grid;
    let n = g.dims.to_array();
    let p = g.voxel_from_texture(str_);
    let ijk = [0, 1, 2].map(|a| (p[a].round().max(0.0) as u32).min(n[a] - 1));
    let world = g.world_from_voxel(p);
    let chans = vol.channels;
    let base = vol.index(ijk[0], ijk[1], ijk[2], 0);
    let raw = (0..chans as usize)
        .map(|c| raw_text(vol.data(), base + c))
        .collect();
    let decoded: Vec<f32> = (0..chans)
        .map(|c| vol.value(ijk[0], ijk[1], ijk[2], c))
        .collect();
    let vector = match vol.semantics {
        ChannelSemantics::Bx2Vector | ChannelSemantics::SnormVector if chans >= 3 => {
            let v = vol
                .semantics
                .decode_vector([decoded[0], decoded[1], decoded[2]]);
            Some((v, (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()))
        }
        _ => None,
    };
    let trilinear = (0..chans).map(|c| trilinear(vol, p, c)).collect();
    Some(Probe {
        ijk,
        str_,
        world,
        raw,
        decoded,
        vector,
        trilinear,
        compare: None,
    })
}

fn raw_text(s: &Samples, i: usize) -> String {
    match s {
        Samples::U8(v) => v.get(i).map(|x| x.to_string()),
        Samples::I8(v) => v.get(i).map(|x| x.to_string()),
        Samples::U16(v) => v.get(i).map(|x| x.to_string()),
        Samples::I16(v) => v.get(i).map(|x| x.to_string()),
        Samples::F16(v) => v.get(i).map(|x| format!("0x{:04x} ({})", x.to_bits(), x)),
        Samples::F32(v) => v.get(i).map(|x| format!("{x}")),
    }
    .unwrap_or_default()
}

/// Trilinear value of channel `c` at continuous voxel index `p` (voxel
/// centres at integers), clamping to the edge as a sampler would.
pub fn trilinear(vol: &Volume, p: [f64; 3], c: u8) -> f32 {
    let n = vol.dims().to_array();
    let mut i0 = [0u32; 3];
    let mut i1 = [0u32; 3];
    let mut f = [0f32; 3];
    for a in 0..3 {
        let x = p[a].clamp(0.0, (n[a] - 1) as f64);
        let lo = x.floor();
        i0[a] = lo as u32;
        i1[a] = (i0[a] + 1).min(n[a] - 1);
        f[a] = (x - lo) as f32;
    }
    let v = |i: u32, j: u32, k: u32| vol.value(i, j, k, c);
    let lerp = |a: f32, b: f32, t: f32| a + (b - a) * t;
    let x00 = lerp(v(i0[0], i0[1], i0[2]), v(i1[0], i0[1], i0[2]), f[0]);
    let x10 = lerp(v(i0[0], i1[1], i0[2]), v(i1[0], i1[1], i0[2]), f[0]);
    let x01 = lerp(v(i0[0], i0[1], i1[2]), v(i1[0], i0[1], i1[2]), f[0]);
    let x11 = lerp(v(i0[0], i1[1], i1[2]), v(i1[0], i1[1], i1[2]), f[0]);
    lerp(lerp(x00, x10, f[1]), lerp(x01, x11, f[1]), f[2])
}

/// Format a float for the probe, the statistics and texel labels: short
/// (four decimals at most, so the side panel stays narrow), never more
/// than six significant digits, never hiding NaN or Inf.
pub fn fmt_value(x: f32) -> String {
    if x.is_nan() {
        "NaN".into()
    } else if x.is_infinite() {
        if x > 0.0 { "+Inf" } else { "−Inf" }.into()
    } else if x != 0.0 && (x.abs() >= 1e5 || x.abs() < 1e-3) {
        // Through the f32's shortest decimal form, so 1e-5 is not shown as
        // the 9.99999e-6 its widening to f64 reads as.
        crate::volume::sig6(x.to_string().parse().unwrap_or(x as f64))
    } else {
        let s = format!("{x:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        let digits = s.trim_start_matches(['-', '0', '.']).replace('.', "").len();
        if digits > 6 {
            crate::volume::sig6(x as f64)
        } else if s.is_empty() || s == "-" {
            "0".into()
        } else {
            s.into()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::volume::{Dims, Grid};

    fn ramp() -> Volume {
        let d = Dims::new(4, 4, 4);
        let data = (0..64).map(|n| (n % 4) as u8 * 10).collect();
        let mut v = Volume::with_levels(
            Grid::axis_aligned(d, [2.0, 1.0, 0.5], [10.0, 0.0, 0.0]),
            1,
            vec![Samples::U8(data)],
        )
        .unwrap();
        v.normalized = false;
        v
    }

    #[test]
    fn coordinates_follow_the_grid() {
        let v = ramp();
        // Texel centre of voxel (1, 2, 3).
        let s = v.grid.texture_from_voxel([1.0, 2.0, 3.0]);
        let p = probe(&v, s).unwrap();
        assert_eq!(p.ijk, [1, 2, 3]);
        assert_eq!(p.world, [12.0, 2.0, 1.5]);
        assert_eq!(p.raw, vec!["10"]);
        assert_eq!(p.decoded, vec![10.0]);
        assert_eq!(p.trilinear, vec![10.0]);
        assert!(probe(&v, [1.2, 0.5, 0.5]).is_none());
    }

    #[test]
    fn trilinear_between_centres() {
        let v = ramp();
        let s = v.grid.texture_from_voxel([1.5, 0.0, 0.0]);
        let p = probe(&v, s).unwrap();
        assert!((p.trilinear[0] - 15.0).abs() < 1e-5);
        // Past the last centre clamps to the edge.
        assert_eq!(trilinear(&v, [3.4, 0.0, 0.0], 0), 30.0);
    }

    #[test]
    fn bx2_vectors_are_decoded() {
        let v = crate::session::default_volume::light_vector_volume();
        let p = probe(&v, [0.5, 0.5, 0.5]).unwrap();
        let (vec, len) = p.vector.unwrap();
        assert!((len - 1.0).abs() < 0.02);
        assert!(vec[2] > 0.9, "the light is above: {vec:?}");
        assert_eq!(p.raw.len(), 4);
    }

    #[test]
    fn value_text() {
        assert_eq!(fmt_value(f32::NAN), "NaN");
        assert_eq!(fmt_value(f32::NEG_INFINITY), "−Inf");
        assert_eq!(fmt_value(0.5), "0.5");
        assert_eq!(fmt_value(2.0), "2");
        assert_eq!(fmt_value(0.0), "0");
        assert_eq!(fmt_value(1e-5), "1e-5");
        assert_eq!(fmt_value(-1234.5678), "-1234.57");
        assert_eq!(fmt_value(3_071_000.0), "3.071e6");
        assert_eq!(fmt_value(0.21176471), "0.2118");
        assert_eq!(fmt_value(99.12345), "99.1235");
    }
}
