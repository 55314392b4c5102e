//! Input that belongs to no single view: dropped files and the global
//! keyboard shortcuts (see `panels/help.rs` for the sheet).

use super::app::VolscopeApp;
use super::command::Command;
use super::panels::edit_view;
use crate::session::state::{ChannelView, ViewId};
use egui::{Key, Modifiers};

/// Turn dropped files and global keys into commands.
pub fn global(app: &VolscopeApp, ctx: &egui::Context, out: &mut Vec<Command>) {
    dropped_files(ctx, out);
    if ctx.text_edit_focused() {
        return;
    }
    app_keys(app, ctx, out);
    // Channel keys act over a slice view only (R resets the 3D camera).
    let pointer = ctx.input(|i| i.pointer.hover_pos());
    let over_slice = pointer.is_some_and(|p| {
        app.views
            .view_rects
            .iter()
            .any(|(id, r)| matches!(id, ViewId::Slice(_)) && r.contains(p))
    });
    let over_3d = pointer.is_some_and(|p| {
        app.views
            .view_rects
            .iter()
            .any(|(id, r)| *id == ViewId::Volume && r.contains(p))
    });
    compare_keys(app, ctx, over_slice, over_3d, out);
    if over_slice {
        slice_keys(app, ctx, out);
    }
}

/// True when `k` with exactly `m` was pressed this frame; the press is
/// consumed, so no widget sees it too.
fn pressed(ctx: &egui::Context, m: Modifiers, k: Key) -> bool {
    ctx.input_mut(|i| i.consume_key(m, k))
}

/// Dropped files: one is opened (compared with, when Shift is held), more
/// are opened as a list to step through.
fn dropped_files(ctx: &egui::Context, out: &mut Vec<Command>) {
    let dropped: Vec<_> = ctx.input(|i| {
        i.raw
            .dropped_files
            .iter()
            .map(|f| f.path().to_path_buf())
            .collect()
    });
    // Shift held while dropping one file: compare with it instead of opening it.
    let shift = ctx.input(|i| i.modifiers.shift);
    match dropped.len() {
        0 => {}
        1 if shift => out.extend(dropped.into_iter().map(Command::Compare)),
        1 => out.extend(dropped.into_iter().map(Command::Open)),
        _ => out.push(Command::OpenMany(dropped)),
    }
}

/// The shortcuts that act wherever the pointer is: files, export, layout,
/// log, help, Esc, the file list and the bad-value overlay. Ctrl+Shift+S
/// is tested before Ctrl+S because a match with Ctrl also accepts Shift.
fn app_keys(app: &VolscopeApp, ctx: &egui::Context, out: &mut Vec<Command>) {
    let key = |m: Modifiers, k: Key| pressed(ctx, m, k);
    if key(Modifiers::COMMAND, Key::O) {
        out.push(Command::OpenDialog);
    }
    if key(Modifiers::COMMAND | Modifiers::SHIFT, Key::S) {
        out.push(Command::ExportDialog);
    }
    if key(Modifiers::COMMAND, Key::S) || key(Modifiers::NONE, Key::F12) {
        out.push(Command::ExportAgain);
    }
    if key(Modifiers::NONE, Key::L) {
        out.push(Command::NextLayout);
    }
    if key(Modifiers::COMMAND, Key::L) {
        out.push(Command::ToggleLog);
    }
    if key(Modifiers::NONE, Key::F5) {
        out.push(Command::Reload);
    }
    if key(Modifiers::NONE, Key::F1) || key(Modifiers::NONE, Key::H) {
        out.push(Command::ToggleHelp);
    }
    if key(Modifiers::NONE, Key::Escape) {
        out.push(escape(app));
    }
    if key(Modifiers::NONE, Key::OpenBracket) {
        out.push(Command::NextFile(-1));
    }
    if key(Modifiers::NONE, Key::CloseBracket) {
        out.push(Command::NextFile(1));
    }
    if key(Modifiers::NONE, Key::O) {
        edit_view(&app.view, out, |v| {
            v.bad_value_overlay = !v.bad_value_overlay
        });
    }
}

/// What Esc closes: the raw dialog, else the export dialog, else the
/// shortcut sheet, else the maximised view.
fn escape(app: &VolscopeApp) -> Command {
    if app.chrome.raw_dialog.is_some() {
        Command::CloseRawDialog
    } else if app.chrome.export_dialog.is_some() {
        Command::CloseExportDialog
    } else if app.chrome.show_help {
        Command::ToggleHelp
    } else {
        Command::Maximise(None)
    }
}

/// B and D. While comparing, B swaps A and B and D shows the difference;
/// the blue channel moves to Shift+B (over a slice view). Shift+B is tested
/// first because a plain-key match also accepts Shift. Over the scene
/// preview, B swaps the baked and analytic images and D shows their
/// difference (as the A/B comparison's keys do).
fn compare_keys(
    app: &VolscopeApp,
    ctx: &egui::Context,
    over_slice: bool,
    over_3d: bool,
    out: &mut Vec<Command>,
) {
    let key = |m: Modifiers, k: Key| pressed(ctx, m, k);
    if app.documents.compare.is_none() && app.view.scene.enabled && over_3d {
        use crate::gui::scene_preview::Show;
        if key(Modifiers::NONE, Key::B) {
            edit_view(&app.view, out, |v| {
                v.scene.show = if v.scene.show == Show::Baked {
                    Show::Analytic
                } else {
                    Show::Baked
                }
            });
        }
        if key(Modifiers::NONE, Key::D) {
            edit_view(&app.view, out, |v| v.scene.show = Show::Difference);
        }
    }
    if app.documents.compare.is_some() {
        if over_slice && key(Modifiers::SHIFT, Key::B) {
            edit_view(&app.view, out, |v| v.channel = ChannelView::B);
        }
        if key(Modifiers::NONE, Key::B) {
            out.push(Command::ToggleAB);
        }
        if key(Modifiers::NONE, Key::D) {
            out.push(Command::ToggleDifference);
        }
    }
}

/// The keys over a slice view: R, G, B, A, Y and C pick the channel, 1–8
/// the CT window/level presets.
fn slice_keys(app: &VolscopeApp, ctx: &egui::Context, out: &mut Vec<Command>) {
    let key = |m: Modifiers, k: Key| pressed(ctx, m, k);
    let keys = [
        (Key::R, ChannelView::R),
        (Key::G, ChannelView::G),
        (Key::B, ChannelView::B),
        (Key::A, ChannelView::A),
        (Key::Y, ChannelView::Luminance),
        (Key::C, ChannelView::Rgba),
    ];
    for (k, c) in keys {
        if key(Modifiers::NONE, k) {
            edit_view(&app.view, out, |v| v.channel = c);
        }
    }
    // 1–8: the CT window/level presets.
    let digits = [
        Key::Num1,
        Key::Num2,
        Key::Num3,
        Key::Num4,
        Key::Num5,
        Key::Num6,
        Key::Num7,
        Key::Num8,
    ];
    for (k, p) in digits.iter().zip(crate::gui::wl_presets::PRESETS.iter()) {
        if key(Modifiers::NONE, *k) {
            edit_view(&app.view, out, |v| v.mapping = p.mapping());
        }
    }
}
