//! Quality as an error target: from "at most 1 LSB" (one 8-bit step of
//! premultiplied colour, 1/255) to a slice count, a pre-integration table
//! size and an early-termination threshold, with the error predicted for
//! them.
//!
//! The error model is the one `volscope bench` and tests/accuracy_render.rs
//! measure, split into the three sources they separate:
//!
//! - **Slab discretization** falls as the slice count grows, at a rate that
//!   depends entirely on the scene: in `volscope bench --medium` (README,
//!   lavapipe) 128 post-classified slices leave 0.6 LSB on the sphere and
//!   236 LSB on the spike TF over turbulence, and pre-integration pays on
//!   the spike (128 pre-integrated ≈ 512 post-classified) but not on the
//!   sphere at 32 slices. No closed formula covers that, so it is *measured* per scene: a
//!   [`Probe`] renders a small image (32², the default view) with the f64
//!   slicer ([`super::cpu_slicer`], the same algorithm as the GPU paths)
//!   at a ladder of slice counts and compares each with the f64 reference
//!   integrator ([`crate::reference`]). The first count of the ladder under
//!   budget is chosen. The probe's maximum is multiplied by
//!   [`PROBE_MARGIN`]: a larger image holds more pixels and so may have a
//!   larger maximum. In `quality_plan_meets_its_target` the 64² GPU
//!   maximum was 0.6–0.85 of the probe's, so 1.5 is a safety factor for
//!   larger images and other views, not a fitted value.
//! - **Early termination** (compute path) drops at most
//!   (1 − threshold)·E_max of colour (accuracy case 15, measured equal to
//!   the bound): it gets a quarter of the budget.
//! - **Target rounding**: the GPU composites in f32 (compute, or raster
//!   promoted past [`super::promote::blend_capacity`]), so one final
//!   rounding of at most 0.5 LSB into an 8-bit display, which is not
//!   counted against the target (the target is for the linear image).
//!
//! The pre-integration table has 513² entries (error floor 8.6e-4 in α per
//! slab on the spike preset at Δ = 0.5, `bilinear_lookup_error_is_small`),
//! and 1025² for targets under 1 LSB; the probe uses the table it picks,
//! so its floor is part of the measured error.

use super::camera::Camera;
use super::cpu_slicer::{self, CpuTables, CpuVolume};
use super::slicer::SlicePlan;
use super::upload::world_half_extent;
use super::{Classify, RenderPath, RenderSettings};
use crate::reference::{self, compare, RefOptions, RefVolume};
use crate::tf::{self, TransferFunction};
use crate::volume::{Dims, Volume};

/// Error targets offered to users, in 8-bit steps.
pub const TARGETS_LSB: [f64; 4] = [0.5, 1.0, 2.0, 4.0];

/// Slice counts tried, in order.
pub const LADDER: [u32; 8] = [32, 64, 128, 256, 512, 1024, 2048, 4096];

/// Side of the probe image.
pub const PROBE_SIZE: u32 = 32;

/// Largest edge of the volume the probe measures: a larger volume is
/// box-filtered to at most this many voxels a side first. A 512³ u16 volume
/// otherwise took an f64 copy (1.07 GB) and an f32 one (537 MB) for a
/// 32² image that cannot resolve more than a few hundred voxels across.
/// The filtered volume lacks the finest detail, so for such volumes the
/// slab error it predicts is that of the detail a 256³ view shows (on a
/// smooth ball, filtering to half the resolution predicted 0.9–1.5× the
/// error of the full one: more slices, not fewer).
pub const PROBE_EDGE: u32 = 256;

/// Factor from the probe's largest error to the predicted largest error of
/// a full-size image of the same scene (see the module notes).
pub const PROBE_MARGIN: f64 = 1.5;

/// What a quality target turns into.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QualityPlan {
    /// The target, in 8-bit steps.
    pub target_lsb: f64,
    /// Slices over the box's depth.
    pub slices: u32,
    /// Side of the pre-integration table.
    pub preint_size: usize,
    /// Early-termination threshold (1: off; raster never terminates).
    pub termination: f32,
    /// Predicted largest error, in 8-bit steps: probe × margin plus the
    /// termination bound.
    pub predicted_lsb: f64,
    /// False when even the most slices of the ladder miss the target.
    pub met: bool,
}

