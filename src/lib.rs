//! volscope: an inspector and debugger for baked 3D textures and scientific
//! volumes.
//!
//! How data flows:
//!
//! ```text
//! file ──formats::load──▶ volume::Volume ──▶ analysis (checks, diffs)
//!                             │
//!                             ├──▶ cli (info, convert, ...)
//!                             ├──▶ gui (slice views, probe, 3D view)
//!                             └──▶ formats::save ──▶ file
//! bake ──▶ volume::Volume (the chapter's procedural volumes)
//! ```
//!
//! - [`volume`]: the in-memory model (dims, channels, sample type, spacing,
//!   mips, semantics, stats). No GPU, no UI, no file formats.
//! - [`formats`]: one module per file format and the registry that picks one.
//! - [`analysis`]: checks, storage advice and diffs over a Volume.
//! - [`bake`]: the chapter's procedural volumes, CLI-free.
//! - [`tf`]: transfer functions, presets, 1D and pre-integration tables (CPU).
//! - [`view`]: the camera and the volume's world box, shared by
//!   [`render`] and [`reference`] so that the reference imports nothing
//!   of the renderer.
//! - [`reference`]: the ground-truth ray integrator (f64, adaptive) and
//!   image error metrics the renderer is measured with.
//! - [`render`]: wgpu renderer (raster and compute slicing, planes) and its
//!   f64 CPU reference. Never imports a UI crate.
//! - [`mesh`]: triangle meshes, built in or read from glTF and OBJ (no GPU,
//!   so the fuzz targets reach the readers).
//! - [`scene`]: a baked volume applied to geometry as the chapter's
//!   shaders apply it, with the f64 twin (texture and analytic) of each use.
//! - [`session`]: what is shown, apart from the window: the saved view
//!   state and session file, and what draws them without a window (the
//!   headless render, the slice image, the exported picture). Below both
//!   [`gui`] and [`cli`]; no egui.
//! - [`cli`]: the command-line edge; it and [`gui`] use `anyhow`.
//! - [`gui`]: the eframe viewer (`volscope` or `volscope FILE`): views,
//!   panels, and the one bridge to the renderer.
//!
//! The default feature `app` builds [`cli`], [`render`], [`reference`] and
//! the window; without it (the fuzz crate) the library is the formats, the
//! volume model, analysis, bakes, transfer functions and the GUI's
//! serialisable session model.

pub mod analysis;
pub mod bake;
#[cfg(feature = "app")]
pub mod cli;
pub mod formats;
pub mod gui;
pub mod mesh;
#[cfg(feature = "app")]
pub mod reference;
#[cfg(feature = "app")]
pub mod render;
/// Without the `app` feature only the renderer's plain settings (the
/// render modes), which sessions hold, are built.
#[cfg(not(feature = "app"))]
pub mod render {
    #[path = "mode.rs"]
    mod mode;
    pub use mode::{Light, ModeParams, RenderMode};
}
pub mod scene;
pub mod session;
pub mod tf;
pub mod view;
pub mod volume;
