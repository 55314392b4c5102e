//! A/B comparison: a second volume "B" loaded against the one on screen
//! ("A"), the per-channel differences from [`crate::analysis::diff`], and
//! what the views need to show A, B or |A − B| as a heat map.
//!
//! B is read by the same loading code as a normal open
//! ([`super::loader::load_document`]) and compared on a worker thread, so a
//! large pair never stalls the UI. A B that cannot be read, or whose grid or
//! channel count differs from A's, is refused and nothing changes.

use super::document::Document;
use super::loader::{load_document, LoadRequest};
use crate::analysis::{diff, DiffReport};
use crate::volume::{SampleType, Volume};
use egui::{Color32, ColorImage};
use std::path::PathBuf;
use std::sync::mpsc::{channel, Receiver, Sender};
use std::sync::Arc;

/// What the slice and 3D views show while a comparison is loaded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CompareMode {
    /// The volume that was open (A).
    #[default]
    A,
    /// The comparison volume (B).
    B,
    /// |A − B| per voxel as a heat map in the slice views (the 3D view
    /// keeps A).
    Difference,
}

impl CompareMode {
    /// Label of its control.
    pub fn label(self) -> &'static str {
        match self {
            Self::A => "Show A",
            Self::B => "Show B",
            Self::Difference => "Difference |A-B|",
        }
    }
}

/// A loaded comparison.
pub struct Comparison {
    /// The volume compared against (B).
    pub b: Document,
    /// Per-channel max, RMS, PSNR and the worst places (magnitudes moved
    /// into [`Self::magnitude`]).
    pub report: DiffReport,
    /// |A − B| per voxel, the largest over the channels, in the units the
    /// probe shows (as a shader reads the values).
    pub magnitude: Arc<Vec<f32>>,
    /// The largest of [`Self::magnitude`]: the top of the heat map's scale.
    pub max: f32,
    /// What the views show.
    pub mode: CompareMode,
    /// One step of A's stored integer type, for the scale (None: float).
    step: Option<(f32, &'static str)>,
}

impl Comparison {
    /// Build from a finished diff.
    /// The comparison holds no reference to A, so A stays editable in place
    /// (channel semantics) while it is shown.
    pub fn new(a: &Volume, b: Document, mut report: DiffReport) -> Self {
        let magnitude: Vec<f32> = std::mem::take(&mut report.magnitude)
            .into_iter()
            .map(|x| x as f32)
            .collect();
        let max = magnitude.iter().cloned().fold(0.0f32, f32::max);
        Self {
            b,
            report,
            magnitude: Arc::new(magnitude),
            max,
            mode: CompareMode::A,
            step: file_step(a),
        }
    }

