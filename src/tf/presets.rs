//! Built-in transfer functions. Each is defined on the normalized axis; the
//! caller sets the value domain (the volume's range, or the preset's own for
//! "ct", which is in Hounsfield units).

use super::{ColourPoint, OpacityPoint, TfError, TransferFunction};

/// Names accepted by [`preset`].
pub fn preset_names() -> &'static [&'static str] {
    &[
        "grey",
        "marble",
        "hot",
        "spike",
        "ct",
        "ct-bone",
        "ct-soft-tissue",
        "ct-lung",
        "ct-angio",
        "ct-skin",
        "mr-default",
        "mr-angio",
        "density",
    ]
}

/// True when the preset's domain is in Hounsfield units (keep it rather
/// than fitting it to the data's range).
pub fn preset_is_hu(name: &str) -> bool {
    name.eq_ignore_ascii_case("ct")
        || super::medical::medical(name)
            .is_some_and(|m| m.scale == super::medical::Scale::Hounsfield)
}

fn from_medical(m: &super::medical::MedicalPreset) -> TransferFunction {
    let domain = match m.scale {
        super::medical::Scale::Hounsfield => super::medical::HU_DOMAIN,
        super::medical::Scale::Relative => [0.0, 1.0],
    };
    TransferFunction {
        name: m.name.to_string(),
        domain,
        colour: m
            .colour
            .iter()
            .map(|&(x, rgb)| ColourPoint {
                x: m.normalized(x),
                rgb,
            })
            .collect(),
        opacity: m
            .opacity
            .iter()
            .map(|&(x, a)| OpacityPoint {
                x: m.normalized(x),
                tau: super::tau_from_alpha(a as f64) as f32,
            })
            .collect(),
    }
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
        other => match super::medical::medical(other) {
            Some(m) => return Ok(from_medical(m)),
            None => return Err(TfError::UnknownPreset(other.to_string())),
        },
    };
    Ok(TransferFunction {
        name: name.to_ascii_lowercase(),
        domain,
        colour,
        opacity,
    })
}

// The Blue Marble colour table, the same function the `marble` bake uses
// (`bake::marble`), so the live preset and the baked volume cannot disagree.
// Over a turbulence texel T the spline's argument is clamp(8T − 3, 0, 1):
// constant below T = 3/8 and above T = 1/2.

/// Marble colour at turbulence texel value v ∈ [0, 1].
pub(crate) fn marble_colour(v: f64) -> [f64; 3] {
    crate::bake::marble::marble_colour_for_texel(v)
}

fn marble_colours() -> Vec<ColourPoint> {
    // 16 points per spline span (10 spans over T ∈ [3/8, 1/2]) keep the
    // piecewise-linear copy well within 1/255 of the spline.
    const STEPS: usize = 160;
    let point = |v: f64| ColourPoint {
        x: v as f32,
        rgb: marble_colour(v).map(|c| c as f32),
    };
    let mut pts = vec![point(0.0)];
    for k in 0..=STEPS {
        pts.push(point(0.375 + 0.125 * k as f64 / STEPS as f64));
    }
    pts.push(point(1.0));
    pts
}

fn marble_opacity() -> Vec<OpacityPoint> {
    // Clear at 0 so empty space stays empty; the veins (high v) densest.
    let o = |x: f32, tau: f32| OpacityPoint { x, tau };
    vec![o(0.0, 0.0), o(0.5, 0.01), o(0.75, 0.03), o(1.0, 0.1)]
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
    fn live_marble_on_turbulence_matches_the_baked_marble() {
        use crate::bake::{bake, BakeOptions, Kind, TexelFormat};
        let o = |format| BakeOptions {
            size: Some(32),
            format: Some(format),
            ..Default::default()
        };
        let turb = bake(Kind::Turbulence, &o(TexelFormat::R32f), None).unwrap();
        let baked = bake(Kind::Marble, &o(TexelFormat::Rgba8), None).unwrap();
        let tf = preset("marble").unwrap();
        let mut worst = 0.0f64;
        for i in 0..turb.data().len() {
            let live = tf.colour_at(tf.normalize(turb.data().get(i, false) as f64));
            for (c, l) in live.iter().enumerate() {
                let b = baked.data().get(i * 4 + c, true) as f64;
                worst = worst.max((l - b).abs());
            }
        }
        // The baked bytes round to nearest (0.5/255); the rest is the
        // preset's piecewise-linear copy of the spline.
        assert!(worst <= 1.0 / 255.0, "worst {worst}");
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
