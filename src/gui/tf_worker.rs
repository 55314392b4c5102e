//! Recomputes the transfer function's lookup and pre-integration tables on
//! a worker thread, so dragging a control point never stalls a frame.
//! Only the newest request matters: older ones still queued are skipped.

use crate::session::tf_model::{preintegrate, TransferFunction};
use std::sync::mpsc::{channel, Receiver, Sender};

/// Entries in the lookup table.
pub const LUT_SIZE: usize = 256;

/// Tables for one transfer function.
#[derive(Debug, Clone, PartialEq)]
pub struct TfTables {
    /// Increases with every request; the view re-renders when it changes.
    pub generation: u64,
    /// `LUT_SIZE` RGBA entries, straight (not premultiplied) colour.
    pub lut: Vec<[f32; 4]>,
    /// `LUT_SIZE²` pre-integrated entries, `[back * n + front]`.
    pub preintegrated: Vec<[f32; 4]>,
}

/// The worker.
pub struct TfWorker {
    tx: Option<Sender<(u64, TransferFunction)>>,
    rx: Receiver<TfTables>,
    generation: u64,
}

impl TfWorker {
    /// Start the worker thread; `wake` is called when tables are ready.
    pub fn new(wake: impl Fn() + Send + 'static) -> Self {
        let (tx, jobs) = channel::<(u64, TransferFunction)>();
        let (done, rx) = channel();
        let spawned = std::thread::Builder::new()
            .name("volscope-tf".into())
            .spawn(move || {
                while let Ok(mut job) = jobs.recv() {
                    while let Ok(newer) = jobs.try_recv() {
                        job = newer;
                    }
                    if done.send(compute(job.0, &job.1)).is_err() {
                        break;
                    }
                    wake();
                }
            });
        Self {
            tx: spawned.is_ok().then_some(tx),
            rx,
            generation: 0,
        }
    }

    /// Ask for tables of `tf`; returns the request's generation. Without a
    /// worker thread the tables are computed here and returned at once.
    pub fn request(&mut self, tf: &TransferFunction) -> (u64, Option<TfTables>) {
        self.generation += 1;
        let g = self.generation;
        match &self.tx {
            Some(tx) if tx.send((g, tf.clone())).is_ok() => (g, None),
            _ => (g, Some(compute(g, tf))),
        }
    }

    /// The newest finished tables, if any arrived.
    pub fn poll(&self) -> Option<TfTables> {
        self.rx.try_iter().last()
    }
}

/// Compute tables synchronously.
pub fn compute(generation: u64, tf: &TransferFunction) -> TfTables {
    let lut = tf.lut(LUT_SIZE);
    let preintegrated = preintegrate(&lut);
    TfTables {
        generation,
        lut,
        preintegrated,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn newest_request_wins() {
        let mut w = TfWorker::new(|| {});
        let mut tf = TransferFunction::grey();
        w.request(&tf);
        tf.opacity[1].a = 1.0;
        let (g, _) = w.request(&tf);
        let mut last = None;
        for _ in 0..200 {
            if let Some(t) = w.poll() {
                last = Some(t);
                if last.as_ref().is_some_and(|t| t.generation == g) {
                    break;
                }
            }
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        let t = last.unwrap();
        assert_eq!(t.generation, g);
        assert_eq!(t.lut.len(), LUT_SIZE);
        assert_eq!(t.preintegrated.len(), LUT_SIZE * LUT_SIZE);
        assert!((t.lut[LUT_SIZE - 1][3] - 1.0).abs() < 0.01);
    }
}