    /// The heat map's scale in words: the top value and, for integer
    /// files, how many steps of the stored type it is ("0.1569 = 40 steps
    /// of 1/255").
    pub fn scale_text(&self) -> String {
        let top = super::probe::fmt_value(self.max);
        match self.step {
            Some((step, name)) if self.max > 0.0 => {
                format!("{top} = {:.0} steps of {name}", self.max / step)
            }
            _ => top,
        }
    }
}

/// One step of the stored integer type in the units values are shown in,
/// with its name; None for floating-point files.
pub fn file_step(v: &Volume) -> Option<(f32, &'static str)> {
    let norm = v.normalized;
    Some(match (v.sample_type(), norm) {
        (SampleType::U8, true) => (1.0 / 255.0, "1/255"),
        (SampleType::I8, true) => (1.0 / 127.0, "1/127"),
        (SampleType::U16, true) => (1.0 / 65535.0, "1/65535"),
        (SampleType::I16, true) => (1.0 / 32767.0, "1/32767"),
        (SampleType::U8 | SampleType::I8 | SampleType::U16 | SampleType::I16, false) => (1.0, "1"),
        _ => return None,
    })
}

/// Colour of `t` in [0, 1] on the heat map: black, red, orange, yellow,
/// white. Zero is black so that equal voxels vanish and a single changed
/// one stands out.
pub fn heat_colour(t: f32) -> Color32 {
    const STOPS: [(f32, [f32; 3]); 5] = [
        (0.0, [0.0, 0.0, 0.0]),
        (0.3, [170.0, 0.0, 0.0]),
        (0.6, [255.0, 120.0, 0.0]),
        (0.85, [255.0, 230.0, 40.0]),
        (1.0, [255.0, 255.0, 255.0]),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        1.0
    };
    let i = STOPS.iter().position(|s| s.0 >= t).unwrap_or(4).max(1);
    let (t0, c0) = STOPS[i - 1];
    let (t1, c1) = STOPS[i];
    let f = (t - t0) / (t1 - t0);
    let c = [0, 1, 2].map(|k| (c0[k] + (c1[k] - c0[k]) * f).round() as u8);
    Color32::from_rgb(c[0], c[1], c[2])
}

/// The heat map of one slice of `magnitude` (x fastest on grid `dims`),
/// scaled so that `max` is white, as one tile (row 0 at the top, as
/// [`crate::session::slice::render_slice`] lays it out).
pub fn heat_slice(
    magnitude: &[f32],
    dims: [u32; 3],
    normal: crate::session::state::Axis,
    index: u32,
    max: f32,
) -> ColorImage {
    let (a, b) = normal.plane();
    let (w, h) = (dims[a], dims[b]);
    let index = index.min(dims[normal.index()].saturating_sub(1));
    let scale = if max > 0.0 { 1.0 / max } else { 0.0 };
    let mut pixels = Vec::with_capacity((w * h) as usize);
    for v in 0..h {
        for u in 0..w {
            let ijk = crate::session::slice::voxel_of(normal, index, u, v);
            let i = ijk[0] as usize
                + dims[0] as usize * (ijk[1] as usize + dims[1] as usize * ijk[2] as usize);
            pixels.push(heat_colour(magnitude.get(i).map_or(0.0, |m| m * scale)));
        }
    }
    ColorImage::new([w as usize, h as usize], pixels)
}

/// A finished comparison load.
pub struct CompareDone {
    /// What was asked.
    pub request: LoadRequest,
    /// B and the differences against `a`, or why not, in words.
    pub result: Result<(Document, DiffReport), String>,
    /// The A it was compared with.
    pub a: Arc<Volume>,
}

/// Loads B and compares it with A on a worker thread. A newer request
/// makes the result of an older one be dropped.
pub struct CompareWorker {
    tx: Sender<(u64, CompareDone)>,
    rx: Receiver<(u64, CompareDone)>,
    generation: u64,
    pending: bool,
    repaint: Option<egui::Context>,
}

impl CompareWorker {
    /// A worker that wakes `ctx` when a comparison is ready.
    pub fn new(ctx: egui::Context) -> Self {
        let (tx, rx) = channel();
        Self {
            tx,
            rx,
            generation: 0,
            pending: false,
            repaint: Some(ctx),
        }
    }

    /// Load `req` as B and compare it with `a`.
    pub fn request(&mut self, req: LoadRequest, a: Arc<Volume>) {
        self.generation += 1;
        self.pending = true;
        let (tx, g, ctx) = (self.tx.clone(), self.generation, self.repaint.clone());
        let fallback = (self.tx.clone(), req.clone(), Arc::clone(&a));
        let spawned = std::thread::Builder::new()
            .name("volscope-compare".into())
            .spawn(move || {
                let result = load_and_compare(&req, &a);
                let _ = tx.send((
                    g,
                    CompareDone {
                        request: req,
                        result,
                        a,
                    },
                ));
                if let Some(ctx) = ctx {
                    ctx.request_repaint();
                }
            });
        if let Err(e) = spawned {
            let (tx, request, a) = fallback;
            let _ = tx.send((
                g,
                CompareDone {
                    request,
                    result: Err(format!("could not start a thread: {e}")),
                    a,
                },
            ));
        }
    }

    /// The latest finished comparison, if one arrived.
    pub fn poll(&mut self) -> Option<CompareDone> {
        while let Ok((g, done)) = self.rx.try_recv() {
            if g == self.generation {
                self.pending = false;
                return Some(done);
            }
        }
        None
    }

