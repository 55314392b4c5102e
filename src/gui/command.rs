//! Everything the UI can ask for. Views and panels only read state and
//! return commands; the app applies them after layout, so no panel reaches
//! into another's state.

use super::compare::CompareMode;
use crate::formats::RawLayout;
use crate::session::camera::OrbitCamera;
use crate::session::compose::ExportSettings;
use crate::session::state::{Axis, Layout, SliceZoom, ViewId, ViewState};
use crate::session::tf_model::TransferFunction;
use crate::volume::ChannelSemantics;
use std::path::PathBuf;

/// A state change or action requested by the UI.
#[derive(Debug, Clone)]
pub enum Command {
    /// Open a file or folder (raw files without a layout ask for one).
    Open(PathBuf),
    /// Open several files: the first is loaded, all join the file list.
    OpenMany(Vec<PathBuf>),
    /// Open a raw file with this layout.
    OpenRaw(PathBuf, RawLayout),
    /// Show the File → Open dialog.
    OpenDialog,
    /// Reload the file on screen.
    Reload,
    /// Reload the file on screen with another of its components (files
    /// with more than 4 per voxel).
    LoadComponent(usize),
    /// Show the built-in default volume.
    LoadDefault,
    /// Step through the file list (±1).
    NextFile(i32),
    /// Close the raw layout dialog.
    CloseRawDialog,
    /// Show File → Open URL….
    OpenUrlDialog,
    /// Close it.
    CloseUrlDialog,
    /// Move the crosshair to a voxel (the slice views follow).
    SetCrosshair([u32; 3]),
    /// Move one slice view's slice by a number of slices.
    StepSlice(Axis, i32),
    /// Set a slice view's zoom and pan.
    SetZoom(Axis, SliceZoom),
    /// Maximise a view, or show all views again with None.
    Maximise(Option<ViewId>),
    /// Arrange the views this way (and show them all).
    SetLayout(Layout),
    /// Step to the next layout.
    NextLayout,
    /// Replace the whole view state (panels edit a copy).
    SetView(Box<ViewState>),
    /// Set the 3D camera.
    Camera(OrbitCamera),
    /// Set the transfer function.
    SetTf(TransferFunction),
    /// Override the channel semantics of the volume.
    SetSemantics(ChannelSemantics),
    /// Load a transfer function from JSON (None: ask with a dialog).
    LoadTf(Option<PathBuf>),
    /// Save the transfer function as JSON (None: ask with a dialog).
    SaveTf(Option<PathBuf>),
    /// Save a PNG of the whole window as it is on screen (None: next free
    /// name in the screenshot folder).
    Screenshot(Option<PathBuf>),
    /// Ask where to save a window screenshot.
    ScreenshotDialog,
    /// Open the export dialog.
    ExportDialog,
    /// Close the export dialog.
    CloseExportDialog,
    /// Render and write an image (3D view or all views, PNG or EXR).
    Export(ExportSettings),
    /// Export again with the last settings, under a fresh name (the dialog
    /// when nothing was exported yet).
    ExportAgain,
    /// Save the session (None: ask with a dialog).
    SaveSession(Option<PathBuf>),
    /// Open a session file (None: ask with a dialog).
    OpenSession(Option<PathBuf>),
    /// Show or hide the shortcut sheet.
    ToggleHelp,
    /// Show or hide the log panel.
    ToggleLog,
    /// Forget the recent files.
    ClearRecent,
    /// Load a second volume (B) to compare the one on screen (A) against.
    Compare(PathBuf),
    /// Ask for B with a dialog.
    CompareDialog,
    /// Show A, B or their difference.
    SetCompareMode(CompareMode),
    /// Swap between A and B (the `B` key while comparing).
    ToggleAB,
    /// The difference view on or off (the `D` key while comparing).
    ToggleDifference,
    /// Close the comparison.
    CloseCompare,
    /// Quit.
    Quit,
}