/// Channel 0 of `v` in shader-visible units, box-filtered to at most
/// `edge` voxels a side when it is larger (one pass over the samples, no
/// copy of the whole volume).
fn channel0_within(v: &Volume, edge: u32) -> (Dims, Vec<f32>) {
    let d = v.dims();
    let to = Dims::new(d.w.min(edge), d.h.min(edge), d.d.min(edge));
    let ch = v.channels.max(1) as usize;
    let (s, norm) = (v.data(), v.normalized);
    if to == d {
        let n = d.voxel_count().unwrap_or(0);
        return (d, (0..n).map(|i| s.get(i * ch, norm)).collect());
    }
    let row = |f: usize, n: usize, out: &mut [f32]| {
        for (k, o) in out.iter_mut().enumerate().take(n) {
            *o = s.get((f + k) * ch, norm);
        }
    };
    let values = super::resample::resample_with(row, d, 1, to);
    (to, values)
}

/// A scene measured once: the reference image of a small view.
#[derive(Debug, Clone)]
pub struct Probe {
    vol: CpuVolume,
    tf: TransferFunction,
    camera: Camera,
    table: Vec<[f32; 4]>,
    reference: Vec<[f64; 4]>,
}

impl Probe {
    /// Measure channel 0 of `volume` through `tf` from `camera` (the
    /// reference renders scalars only). Costs one f64 reference render of
    /// [`PROBE_SIZE`]² pixels.
    pub fn new(volume: &Volume, tf: &TransferFunction, camera: &Camera) -> Self {
        Self::with_edge(volume, tf, camera, PROBE_EDGE)
    }

    /// [`Self::new`] with the volume filtered to at most `edge` voxels a
    /// side.
    pub fn with_edge(volume: &Volume, tf: &TransferFunction, camera: &Camera, edge: u32) -> Self {
        let (dims, texels) = channel0_within(volume, edge.max(2));
        let rv = RefVolume {
            dims: dims.to_array().map(|x| x as usize),
            values: texels.iter().map(|&x| x as f64).collect(),
            half_extent: world_half_extent(volume),
            box_axes: crate::view::box_axes(volume),
        };
        let reference = reference::render(
            &rv,
            tf,
            camera,
            PROBE_SIZE,
            PROBE_SIZE,
            &RefOptions::default(),
        );
        let vol = CpuVolume {
            dims,
            channels: 1,
            source_channels: 1,
            texels,
            premultiplied: false,
            half_extent: world_half_extent(volume),
            box_axes: crate::view::box_axes(volume),
        };
        Self {
            vol,
            tf: tf.clone(),
            camera: *camera,
            table: tf::bake_1d(tf, tf::DEFAULT_TABLE_SIZE),
            reference,
        }
    }

    /// Largest error of the f64 slicer against the reference on the probe
    /// image, in 8-bit steps, at `slices` with `classify`.
    pub fn error_lsb(&self, slices: u32, classify: Classify, preint_size: usize) -> f64 {
        let s = RenderSettings {
            classify,
            slices: Some(slices),
            ..RenderSettings::default()
        };
        let view = self.camera.view_placed(
            self.vol.half_extent,
            self.vol.box_axes,
            PROBE_SIZE,
            PROBE_SIZE,
        );
        let Ok(plan) = SlicePlan::new(&view, s.spacing, s.slices) else {
            return f64::INFINITY;
        };
        let preint = (classify == Classify::Preint)
            .then(|| tf::preintegrate(&self.tf, preint_size, plan.delta));
        let tables = CpuTables {
            domain: self.tf.domain,
            table: &self.table,
            preint: preint.as_ref(),
        };
        match cpu_slicer::render(&self.vol, tables, &self.camera, &s, PROBE_SIZE, PROBE_SIZE) {
            Ok(img) => compare(&img, &self.reference).max_lsb,
            Err(_) => f64::INFINITY,
        }
    }

    /// Predicted largest error of a full-size image at `slices` (the
    /// probe's times [`PROBE_MARGIN`]), with the default table.
    pub fn predict_lsb(&self, slices: u32, classify: Classify) -> f64 {
        self.error_lsb(slices, classify, tf::DEFAULT_PREINT_SIZE) * PROBE_MARGIN
    }

