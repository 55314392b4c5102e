//! Built-in transfer functions. Each is defined on the normalized axis; the
//! caller sets the value domain (the volume's range, or the preset's own for
//! "ct", which is in Hounsfield units).

use super::{ColourPoint, OpacityPoint, TfError, TransferFunction};

/// Names accepted by [`preset`].
pub fn preset_names() -> &'static [&'static str] {
    &["grey", "marble", "hot", "spike", "ct"]
}

/// A preset by name, over the domain [0, 1] except "ct" ([−1024, 3071] HU).
pub fn preset(name: &str) -> Result<TransferFunction, TfError> {
    let c = |x: f32, rgb: [f32; 3]| ColourPoint { x, rgb };
    let o = |x: f32, tau: f32| OpacityPoint { x, tau };
    let (colour, opacity, domain) = match name.to_ascii_lowercase().as_str() {
        // A plain ramp: brighter and denser with value.
        "grey" | "gray" => (
            vec![c(0.0, [0.0; 3]), c(1.0, [1.0; 3])],
            vec![o(0.0, 0.0), o(1.0, 0.1)],
            [0.0, 1.0],
        ),
        "marble" => (marble_colours(), marble_opacity(), [0.0, 1.0]),
        // Black, red, yellow, white ("hot" colour map).
        "hot" => (
            vec![
                c(0.0, [0.0; 3]),
                c(0.35, [1.0, 0.0, 0.0]),
                c(0.7, [1.0, 1.0, 0.0]),
                c(1.0, [1.0; 3]),
            ],
            vec![o(0.0, 0.0), o(1.0, 0.15)],
            [0.0, 1.0],
        ),
        // The hard case for slicing: a thin, dense iso-shell around u = 0.5.
        // Post-classification misses it between slices; pre-integration
        // catches every slab whose value range crosses it.
        "spike" => (
            vec![c(0.0, [1.0, 0.85, 0.6]), c(1.0, [1.0, 0.85, 0.6])],
            vec![
                o(0.0, 0.0),
                o(0.49, 0.0),
                o(0.5, 3.0),
                o(0.51, 0.0),
                o(1.0, 0.0),
            ],
            [0.0, 1.0],
        ),
        // CT in Hounsfield units: air and lung clear, fat faint yellow, soft
        // tissue red, bone white and dense.
        "ct" => {
            let hu = |h: f32| (h + 1024.0) / 4095.0;
            (
                vec![
                    c(0.0, [0.0; 3]),
                    c(hu(-100.0), [0.9, 0.8, 0.5]),
                    c(hu(40.0), [0.8, 0.3, 0.25]),
                    c(hu(300.0), [0.95, 0.9, 0.8]),
                    c(1.0, [1.0; 3]),
                ],
                vec![
                    o(0.0, 0.0),
                    o(hu(-200.0), 0.0),
                    o(hu(-100.0), 0.005),
                    o(hu(40.0), 0.03),
                    o(hu(200.0), 0.01),
                    o(hu(300.0), 0.08),
                    o(hu(1500.0), 0.5),
                    o(1.0, 0.8),
                ],
                [-1024.0, 3071.0],
            )
        }
        other => return Err(TfError::UnknownPreset(other.to_string())),
    };
    Ok(TransferFunction {
        name: name.to_ascii_lowercase(),
        domain,
        colour,
        opacity,
    })
}

// The Blue Marble colour table, as the chapter's marble volume uses it:
// csp = clamp(4v − 3, 0, 1) through a Catmull-Rom colour spline.
// TODO: once `crate::bake::marble::marble_table(n)` is merged, sample that
// table here instead, so that the bake and the preset cannot disagree.
const PALE_BLUE: [f64; 3] = [0.25, 0.25, 0.35];
const MEDIUM_BLUE: [f64; 3] = [0.10, 0.10, 0.30];
const DARK_BLUE: [f64; 3] = [0.05, 0.05, 0.26];
const DARKER_BLUE: [f64; 3] = [0.03, 0.03, 0.20];

