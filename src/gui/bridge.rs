//! The one place where the GUI reaches the 3D renderer. The 3D view hands
//! it a [`FrameRequest`] (volume, camera, size, slice count, transfer
//! function tables) and gets back an egui texture to draw; nothing else in
//! `gui/` knows how the image was made.
//!
//! Frames are cached on their request: an unchanged request costs nothing,
//! so the view can ask every frame. The image is rendered off screen and
//! shown as an `egui::Image`, which also makes screenshots and tests see
//! exactly what the user sees.

use super::camera::OrbitCamera;
use super::cpu_raycast::{self, Field};
use super::state::RenderSettings;
use super::tf_model::TransferFunction;
use super::tf_worker::TfTables;
use crate::volume::Volume;
use egui::{ColorImage, TextureHandle, TextureId, TextureOptions};
use std::sync::Arc;
use std::time::Instant;

/// What to render this frame.
pub struct FrameRequest<'a> {
    /// The volume.
    pub volume: &'a Arc<Volume>,
    /// Camera.
    pub camera: OrbitCamera,
    /// Image size in pixels.
    pub size: [u32; 2],
    /// Slices (samples) across the volume.
    pub slices: u32,
    /// Transfer function tables.
    pub tables: &'a TfTables,
    /// The transfer function (for its data range).
    pub tf: &'a TransferFunction,
    /// Channel fed to the transfer function (None: luminance/first).
    pub channel: Option<u8>,
    /// Rendering settings.
    pub settings: RenderSettings,
}

/// What was shown.
#[derive(Debug, Clone, Copy)]
pub struct FrameInfo {
    /// Texture to draw.
    pub texture: TextureId,
    /// Its size in pixels.
    pub size: [u32; 2],
    /// Milliseconds the last render took.
    pub render_ms: f32,
    /// Slices used by the last render.
    pub slices: u32,
    /// True when this call rendered (false: cached).
    pub rendered: bool,
}

#[derive(Debug, Clone, PartialEq)]
struct FieldKey {
    volume: usize,
    channel: Option<u8>,
    range: [u32; 2],
}

#[derive(Debug, Clone, PartialEq)]
struct FrameKey {
    field: FieldKey,
    camera: OrbitCamera,
    size: [u32; 2],
    slices: u32,
    generation: u64,
}

/// The bridge to the renderer.
pub struct Bridge {
    adapter: String,
    field: Option<(FieldKey, Field)>,
    texture: Option<TextureHandle>,
    last: Option<(FrameKey, FrameInfo)>,
    image: Option<ColorImage>,
}

impl Bridge {
    /// A bridge for the window's wgpu state (None: no GPU, CPU rendering).
    pub fn new(render_state: Option<&eframe::egui_wgpu::RenderState>) -> Self {
        let adapter = render_state.map_or_else(
            || "no GPU adapter".to_string(),
            |rs| {
                let i = rs.adapter.get_info();
                format!("{} ({:?})", i.name, i.backend)
            },
        );
        Self {
            adapter,
            field: None,
            texture: None,
            last: None,
            image: None,
        }
    }

    /// The adapter's name and backend, for the status bar.
    pub fn adapter_name(&self) -> &str {
        &self.adapter
    }

    /// Which path produced the image, for the status bar.
    pub fn path_name(&self) -> &'static str {
        "CPU ray casting"
    }

    /// The last rendered image (for tests and diagnostics).
    pub fn last_image(&self) -> Option<&ColorImage> {
        self.image.as_ref()
    }

    /// Render (or reuse) the frame for `req`.
    pub fn frame(&mut self, ctx: &egui::Context, req: &FrameRequest<'_>) -> Option<FrameInfo> {
        let size = req.size.map(|x| x.clamp(1, 4096));
        let field_key = FieldKey {
            volume: Arc::as_ptr(req.volume) as usize,
            channel: req.channel,
            range: req.tf.range.map(f32::to_bits),
        };
        let key = FrameKey {
            field: field_key.clone(),
            camera: req.camera,
            size,
            slices: req.slices,
            generation: req.tables.generation,
        };
        if let Some((k, info)) = &self.last {
            if *k == key && self.texture.is_some() {
                return Some(FrameInfo {
                    rendered: false,
                    ..*info
                });
            }
        }
        if self.field.as_ref().map(|(k, _)| k) != Some(&field_key) {
            let tf = req.tf.clone();
            let f = Field::new(req.volume, req.channel, move |v| tf.normalise(v));
            self.field = Some((field_key, f));
        }
        let (_, field) = self.field.as_ref()?;
        let t = Instant::now();
        let img = cpu_raycast::render(
            field,
            &req.tables.lut,
            &req.camera,
            size[0],
            size[1],
            req.slices,
        );
        let render_ms = t.elapsed().as_secs_f32() * 1000.0;
        match &mut self.texture {
            Some(t) => t.set(img.clone(), TextureOptions::LINEAR),
            None => {
                self.texture =
                    Some(ctx.load_texture("volscope-3d", img.clone(), TextureOptions::LINEAR))
            }
        }
        self.image = Some(img);
        let info = FrameInfo {
            texture: self.texture.as_ref()?.id(),
            size,
            render_ms,
            slices: req.slices,
            rendered: true,
        };
        self.last = Some((key, info));
        Some(info)
    }
}