    /// The plan for `target_lsb` on `path` with `classify`.
    pub fn plan(&self, target_lsb: f64, path: RenderPath, classify: Classify) -> QualityPlan {
        let target_lsb = if target_lsb.is_finite() && target_lsb > 0.0 {
            target_lsb
        } else {
            1.0
        };
        let preint_size = if target_lsb < 1.0 {
            1025
        } else {
            tf::DEFAULT_PREINT_SIZE
        };
        // A quarter of the budget to early termination on the compute path.
        let (termination, term_lsb) = match path {
            RenderPath::Raster => (1.0f32, 0.0),
            RenderPath::Compute => {
                let thr = termination_for(target_lsb, &self.tf);
                (thr, (1.0 - thr as f64) * max_emission(&self.tf) * 255.0)
            }
        };
        let budget = target_lsb - term_lsb;
        let mut best = None;
        for &n in &LADDER {
            let e = self.error_lsb(n, classify, preint_size) * PROBE_MARGIN;
            best = Some((n, e));
            if e <= budget {
                break;
            }
        }
        let (slices, e) = best.unwrap_or((LADDER[LADDER.len() - 1], f64::INFINITY));
        QualityPlan {
            target_lsb,
            slices,
            preint_size,
            termination,
            predicted_lsb: e + term_lsb,
            met: e <= budget,
        }
    }
}

/// Brightest emission of `tf` (at least 1e-3).
fn max_emission(tf: &TransferFunction) -> f64 {
    tf.colour
        .iter()
        .flat_map(|p| p.rgb)
        .fold(0.0f32, f32::max)
        .max(1e-3) as f64
}

/// Early-termination threshold that spends a quarter of `target_lsb` on
/// what stopping drops, (1 − threshold)·E_max (accuracy case 15), kept in
/// [0.9, 1].
pub fn termination_for(target_lsb: f64, tf: &TransferFunction) -> f32 {
    (1.0 - 0.25 * target_lsb / (255.0 * max_emission(tf))).clamp(0.9, 1.0) as f32
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::volume::{Grid, Samples};

    fn smooth(n: u32) -> Volume {
        let mut s = Vec::new();
        for z in 0..n {
            for y in 0..n {
                for x in 0..n {
                    let p = [x, y, z].map(|c| (c as f64 + 0.5) / n as f64 - 0.5);
                    let r = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
                    s.push(((1.0 - 2.2 * r).clamp(0.0, 1.0) * 255.0).round() as u8);
                }
            }
        }
        let mut v = Volume::with_levels(
            Grid::unit(Dims::new(n, n, n)),
            1,
            vec![Samples::U8(s.into())],
        )
        .unwrap();
        v.normalized = true;
        v
    }

    #[test]
    fn a_large_volume_is_probed_through_a_bounded_copy_with_the_same_prediction() {
        // A smooth ball: filtering it to half its resolution keeps the
        // slab error the probe measures within a factor of two, while the
        // copy the probe holds is an eighth of the voxels.
        let v = smooth(64);
        let tf = crate::tf::preset("hot").unwrap();
        let cam = Camera::default();
        let full = Probe::with_edge(&v, &tf, &cam, 64);
        let half = Probe::with_edge(&v, &tf, &cam, 32);
        assert_eq!(full.vol.texels.len(), 64 * 64 * 64);
        assert_eq!(half.vol.texels.len(), 32 * 32 * 32);
        assert_eq!(half.vol.half_extent, full.vol.half_extent, "same box");
        for slices in [32, 64, 128] {
            let (a, b) = (
                full.error_lsb(slices, Classify::Post, 257),
                half.error_lsb(slices, Classify::Post, 257),
            );
            eprintln!("{slices} slices: {a:.3} LSB full, {b:.3} LSB filtered");
            assert!(a > 0.0 && b > 0.0);
            // Measured: 0.9× to 1.5× (at 32 slices the filtered copy's
            // trilinear kinks between texels are twice as far apart and
            // sharper), which errs towards more slices.
            assert!(b >= 0.75 * a && b <= 2.0 * a + 0.1, "{a} vs {b}");
        }
    }
}
