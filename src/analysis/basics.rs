//! Basic checks: NaN, Inf and denormal counts, constant or unused channels,
//! values clipped at the format's limits.

use super::{field::Field, Finding, Severity};
use crate::volume::{SampleType, Samples, Volume};

const NAMES: [&str; 4] = ["R", "G", "B", "A"];

/// NaN/Inf/denormals, constant channels, clipping.
///
/// `lut`: the volume is a lookup table, whose values clamp at the domain's
/// edges by design, so clipping there is only a note.
pub fn check(v: &Volume, lut: bool) -> Vec<Finding> {
    let mut out = Vec::new();
    let stats = v.stats();
    for (c, st) in stats.iter().enumerate() {
        let name = NAMES[c];
        let f = Field::channel(v, c as u8);
        if st.nan + st.inf > 0 {
            let worst = f.values().position(|x| !x.is_finite()).map(|i| f.ijk(i));
            let mut fi = Finding::new(
                "non-finite",
                Severity::Error,
                format!("channel {name}: {} NaN and {} Inf samples", st.nan, st.inf),
                (st.nan + st.inf) as f64,
                0.0,
            )
            .advise("find the division by zero or log of zero in the baking code; filtering spreads NaN to every neighbouring texel");
            fi.voxel = worst;
            out.push(fi);
        }
        let denormals = count_denormals(v.data(), v.channels, c);
        if denormals > 0 {
            let fi = Finding::new(
                "denormal",
                Severity::Warn,
                format!("channel {name}: {denormals} denormal samples"),
                denormals as f64,
                0.0,
            )
            .advise("flush values this small to zero when baking: some GPUs flush them anyway, others are slow on them");
            out.push(fi);
        }
        let constant = st.min == st.max && st.nan == 0;
        if constant {
            let unused = st.min == 0.0;
            // An opaque alpha in a four-channel texture costs nothing where
            // the GPU has no three-channel format of that type.
            let opaque_alpha = c == 3 && st.min == 1.0;
            let fi = Finding::new(
                if unused { "unused-channel" } else { "constant-channel" },
                if opaque_alpha { Severity::Info } else { Severity::Warn },
                format!("channel {name} is constant {}", st.min),
                0.0,
                0.0,
            )
            .advise(format!(
                "drop channel {name} and supply {} as a shader constant: it costs memory and bandwidth for nothing",
                st.min
            ));
            out.push(fi);
        }
        if let Some(mut fi) = clipping(v, &f, name).filter(|_| !constant) {
            if lut {
                // A lookup table clamps at its domain's edges by design.
                fi.severity = Severity::Info;
            }
            out.push(fi);
        }
    }
    out
}

fn count_denormals(s: &Samples, channels: u8, c: usize) -> u64 {
    let n = channels as usize;
    match s {
        Samples::F32(x) => x
            .iter()
            .skip(c)
            .step_by(n)
            .filter(|v| v.is_subnormal())
            .count() as u64,
        Samples::F16(x) => x
            .iter()
            .skip(c)
            .step_by(n)
            .filter(|v| !v.is_normal() && v.to_f32() != 0.0 && v.is_finite())
            .count() as u64,
        _ => 0,
    }
}

/// The share of samples sitting exactly at the format's upper limit, when
/// that limit holds far more samples than the values just below it: the
/// sign of a bake that saturated instead of scaling.
fn clipping(v: &Volume, f: &Field, name: &str) -> Option<Finding> {
    let (limit, step) = match (v.sample_type(), v.normalized) {
        (SampleType::U8, true) => (1.0, 1.0 / 255.0),
        (SampleType::U16, true) => (1.0, 1.0 / 65535.0),
        (SampleType::I8, true) => (1.0, 1.0 / 127.0),
        (SampleType::I16, true) => (1.0, 1.0 / 32767.0),
        _ => return None,
    };
    let n = f.len() as f64;
    // At the maximum, and (compared with it) the mean count per level over
    // the 8 levels below, in one pass.
    let (top, low) = (limit - step * 0.5, limit - step * 8.5);
    let (at, below) = f.values().fold((0u64, 0u64), |(a, b), x| {
        if x >= top {
            (a + 1, b)
        } else if x >= low {
            (a, b + 1)
        } else {
            (a, b)
        }
    });
    let (at, below) = (at as f64, below as f64 / 8.0);
    let share = at / n;
    if share > 0.005 && at > 4.0 * below.max(1.0) {
        let idx = f.values().position(|x| x >= limit - step * 0.5)?;
        Some(
            Finding::new(
                "clipped",
                Severity::Warn,
                format!(
                    "channel {name}: {:.2}% of samples sit at the format's maximum, {:.0}× more than at the levels just below",
                    share * 100.0,
                    at / below.max(1.0)
                ),
                share,
                0.005,
            )
            .at(f.ijk(idx))
            .advise("the baked values exceed the format's range and were clamped: rescale before quantizing, or use a float format"),
        )
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::volume::Dims;

    #[test]
    fn nan_and_constant_channels_are_found() {
        let mut data = vec![0.5f32; 2 * 8];
        data[6] = f32::NAN;
        let v = Volume::new(Dims::new(2, 2, 2), 2, Samples::F32(data.into())).unwrap();
        let f = check(&v, false);
        let nan = f
            .iter()
            .find(|f| f.id == "non-finite")
            .expect("nan finding");
        assert_eq!(nan.voxel, Some([1, 1, 0]));
        assert!(f.iter().any(|f| f.id == "constant-channel"));
    }

    #[test]
    fn saturation_is_clipping_but_a_ramp_is_not() {
        let ramp: Vec<u8> = (0..4096u32).map(|i| (i % 256) as u8).collect();
        let v = Volume::new(Dims::new(16, 16, 16), 1, Samples::U8(ramp.into())).unwrap();
        assert!(!check(&v, false).iter().any(|f| f.id == "clipped"));
        let sat: Vec<u8> = (0..4096u32)
            .map(|i| (i as f32 * 0.1).min(255.0) as u8)
            .collect();
        let v = Volume::new(Dims::new(16, 16, 16), 1, Samples::U8(sat.into())).unwrap();
        assert!(check(&v, false).iter().any(|f| f.id == "clipped"));
    }
}
