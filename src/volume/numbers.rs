//! Numbers as people read them: at most six significant digits in the
//! panels, the probe and `info`'s text (JSON keeps full precision), and the
//! length unit a file gives its spacing and origin.

use super::{Frame, Volume};

/// `x` with at most six significant digits and no trailing zeros:
/// `0.719942569732666` → `0.719943`, `-73.39768981933594` → `-73.3977`,
/// `1` → `1`. Very large or small magnitudes use an exponent.
pub fn sig6(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == 0.0 {
        return "0".into();
    }
    let mag = x.abs().log10().floor() as i32;
    if !(-4..6).contains(&mag) {
        let s = format!("{x:.5e}");
        return match s.split_once('e') {
            Some((m, e)) => format!("{}e{e}", trim(m)),
            None => s,
        };
    }
    let decimals = (5 - mag).max(0) as usize;
    trim(&format!("{x:.decimals$}")).to_string()
}

/// `1.50000` → `1.5`, `2.000` → `2`; integers are left alone.
fn trim(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

/// Three numbers joined by `sep`, each by [`sig6`].
pub fn sig6_triple(v: [f64; 3], sep: &str) -> String {
    v.map(sig6).join(sep)
}

impl Volume {
    /// The length unit of the spacing and origin: the file's own (NIfTI
    /// `xyzt_units`, NRRD `space units`, MRC's Å, OME-Zarr's axes, kept as
    /// the `space units` metadata), else mm where an anatomical frame
    /// implies it, else none (a texture's texels).
    pub fn length_unit(&self) -> Option<String> {
        let said = self
            .metadata
            .iter()
            .find(|(k, _)| k == "space units")
            .and_then(|(_, u)| {
                u.split_whitespace()
                    .next()
                    .map(|t| t.trim_matches('"').to_string())
            })
            .filter(|u| !u.is_empty());
        said.or_else(|| (self.grid.frame != Frame::None).then(|| "mm".to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn six_significant_digits_at_most() {
        assert_eq!(sig6(0.719942569732666), "0.719943");
        assert_eq!(sig6(-73.39768981933594), "-73.3977");
        assert_eq!(sig6(-64.11000061035156), "-64.11");
        assert_eq!(sig6(1.0), "1");
        assert_eq!(sig6(0.5), "0.5");
        assert_eq!(sig6(123456.7), "123457");
        assert_eq!(sig6(1234567.0), "1.23457e6");
        assert_eq!(sig6(12345.67), "12345.7");
        assert_eq!(sig6(0.000123456789), "0.000123457");
        assert_eq!(sig6(1.5e-7), "1.5e-7");
        assert_eq!(sig6(0.0), "0");
        assert_eq!(sig6(f64::NAN), "NaN");
    }

    #[test]
    fn the_unit_is_the_files_else_mm_in_an_anatomical_frame() {
        let mut v = Volume::new(
            super::super::Dims::new(1, 1, 1),
            1,
            super::super::Samples::U8(vec![0].into()),
        )
        .unwrap();
        assert_eq!(v.length_unit(), None);
        v.grid.frame = Frame::Ras;
        assert_eq!(v.length_unit().as_deref(), Some("mm"));
        v.metadata
            .push(("space units".into(), "\"µm\" \"µm\" \"µm\"".into()));
        assert_eq!(v.length_unit().as_deref(), Some("µm"));
    }
}
