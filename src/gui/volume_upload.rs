//! The 3D view's volume preparation and upload on a worker thread.
//!
//! Preparing a large volume (texel encoding, mip chain, brick ranges) and
//! uploading it takes seconds: 4096×512×512 took over a minute on a
//! software device. Run on the UI thread, it froze the window that long,
//! slice views included. A volume over [`BACKGROUND_BYTES`] is prepared
//! here instead, while the slice views, probe and panels work on the CPU
//! copy and the 3D view says how long it has been preparing. Smaller ones
//! are prepared in the frame, where it takes milliseconds.

use crate::render::{GpuContext, RenderError, UploadOptions, VolumeTexture};
use crate::volume::Volume;
use std::sync::mpsc::{self, Receiver, TryRecvError};
use std::sync::Arc;
use std::time::Instant;

/// Level-0 bytes past which a volume is prepared on a worker thread.
pub const BACKGROUND_BYTES: u64 = 32 << 20;

/// A volume being prepared and uploaded on a worker thread.
pub struct PendingUpload {
    /// (volume pointer, premultiplied): what the texture is for.
    pub key: (usize, bool),
    /// When the worker started.
    pub started: Instant,
    rx: Receiver<Result<VolumeTexture, RenderError>>,
}

impl PendingUpload {
    /// Start preparing `vol` on a worker thread; `wake` is asked to repaint
    /// when it is done.
    pub fn start(
        ctx: &GpuContext,
        vol: &Arc<Volume>,
        opts: UploadOptions,
        key: (usize, bool),
        wake: egui::Context,
    ) -> Result<Self, RenderError> {
        let (tx, rx) = mpsc::channel();
        let (ctx, vol) = (ctx.clone(), vol.clone());
        std::thread::Builder::new()
            .name("volume upload".into())
            .spawn(move || {
                let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    VolumeTexture::new_shared(&ctx, &vol, opts)
                }))
                .unwrap_or_else(|_| {
                    Err(RenderError::Invalid(
                        "preparing the volume for the GPU failed unexpectedly".into(),
                    ))
                });
                // The viewer may have moved on to another volume: then
                // nobody receives this, and it is dropped.
                let _ = tx.send(r);
                wake.request_repaint();
            })
            .map_err(|e| RenderError::Invalid(format!("cannot start the upload thread: {e}")))?;
        Ok(Self {
            key,
            started: Instant::now(),
            rx,
        })
    }

    /// The texture once it is ready (None while the worker runs).
    pub fn poll(&self) -> Option<Result<VolumeTexture, RenderError>> {
        match self.rx.try_recv() {
            Ok(r) => Some(r),
            Err(TryRecvError::Empty) => None,
            Err(TryRecvError::Disconnected) => Some(Err(stopped())),
        }
    }

    /// Wait for the texture (offscreen exports need it now).
    pub fn wait(self) -> Result<VolumeTexture, RenderError> {
        self.rx.recv().unwrap_or_else(|_| Err(stopped()))
    }
}

fn stopped() -> RenderError {
    RenderError::Invalid("the volume upload thread stopped without a result".into())
}

/// Whether `vol` is prepared on a worker thread at `threshold` bytes.
pub fn in_background(vol: &Volume, threshold: u64) -> bool {
    let bytes: u64 = vol.levels.first().map_or(0, |l| l.byte_len() as u64);
    bytes > threshold
}
