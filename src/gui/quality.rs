//! The render panel's quality estimate, measured off the UI thread.
//!
//! A probe (one small f64 reference render, see src/render/quality.rs)
//! costs from a fraction of a second to seconds, so it runs on a worker
//! thread, once per volume and transfer function; what a target turns into
//! is then a few f64 slicer renders of the probe image, also on the worker.
//! Results are kept for the last request; the panel shows "measuring…"
//! until they arrive, and asks for nothing while a pointer button is down
//! (a transfer-function drag would otherwise restart it every frame).

use super::bridge::{self, QualityPlan, QualityProbe};
use crate::session::state::RenderSettings;
use crate::session::tf_model::TransferFunction;
use crate::volume::Volume;
use std::sync::mpsc::{channel, Receiver};
use std::sync::{Arc, Mutex};

/// What the panel asked for.
#[derive(Debug, Clone, PartialEq)]
struct Key {
    volume: usize,
    tf: String,
    settings: (u8, bool, u32, u32),
}

/// The answer: the plan for a target, or the prediction for hand-set slices.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// Slices to draw.
    pub slices: u32,
    /// Predicted largest error in 8-bit steps.
    pub predicted_lsb: f64,
    /// The target was reachable (always true for hand-set slices).
    pub met: bool,
}

#[derive(Default)]
struct Worker {
    key: Option<Key>,
    result: Option<Estimate>,
    pending: Option<Receiver<(Estimate, Arc<QualityProbe>)>>,
    probe: Option<(usize, String, Arc<QualityProbe>)>,
}

static WORKER: Mutex<Option<Worker>> = Mutex::new(None);

/// The estimate for these settings, `None` while it is being measured or
/// when the volume is not a scalar one (the reference models channel 0).
pub fn estimate(
    ctx: &egui::Context,
    volume: &Arc<Volume>,
    tf: &TransferFunction,
    s: &RenderSettings,
    idle: bool,
) -> Option<Estimate> {
    if volume.channels != 1 {
        return None;
    }
    let key = Key {
        volume: Arc::as_ptr(volume) as usize,
        tf: serde_json::to_string(tf).unwrap_or_default(),
        settings: (
            s.path as u8,
            s.preintegrated,
            s.quality_lsb.to_bits(),
            if s.quality_lsb > 0.0 { 0 } else { s.slices },
        ),
    };
    let mut guard = WORKER.lock().ok()?;
    let w = guard.get_or_insert_with(Worker::default);
    if let Some(rx) = &w.pending {
        if let Ok((e, probe)) = rx.try_recv() {
            w.result = Some(e);
            w.pending = None;
            if let Some(k) = &w.key {
                w.probe = Some((k.volume, k.tf.clone(), probe));
            }
        }
    }
    if w.key.as_ref() == Some(&key) {
        return if w.pending.is_some() { None } else { w.result };
    }
    if !idle || w.pending.is_some() {
        // Ask again when the drag ends or the running measurement is done.
        return None;
    }
    let probe = w
        .probe
        .as_ref()
        .filter(|(v, t, _)| *v == key.volume && *t == key.tf)
        .map(|(_, _, p)| p.clone());
    let (tx, rx) = channel();
    let (volume, tf, s, repaint) = (volume.clone(), tf.clone(), *s, ctx.clone());
    let spawned = std::thread::Builder::new()
        .name("volscope-quality".into())
        .spawn(move || {
            let probe = probe.unwrap_or_else(|| Arc::new(bridge::quality_probe(&volume, &tf)));
            let (path, classify) = bridge::quality_modes(&s);
            let e = if s.quality_lsb > 0.0 {
                let p: QualityPlan = probe.plan(s.quality_lsb as f64, path, classify);
                Estimate {
                    slices: p.slices,
                    predicted_lsb: p.predicted_lsb,
                    met: p.met,
                }
            } else {
                Estimate {
                    slices: s.slices,
                    predicted_lsb: probe.predict_lsb(s.slices, classify),
                    met: true,
                }
            };
            let _ = tx.send((e, probe));
            repaint.request_repaint();
        });
    if spawned.is_ok() {
        w.key = Some(key);
        w.pending = Some(rx);
    }
    None
}
