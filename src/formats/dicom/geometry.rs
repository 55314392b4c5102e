//! Patient-space geometry: the slice normal from ImageOrientationPatient,
//! positions projected on it, the orientation in words, and the z spacing
//! of a stack of slices with warnings that say where it is uneven or where
//! slices are missing.

/// Dot product.
pub fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The unit slice normal, row × column direction; None when degenerate.
pub fn normal(iop: &[f64; 6]) -> Option<[f64; 3]> {
    let (r, c) = ([iop[0], iop[1], iop[2]], [iop[3], iop[4], iop[5]]);
    let n = [
        r[1] * c[2] - r[2] * c[1],
        r[2] * c[0] - r[0] * c[2],
        r[0] * c[1] - r[1] * c[0],
    ];
    let len = dot(n, n).sqrt();
    (len > 1e-6 && len.is_finite()).then(|| n.map(|x| x / len))
}

/// A number for messages: at most four decimals, trailing zeros dropped.
pub fn num(x: f64) -> String {
    let s = format!("{x:.4}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    if s == "-0" {
        "0".into()
    } else {
        s
    }
}

/// "axial; rows along (1, 0, 0), columns along (0, 1, 0)" and the like.
pub fn describe(iop: &[f64; 6]) -> String {
    let plane = match normal(iop) {
        None => "degenerate",
        Some(n) => {
            let a = n.map(f64::abs);
            if a[2] >= 0.9 {
                "axial"
            } else if a[1] >= 0.9 {
                "coronal"
            } else if a[0] >= 0.9 {
                "sagittal"
            } else {
                "oblique"
            }
        }
    };
    let v = |s: &[f64]| format!("({}, {}, {})", num(s[0]), num(s[1]), num(s[2]));
    format!(
        "{plane}; rows along {}, columns along {}",
        v(&iop[..3]),
        v(&iop[3..])
    )
}

/// The spacing of sorted positions `z` (ascending, distinct), taken as the
/// median gap, with warnings naming the slices (`name(i)`) around each
/// missing slice or uneven gap. None for fewer than two positions.
pub fn spacing(z: &[f64], name: &dyn Fn(usize) -> String) -> Option<(f64, Vec<String>)> {
    if z.len() < 2 {
        return None;
    }
    let gaps: Vec<f64> = z.windows(2).map(|w| w[1] - w[0]).collect();
    let mut sorted = gaps.clone();
    sorted.sort_by(|a, b| a.total_cmp(b));
    let m = sorted[sorted.len() / 2];
    let mut warnings = Vec::new();
    if m <= 0.0 || !m.is_finite() {
        return Some((
            1.0,
            vec!["slice positions do not increase: z spacing set to 1".into()],
        ));
    }
    let mut uneven = Vec::new();
    for (i, &d) in gaps.iter().enumerate() {
        if d > 1.5 * m {
            let k = ((d / m).round() as i64 - 1).max(1);
            warnings.push(format!(
                "{} missing between {} (z = {}) and {} (z = {}): a gap of {} mm where the spacing is {} mm",
                if k == 1 {
                    "a slice is".to_string()
                } else {
                    format!("about {k} slices are")
                },
                name(i),
                num(z[i]),
                name(i + 1),
                num(z[i + 1]),
                num(d),
                num(m)
            ));
        } else if (d - m).abs() > 0.01 * m + 1e-4 {
            uneven.push(format!(
                "{} mm between {} and {}",
                num(d),
                name(i),
                name(i + 1)
            ));
        }
    }
    if !uneven.is_empty() {
        let shown = uneven.len().min(3);
        let mut w = format!(
            "uneven slice spacing (the rest are {} mm apart): {}",
            num(m),
            uneven[..shown].join("; ")
        );
        if uneven.len() > shown {
            w.push_str(&format!("; and {} more", uneven.len() - shown));
        }
        warnings.push(w);
    }
    Some((m, warnings))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn name(i: usize) -> String {
        format!("s{i}")
    }

    #[test]
    fn even_stack_has_no_warnings() {
        let z = [0.0, 2.5, 5.0, 7.5];
        let (s, w) = spacing(&z, &name).unwrap();
        assert_eq!(s, 2.5);
        assert!(w.is_empty(), "{w:?}");
    }

    #[test]
    fn a_missing_slice_is_named() {
        let z = [0.0, 1.0, 2.0, 4.0, 5.0];
        let (s, w) = spacing(&z, &name).unwrap();
        assert_eq!(s, 1.0);
        assert_eq!(w.len(), 1);
        assert!(
            w[0].contains("a slice is missing between s2 (z = 2) and s3 (z = 4)"),
            "{}",
            w[0]
        );
    }

    #[test]
    fn uneven_gaps_are_listed() {
        let z = [0.0, 1.0, 2.0, 3.2, 4.2, 5.2];
        let (_, w) = spacing(&z, &name).unwrap();
        assert_eq!(w.len(), 1);
        assert!(w[0].contains("1.2 mm between s2 and s3"), "{}", w[0]);
    }

    #[test]
    fn orientation_words() {
        assert!(describe(&[1.0, 0.0, 0.0, 0.0, 1.0, 0.0]).starts_with("axial"));
        assert!(describe(&[1.0, 0.0, 0.0, 0.0, 0.0, -1.0]).starts_with("coronal"));
        assert!(describe(&[0.0, 1.0, 0.0, 0.0, 0.0, -1.0]).starts_with("sagittal"));
        assert!(describe(&[0.0; 6]).starts_with("degenerate"));
        assert_eq!(num(-0.0), "0");
        assert_eq!(num(0.661468), "0.6615");
    }
}