    /// True while a comparison is being loaded or computed.
    pub fn busy(&self) -> bool {
        self.pending
    }
}

/// Read B and diff it against A (the worker's body). The error names B's
/// file and says what does not match.
pub fn load_and_compare(req: &LoadRequest, a: &Volume) -> Result<(Document, DiffReport), String> {
    let b = load_document(req)?;
    let report = compare(a, &b)?;
    Ok((b, report))
}

/// Diff A against an already loaded B, with the refusal in words.
pub fn compare(a: &Volume, b: &Document) -> Result<DiffReport, String> {
    diff(a, &b.volume).map_err(|e| {
        format!(
            "{} cannot be compared: {e} (B {} × {} channel(s), A {} × {}); B must have A's grid and channels",
            b.name,
            b.volume.dims(),
            b.volume.channels,
            a.dims(),
            a.channels
        )
    })
}

/// B's values, A's and A − B at one voxel, for the probe.
#[derive(Debug, Clone, PartialEq)]
pub struct CompareProbe {
    /// A's values as a shader reads them.
    pub a: Vec<f32>,
    /// B's values.
    pub b: Vec<f32>,
    /// A − B per channel.
    pub diff: Vec<f32>,
}

impl CompareProbe {
    /// Read voxel `ijk` of both volumes (same grid).
    pub fn at(a: &Volume, b: &Volume, ijk: [u32; 3]) -> Self {
        let n = a.channels.min(b.channels);
        let av: Vec<f32> = (0..n).map(|c| a.value(ijk[0], ijk[1], ijk[2], c)).collect();
        let bv: Vec<f32> = (0..n).map(|c| b.value(ijk[0], ijk[1], ijk[2], c)).collect();
        let diff = av.iter().zip(&bv).map(|(x, y)| x - y).collect();
        Self { a: av, b: bv, diff }
    }
}

/// Where B comes from when the user picks `path`: a raw file whose name
/// gives no fitting layout is read with A's raw layout, since B must have
/// A's grid anyway.
pub fn request_for(path: PathBuf, a: &Document, name_fits: bool) -> LoadRequest {
    let raw = if super::loader::needs_raw_layout(&path) && !name_fits {
        a.raw
    } else {
        None
    };
    LoadRequest {
        path,
        raw,
        reload: false,
        component: 0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::volume::{Dims, Samples};

    #[test]
    fn the_heat_ramp_runs_from_black_to_white_and_rises() {
        assert_eq!(heat_colour(0.0), Color32::BLACK);
        assert_eq!(heat_colour(1.0), Color32::WHITE);
        assert_eq!(heat_colour(f32::NAN), Color32::WHITE);
        let lum = |c: Color32| c.r() as u32 + c.g() as u32 + c.b() as u32;
        let mut last = 0;
        for i in 0..=100 {
            let l = lum(heat_colour(i as f32 / 100.0));
            assert!(l >= last, "not monotonic at {i}");
            last = l;
        }
    }

    #[test]
    fn the_heat_slice_lights_only_the_changed_voxel() {
        let dims = [4u32, 3, 2];
        let mut m = vec![0.0f32; 24];
        // Voxel (2, 1, 1).
        m[2 + 4 * (1 + 3)] = 0.5;
        let img = heat_slice(&m, dims, crate::session::state::Axis::Z, 1, 0.5);
        assert_eq!(img.size, [4, 3]);
        for (p, c) in img.pixels.iter().enumerate() {
            let want = if p == 2 + 4 {
                Color32::WHITE
            } else {
                Color32::BLACK
            };
            assert_eq!(*c, want, "pixel {p}");
        }
    }

    #[test]
    fn the_scale_names_file_steps() {
        let a = Volume::new(Dims::new(2, 2, 2), 1, Samples::U8(vec![0; 8].into())).unwrap();
        let mut bb = vec![0u8; 8];
        bb[3] = 40;
        let b = Document::new(
            Volume::new(Dims::new(2, 2, 2), 1, Samples::U8(bb.into())).unwrap(),
            None,
            None,
        );
        let r = compare(&a, &b).unwrap();
        let c = Comparison::new(&a, b, r);
        assert!((c.max - 40.0 / 255.0).abs() < 1e-6);
        assert!(
            c.scale_text().contains("40 steps of 1/255"),
            "{}",
            c.scale_text()
        );
        let other = Document::new(
            Volume::new(Dims::new(2, 2, 1), 1, Samples::U8(vec![0; 4].into())).unwrap(),
            None,
            None,
        );
        let e = compare(&a, &other).unwrap_err();
        assert!(e.contains("dimensions differ"), "{e}");
    }
}
