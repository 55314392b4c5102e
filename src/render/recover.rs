//! Surviving a lost GPU device: [`Resilient`] keeps what a frame is made
//! from on the CPU (the volume, its upload options and the transfer
//! function) next to the GPU objects made from them, so that when the
//! device goes away (driver reset, GPU removed, `Device::destroy`) it can
//! open a new device and build the pipelines, the volume texture and the
//! tables again. The frame that found the loss reports it as
//! [`RenderError::DeviceLost`]; the next one draws on the new device.

use super::{
    read_target, Camera, ContextOptions, GpuContext, RenderError, RenderSettings, Scene, Target,
    TargetFormat, TfTextures, UploadOptions, VolumeRenderer, VolumeTexture,
};
use crate::tf::TransferFunction;
use crate::volume::Volume;
use std::sync::Arc;

/// GPU objects built from the CPU state.
struct Built {
    renderer: VolumeRenderer,
    volume: VolumeTexture,
    tables: TfTextures,
    target: Option<Target>,
}

/// A renderer for one volume that rebuilds itself after a device loss.
pub struct Resilient {
    ctx: GpuContext,
    fallback: ContextOptions,
    volume: Arc<Volume>,
    upload: UploadOptions,
    tf: TransferFunction,
    built: Option<Built>,
    recoveries: u32,
}

impl Resilient {
    /// Build the pipelines, upload `volume` and the tables on `ctx`. After
    /// a loss, a new device is opened on the same adapter, or as
    /// `fallback` says when that fails.
    pub fn new(
        ctx: GpuContext,
        fallback: ContextOptions,
        volume: Arc<Volume>,
        upload: UploadOptions,
        tf: TransferFunction,
    ) -> Result<Self, RenderError> {
        let mut r = Self {
            ctx,
            fallback,
            volume,
            upload,
            tf,
            built: None,
            recoveries: 0,
        };
        r.build()?;
        Ok(r)
    }

    fn build(&mut self) -> Result<(), RenderError> {
        let renderer = VolumeRenderer::new(&self.ctx)?;
        let volume = VolumeTexture::new_shared(&self.ctx, &self.volume, self.upload)?;
        let tables = TfTextures::new(&self.ctx, &self.tf)?;
        self.built = Some(Built {
            renderer,
            volume,
            tables,
            target: None,
        });
        Ok(())
    }

    /// The device in use now.
    pub fn context(&self) -> &GpuContext {
        &self.ctx
    }

    /// The volume on the CPU (the original, never the downsampled copy).
    pub fn volume(&self) -> &Arc<Volume> {
        &self.volume
    }

    /// How many times the device was replaced.
    pub fn recoveries(&self) -> u32 {
        self.recoveries
    }

    /// Notes from the volume's upload (downsampling and format fallbacks).
    pub fn notes(&self) -> &[String] {
        self.built.as_ref().map_or(&[], |b| &b.volume.notes)
    }

    /// Open a new device and build everything on it again from the CPU
    /// state.
    pub fn recover(&mut self) -> Result<(), RenderError> {
        self.built = None;
        let ctx = self.ctx.reopen(&self.fallback)?;
        log::info!("GPU device recreated on {}", ctx.describe());
        self.ctx = ctx;
        self.recoveries += 1;
        self.build()
    }

    /// Render a `width`×`height` frame and read it back (linear,
    /// premultiplied RGBA). A device lost before or during the frame gives
    /// [`RenderError::DeviceLost`] and the next call recreates everything.
    pub fn frame(
        &mut self,
        camera: &Camera,
        settings: &RenderSettings,
        width: u32,
        height: u32,
        format: TargetFormat,
    ) -> Result<Vec<[f32; 4]>, RenderError> {
        if self.built.is_none() {
            self.recover()?;
        }
        let r = self.draw(camera, settings, width, height, format);
        if r.is_err() && self.ctx.lost_reason().is_some() {
            self.built = None;
            let why = self.ctx.lost_reason().unwrap_or_default();
            return Err(RenderError::DeviceLost(why));
        }
        if let Err(RenderError::DeviceLost(_)) = &r {
            self.built = None;
        }
        r
    }

    fn draw(
        &mut self,
        camera: &Camera,
        settings: &RenderSettings,
        width: u32,
        height: u32,
        format: TargetFormat,
    ) -> Result<Vec<[f32; 4]>, RenderError> {
        self.ctx.ensure_alive()?;
        let Some(b) = &mut self.built else {
            return Err(RenderError::Invalid("renderer state incomplete".into()));
        };
        let fits = b
            .target
            .as_ref()
            .is_some_and(|t| t.width == width && t.height == height && t.format == format);
        if !fits {
            b.target = Some(Target::new(&self.ctx, width, height, format)?);
        }
        let Some(target) = &b.target else {
            return Err(RenderError::Invalid("renderer state incomplete".into()));
        };
        let scene = Scene {
            volume: &b.volume,
            camera,
            settings,
        };
        b.renderer
            .render(&self.ctx, scene, &mut b.tables, target, None)?;
        let px = read_target(&self.ctx, target)?;
        self.ctx.check_lost()?;
        Ok(px)
    }
}
