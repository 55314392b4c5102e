//! Light-vector checks (bx2 or snorm in RGB, attenuation maybe in A):
//! unit length against the quantization floor, zero vectors, the 128-as-zero
//! half-offset, shortening under trilinear filtering, and whether the
//! vectors point where the attenuation says the light is.

use super::{field::quantum, Field, Finding, Severity};
use crate::volume::{ChannelSemantics, SampleType, Volume};

/// Midpoints of neighbouring vectors shorter than this darken N·L by more
/// than 10%, which shows.
pub const SHORTENING_MIN: f64 = 0.9;
/// Vectors shorter than this are treated as "zero", not as badly scaled.
pub const ZERO_LENGTH: f64 = 0.5;

struct Vectors {
    v: Vec<[f64; 3]>,
    dims: crate::volume::Dims,
}

fn decode(v: &Volume, half_offset: bool) -> Vectors {
    let r = Field::channel(v, 0);
    let g = Field::channel(v, 1);
    let b = Field::channel(v, 2);
    let bx2 = v.semantics != ChannelSemantics::SnormVector;
    let off = if half_offset { 1.0 / 255.0 } else { 0.0 };
    let dec = |c: f64| if bx2 { 2.0 * c - 1.0 - off } else { c };
    let vv = (0..r.len())
        .map(|i| [dec(r.get(i)), dec(g.get(i)), dec(b.get(i))])
        .collect();
    Vectors {
        v: vv,
        dims: r.dims,
    }
}