/// The spline's knots, first and last being end tangent controls.
const MARBLE_KNOTS: [[f64; 3]; 13] = [
    PALE_BLUE,
    PALE_BLUE,
    MEDIUM_BLUE,
    MEDIUM_BLUE,
    MEDIUM_BLUE,
    PALE_BLUE,
    PALE_BLUE,
    DARK_BLUE,
    DARK_BLUE,
    DARKER_BLUE,
    DARKER_BLUE,
    PALE_BLUE,
    DARKER_BLUE,
];

/// A Catmull-Rom spline through `knots` at t ∈ [0, 1] (RenderMan's
/// `spline()`: n knots make n − 3 spans; the end knots only set tangents).
pub(crate) fn catmull_rom(knots: &[[f64; 3]], t: f64) -> [f64; 3] {
    let spans = knots.len().saturating_sub(3).max(1);
    let x = t.clamp(0.0, 1.0) * spans as f64;
    let span = (x.floor() as usize).min(spans - 1);
    let f = x - span as f64;
    let k = |i: usize| knots[(span + i).min(knots.len() - 1)];
    let (k0, k1, k2, k3) = (k(0), k(1), k(2), k(3));
    [0, 1, 2].map(|c| {
        0.5 * ((-k0[c] + 3.0 * k1[c] - 3.0 * k2[c] + k3[c]) * f * f * f
            + (2.0 * k0[c] - 5.0 * k1[c] + 4.0 * k2[c] - k3[c]) * f * f
            + (-k0[c] + k2[c]) * f
            + 2.0 * k1[c])
    })
}

/// Marble colour at value v ∈ [0, 1].
pub(crate) fn marble_colour(v: f64) -> [f64; 3] {
    catmull_rom(&MARBLE_KNOTS, (4.0 * v - 3.0).clamp(0.0, 1.0))
}

fn marble_colours() -> Vec<ColourPoint> {
    // Below v = 0.75 the colour is constant; above, 8 samples per spline span
    // keep the piecewise-linear copy within 1/255 of the spline.
    const STEPS: usize = 80;
    let mut pts = vec![ColourPoint {
        x: 0.0,
        rgb: PALE_BLUE.map(|c| c as f32),
    }];
    for k in 0..=STEPS {
        let v = 0.75 + 0.25 * k as f64 / STEPS as f64;
        pts.push(ColourPoint {
            x: v as f32,
            rgb: marble_colour(v).map(|c| c as f32),
        });
    }
    pts
}

fn marble_opacity() -> Vec<OpacityPoint> {
    vec![
        OpacityPoint { x: 0.0, tau: 0.01 },
        OpacityPoint { x: 0.75, tau: 0.02 },
        OpacityPoint { x: 1.0, tau: 0.08 },
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_preset_validates() {
        for n in preset_names() {
            let mut tf = preset(n).unwrap();
            tf.validate().unwrap();
            assert_eq!(&tf.name, n);
        }
        assert!(matches!(preset("nope"), Err(TfError::UnknownPreset(_))));
    }

    #[test]
    fn marble_spline_hits_its_knots() {
        // spline(0) is the second knot, spline(1) the second to last.
        assert_eq!(marble_colour(0.2), PALE_BLUE);
        let end = marble_colour(1.0);
        for c in 0..3 {
            assert!((end[c] - PALE_BLUE[c]).abs() < 1e-12);
        }
        // At span boundaries the spline passes through the inner knots.
        let at = |t: f64| marble_colour((t + 3.0) / 4.0);
        assert!((at(0.1)[2] - MEDIUM_BLUE[2]).abs() < 1e-12);
        assert!((at(0.8)[2] - DARKER_BLUE[2]).abs() < 1e-12);
    }

    #[test]
    fn marble_points_follow_the_spline() {
        let tf = preset("marble").unwrap();
        for k in 0..1000 {
            let v = k as f64 / 999.0;
            let (a, b) = (tf.colour_at(v), marble_colour(v));
            for c in 0..3 {
                assert!((a[c] - b[c]).abs() < 1.0 / 255.0, "v={v}");
            }
        }
    }
}
