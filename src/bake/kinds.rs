//! Each kind's bake: the options it checks, the metadata it records and the
//! field it evaluates.

use super::*;

/// What every kind's bake is given.
#[derive(Clone, Copy)]
pub(super) struct Job<'a> {
    pub(super) opts: &'a BakeOptions,
    pub(super) n: u32,
    pub(super) format: TexelFormat,
    pub(super) progress: Progress<'a>,
}

/// The volume's metadata, key then value.
type Meta = Vec<(String, String)>;

/// The chapter's sphere, or its octant for mirror-once: its own bytes in
/// R8, else 1 − d² in the format asked for.
pub(super) fn bake_sphere(kind: Kind, job: &Job, meta: &mut Meta) -> Samples {
    let Job {
        n,
        format,
        progress,
        ..
    } = *job;
    let octant = kind == Kind::SphereOctant;
    if octant {
        meta[1].1 = "[0,1]^3 (one octant; mirror-once gives [-1,1]^3)".into();
        meta[2].1 = "texel centres x = (2i+1)/(2N)".into();
    }
    if format == TexelFormat::R8 {
        meta.push(("values".into(), "the chapter's bytes: (unsigned char)(255*(1-d^2)), f32 coordinates accumulated as its loop does".into()));
        Samples::U8(sphere::chapter_bytes(n, octant, progress).into())
    } else {
        meta.push((
            "values".into(),
            "1 - d^2 inside the unit ball, 0 outside".into(),
        ));
        render(&sphere::SphereField::new(n, octant), n, format, progress)
    }
}

/// Noise, turbulence and marble, which share the lattice and its options.
pub(super) fn bake_noise(kind: Kind, job: &Job, meta: &mut Meta) -> Result<Samples, BakeError> {
    let Job {
        opts,
        n,
        format,
        progress,
    } = *job;
    let p = turbulence_params(opts, kind)?;
    let noise = opts.seed.map_or_else(Noise::reference, Noise::seeded);
    meta.push(("frequency".into(), opts.frequency.to_string()));
    meta.push(("periodic".into(), opts.periodic.to_string()));
    meta.push((
        "permutation".into(),
        opts.seed
            .map_or("Perlin 2002 reference".into(), |s| format!("seed {s}")),
    ));
    if kind == Kind::Noise {
        meta.push(("values".into(), "0.5*noise + 0.5, clamped to [0,1]".into()));
        let f = noise::NoiseField::new(noise, n, opts.frequency, opts.periodic);
        Ok(render(&f, n, format, progress))
    } else {
        meta.push(("octaves".into(), p.octaves.to_string()));
        meta.push(("abs".into(), p.abs.to_string()));
        let f = turbulence::TurbulenceField::new(noise, n, p);
        if kind == Kind::Turbulence {
            meta.push(("values".into(), turbulence::VALUES_DOC.into()));
            Ok(render(&f, n, format, progress))
        } else {
            meta.push(("values".into(), marble::VALUES_DOC.into()));
            Ok(render(&marble::MarbleField(f), n, format, progress))
        }
    }
}

/// The specular lookup table (N·H, |H| or H·H, exponent).
pub(super) fn bake_specular(job: &Job, meta: &mut Meta) -> Result<Samples, BakeError> {
    let Job {
        opts,
        n,
        format,
        progress,
    } = *job;
    if !(opts.kmax.is_finite() && (1.0..=1e6).contains(&opts.kmax)) {
        return Err(BakeError::Option(format!(
            "--kmax {}: give an exponent from 1 to 1e6",
            opts.kmax
        )));
    }
    meta[1].1 = format!(
        "s = N.H in [0,1], t = {} in [0,1], r: k = 1 + (kmax-1) r in [1,{}]",
        if opts.t_is_hh { "H.H" } else { "|H|" },
        opts.kmax
    );
    meta[2].1 = "texel centres s = (i+0.5)/N".into();
    meta.push(("values".into(), specular::VALUES_DOC.into()));
    let f = specular::SpecularField {
        n,
        kmax: opts.kmax,
        t_is_hh: opts.t_is_hh,
    };
    Ok(render(&f, n, format, progress))
}

/// The tube light's light vectors and attenuation.
pub(super) fn bake_tube_light(job: &Job, meta: &mut Meta) -> Result<Samples, BakeError> {
    let Job {
        opts,
        n,
        format,
        progress,
    } = *job;
    let r = radius(opts, 0.5)?;
    for (name, p) in [("--a", opts.a), ("--b", opts.b)] {
        if p.iter().any(|c| !c.is_finite()) {
            return Err(BakeError::Option(format!(
                "{name} {p:?}: give three finite numbers"
            )));
        }
    }
    meta.push(("segment".into(), format!("{:?} to {:?}", opts.a, opts.b)));
    meta.push(("radius".into(), r.to_string()));
    meta.push(("values".into(), tube_light::VALUES_DOC.into()));
    let f = tube_light::TubeField {
        n,
        a: opts.a,
        b: opts.b,
        radius: r,
    };
    Ok(render(&f, n, format, progress))
}

/// A point light's attenuation.
pub(super) fn bake_point_light(job: &Job, meta: &mut Meta) -> Result<Samples, BakeError> {
    let Job {
        opts,
        n,
        format,
        progress,
    } = *job;
    let r = radius(opts, 1.0)?;
    if !(opts.falloff_k.is_finite() && opts.falloff_k >= 0.0) {
        return Err(BakeError::Option(format!(
            "--k {}: give a finite number ≥ 0",
            opts.falloff_k
        )));
    }
    meta.push(("curve".into(), opts.curve.describe(opts.falloff_k)));
    meta.push(("radius".into(), r.to_string()));
    let f = point_light::PointField {
        n,
        radius: r,
        curve: opts.curve,
        k: opts.falloff_k,
    };
    Ok(render(&f, n, format, progress))
}