fn len(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

/// Largest length error quantization alone can cause: √3 times the
/// per-component error (a full step for bx2, since v = 2c − 1 doubles the
/// half-step rounding error; half a step for snorm; relative epsilon for floats).
pub fn quantization_floor(v: &Volume) -> f64 {
    let comp = match quantum(v) {
        Some(q) if v.semantics == ChannelSemantics::SnormVector => q / 2.0,
        Some(q) => q,
        None => match v.sample_type() {
            SampleType::F16 => 2f64.powi(-11),
            _ => 2f64.powi(-24),
        },
    };
    3f64.sqrt() * comp
}

/// All vector findings.
pub fn check(v: &Volume) -> Vec<Finding> {
    let mut out = Vec::new();
    if v.channels < 3 {
        out.push(Finding::new(
            "vector-channels",
            Severity::Error,
            format!("{} channels: a vector volume needs RGB", v.channels),
            v.channels as f64,
            3.0,
        ));
        return out;
    }
    let floor = quantization_floor(v);
    let a = decode(v, false);
    let (rms_a, max_a, worst_a, zeros, hist) = length_stats(&a);
    let n = a.v.len() as f64;
    let limit = 2.0 * floor;
    let sev = if max_a > limit {
        Severity::Error
    } else {
        Severity::Info
    };
    let mut fi = Finding::new(
        "vector-length",
        sev,
        format!(
            "|v| − 1: max {max_a:.4}, RMS {rms_a:.4} (quantization floor {floor:.4}); histogram {}",
            hist
        ),
        max_a,
        limit,
    )
    .advise(if sev == Severity::Error {
        "vectors are not unit length: normalise before quantizing, and encode c = 0.5·v + 0.5 rounded to nearest"
    } else {
        "unit length within the quantization of the format"
    });
    fi.voxel = worst_a.map(|i| ijk(&a, i));
    out.push(fi);
    if zeros > 0 {
        let share = zeros as f64 / n;
        out.push(
            Finding::new(
                "zero-vector",
                if share > 0.001 { Severity::Warn } else { Severity::Info },
                format!("{zeros} vectors shorter than {ZERO_LENGTH} ({:.3}%)", share * 100.0),
                share,
                0.001,
            )
            .advise("a zero vector gives black lighting: define a direction where the light vector is undefined (on the light itself)"),
        );
    }
    if v.sample_type() == SampleType::U8 && v.semantics != ChannelSemantics::SnormVector {
        let b = decode(v, true);
        let (rms_b, _, _, _, _) = length_stats(&b);
        if rms_a > floor / 2.0 && rms_b < 0.6 * rms_a {
            out.push(
                Finding::new(
                    "half-offset",
                    Severity::Warn,
                    format!("decoding as c·2 − 1 − 1/255 fits unit length better (RMS {rms_b:.4} vs {rms_a:.4}): 128 was used as zero"),
                    rms_b / rms_a,
                    0.6,
                )
                .advise("encode with c = round(127.5·v + 127.5) so that 2c − 1 decodes it, or decode with c·2 − 1 − 1/255"),
            );
        }
    }
    out.push(shortening(&a));
    if v.channels == 4 {
        out.extend(agreement_with_attenuation(v, &a));
    }
    out
}

fn ijk(a: &Vectors, i: usize) -> [u32; 3] {
    let w = a.dims.w as usize;
    let h = a.dims.h as usize;
    [(i % w) as u32, ((i / w) % h) as u32, (i / (w * h)) as u32]
}

fn length_stats(a: &Vectors) -> (f64, f64, Option<usize>, u64, String) {
    let (mut sq, mut n, mut max, mut worst, mut zeros) = (0.0, 0u64, 0.0, None, 0u64);
    let mut bins = [0u64; 6];
    for (i, x) in a.v.iter().enumerate() {
        let l = len(*x);
        if !l.is_finite() {
            continue;
        }
        if l < ZERO_LENGTH {
            zeros += 1;
            continue;
        }
        let e = l - 1.0;
        sq += e * e;
        n += 1;
        if e.abs() > max {
            max = e.abs();
            worst = Some(i);
        }
        let b = match e.abs() {
            x if x < 0.002 => 0,
            x if x < 0.005 => 1,
            x if x < 0.01 => 2,
            x if x < 0.02 => 3,
            x if x < 0.05 => 4,
            _ => 5,
        };
        bins[b] += 1;
    }
    let hist = format!(
        "<0.002: {}, <0.005: {}, <0.01: {}, <0.02: {}, <0.05: {}, ≥0.05: {}",
        bins[0], bins[1], bins[2], bins[3], bins[4], bins[5]
    );
    ((sq / n.max(1) as f64).sqrt(), max, worst, zeros, hist)
}

/// Length of the average of neighbouring vectors: what trilinear filtering
/// returns halfway between two texels.
fn shortening(a: &Vectors) -> Finding {
    let d = a.dims;
    let n = d.to_array();
    let mut worst: Vec<(f64, [u32; 3])> = Vec::new();
    let (mut short, mut pairs) = (0u64, 0u64);
    for k in 0..d.d {
        for j in 0..d.h {
            for i in 0..d.w {
                let p = [i, j, k];
                let x = a.v[d.voxel_index(i, j, k)];
                if len(x) < ZERO_LENGTH {
                    continue;
                }
                for ax in 0..3 {
                    if p[ax] + 1 >= n[ax] {
                        continue;
                    }
                    let mut q = p;
                    q[ax] += 1;
                    let y = a.v[d.voxel_index(q[0], q[1], q[2])];
                    if len(y) < ZERO_LENGTH {
                        continue;
                    }
                    let m = len([
                        (x[0] + y[0]) / 2.0,
                        (x[1] + y[1]) / 2.0,
                        (x[2] + y[2]) / 2.0,
                    ]) / ((len(x) + len(y)) / 2.0);
                    pairs += 1;
                    if m < SHORTENING_MIN {
                        short += 1;
                    }
                    if worst.len() < 5 || m < worst[worst.len() - 1].0 {
                        worst.push((m, p));
                        worst.sort_by(|a, b| a.0.total_cmp(&b.0));
                        worst.truncate(5);
                    }
                }
            }
        }
    }
    let share = short as f64 / pairs.max(1) as f64;
    let min = worst.first().map_or(1.0, |w| w.0);
    let places: Vec<String> = worst
        .iter()
        .map(|(m, p)| format!("({},{},{}) {m:.3}", p[0], p[1], p[2]))
        .collect();
    let mut f = Finding::new(
        "filter-shortening",
        if share > 0.01 { Severity::Warn } else { Severity::Info },
        format!(
            "trilinear filtering shortens vectors to {min:.3} at worst; {:.2}% of neighbour pairs below {SHORTENING_MIN}; worst: {}",
            share * 100.0,
            places.join(", ")
        ),
        share,
        0.01,
    )
    .advise("renormalise after sampling in the shader (with an epsilon guard), or raise the resolution where vectors turn fast");
    f.voxel = worst.first().map(|w| w.1);
    f
}

/// Do the vectors point up the attenuation gradient (toward the light)?
/// Compares each vector with ∇A and finds the signed axis permutation that
/// fits best: identity is right, −identity is a sign error, one flipped axis
/// is a flip of that axis in the layout (a Y flip, a reversed slice order),
/// and a permutation is an axis swap.
fn agreement_with_attenuation(v: &Volume, a: &Vectors) -> Vec<Finding> {
    let att = Field::channel(v, 3);
    let d = att.dims;
    if d.w < 3 || d.h < 3 || d.d < 3 {
        return vec![];
    }
    let Some(m) = mean_alignment(&att, a) else {
        return vec![];
    };
    let (score, p, s) = best_permutation(&m);
    let agreement = m[0][0] + m[1][1] + m[2][2];
    let names = ["x", "y", "z"];
    let identity = p == [0, 1, 2];
    if identity && s == [1.0; 3] {
        return vec![Finding::new(
            "light-direction",
            Severity::Info,
            format!(
                "vectors point up the attenuation gradient (agreement {:.2} of 3)",
                agreement
            ),
            agreement,
            0.0,
        )
        .advise("vectors and attenuation agree on where the light is")];
    }
    let (id, what, advice) = if identity && s == [-1.0; 3] {
        (
            "light-sign",
            "vectors point away from the light the attenuation describes".to_string(),
            "negate the vectors: store the direction toward the light, L = light − p".to_string(),
        )
    } else if identity {
        let flipped: Vec<&str> = (0..3).filter(|&r| s[r] < 0.0).map(|r| names[r]).collect();
        (
            "axis-flip",
            format!("the {} axis of the vectors disagrees with the attenuation's layout", flipped.join(", ")),
            match flipped.as_slice() {
                ["y"] => "a Y flip: rows are stored bottom-up (or the y component's sign is wrong)".to_string(),
                ["z"] => "slice order reversed: z slices are stored back to front (or the z sign is wrong)".to_string(),
                _ => format!("flip the {} axis of the data, or negate those components", flipped.join(", ")),
            },
        )
    } else {
        let swapped: Vec<String> = (0..3)
            .filter(|&r| p[r] != r)
            .map(|r| format!("{}→{}", names[r], names[p[r]]))
            .collect();
        (
            "axis-swap",
            format!("vector components match other gradient axes ({})", swapped.join(", ")),
            "the axes are swapped between the vectors and the grid: check the loop order of the baking code (x must be fastest)".to_string(),
        )
    };
    vec![Finding::new(
        id,
        Severity::Error,
        format!("{what} (best fit {score:.2} of 3, as stored {agreement:.2})"),
        agreement,
        score,
    )
    .advise(advice)]
}

/// The mean over interior voxels (attenuation above 0, neither vector nor
/// gradient zero) of the unit vector times the unit attenuation gradient,
/// as a matrix: row r, column c is vector component r against gradient
/// axis c. None where no voxel counts.
fn mean_alignment(att: &Field, a: &Vectors) -> Option<[[f64; 3]; 3]> {
    let d = att.dims;
    let mut m = [[0.0f64; 3]; 3];
    let mut n = 0u64;
    for k in 1..d.d - 1 {
        for j in 1..d.h - 1 {
            for i in 1..d.w - 1 {
                let g = [
                    att.at(i + 1, j, k) - att.at(i - 1, j, k),
                    att.at(i, j + 1, k) - att.at(i, j - 1, k),
                    att.at(i, j, k + 1) - att.at(i, j, k - 1),
                ];
                let gl = len(g);
                let x = a.v[d.voxel_index(i, j, k)];
                let xl = len(x);
                if gl < 1e-9 || xl < ZERO_LENGTH || att.at(i, j, k) <= 0.0 {
                    continue;
                }
                for r in 0..3 {
                    for c in 0..3 {
                        m[r][c] += x[r] / xl * g[c] / gl;
                    }
                }
                n += 1;
            }
        }
    }
    if n == 0 {
        return None;
    }
    for row in &mut m {
        for x in row.iter_mut() {
            *x /= n as f64;
        }
    }
    Some(m)
}

/// The signed axis permutation that fits `m` best: its score (the sum of
/// the matched entries' magnitudes), the permutation and the signs.
fn best_permutation(m: &[[f64; 3]; 3]) -> (f64, [usize; 3], [f64; 3]) {
    // Best signed permutation: vector component r matches gradient axis p[r].
    const PERMS: [[usize; 3]; 6] = [
        [0, 1, 2],
        [0, 2, 1],
        [1, 0, 2],
        [1, 2, 0],
        [2, 0, 1],
        [2, 1, 0],
    ];
    let mut best = (f64::MIN, [0usize; 3], [1.0f64; 3]);
    for p in PERMS {
        let signs = [0, 1, 2].map(|r| if m[r][p[r]] >= 0.0 { 1.0 } else { -1.0 });
        let score: f64 = (0..3).map(|r| m[r][p[r]].abs()).sum();
        if score > best.0 + 1e-12 {
            best = (score, p, signs);
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::volume::{Dims, Samples};

    /// A point light at the centre: RGB = bx2 direction toward it, A = 1 − r².
    fn light(n: u32, scale: f64, flip_y: bool) -> Volume {
        let mut d = vec![0u8; (n * n * n * 4) as usize];
        let c = (n as f64 - 1.0) / 2.0;
        for k in 0..n {
            for j in 0..n {
                for i in 0..n {
                    let p = [i as f64 - c, j as f64 - c, k as f64 - c];
                    let l = len(p);
                    let dir = p.map(|x| -x / l * scale);
                    let att = (1.0 - (l / c).powi(2)).max(0.0);
                    let jj = if flip_y { n - 1 - j } else { j };
                    let o = ((k * n + jj) * n + i) as usize * 4;
                    for a in 0..3 {
                        d[o + a] = (dir[a] * 127.5 + 127.5).round() as u8;
                    }
                    d[o + 3] = (att * 255.0).round() as u8;
                }
            }
        }
        let mut v = Volume::new(Dims::new(n, n, n), 4, Samples::U8(d.into())).unwrap();
        v.semantics = ChannelSemantics::Bx2Vector;
        v
    }

    #[test]
    fn good_vectors_pass() {
        let f = check(&light(16, 1.0, false));
        assert!(f.iter().all(|f| f.severity != Severity::Error), "{f:#?}");
        assert!(f.iter().any(|f| f.id == "light-direction"));
    }

    #[test]
    fn scaled_vectors_fail_length() {
        let f = check(&light(16, 0.9, false));
        let l = f.iter().find(|f| f.id == "vector-length").unwrap();
        assert_eq!(l.severity, Severity::Error);
        assert!((l.value - 0.1).abs() < 0.01, "{l:?}");
    }

    #[test]
    fn y_flip_is_named() {
        let f = check(&light(16, 1.0, true));
        let x = f.iter().find(|f| f.id == "axis-flip").expect("flip found");
        assert!(x.advice.contains("Y flip"), "{x:?}");
    }
}
