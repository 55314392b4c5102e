//! The shortcut sheet (H or F1).

/// Shortcuts: keys, then what they do.
pub const SHORTCUTS: &[(&str, &str)] = &[
    ("Ctrl+O", "open a file"),
    ("drop files", "open them (several: step with [ and ])"),
    ("F5", "reload the file"),
    (
        "Ctrl+Shift+S",
        "export an image (3D or all views, PNG or EXR, any size)",
    ),
    (
        "F12, Ctrl+S",
        "export again with the last settings (first time: the dialog)",
    ),
    ("H, F1", "this sheet"),
    ("Ctrl+L", "log panel"),
    ("M (over a view)", "maximise / restore that view"),
    ("Esc", "all views again (closes a dialog first)"),
    ("L", "next layout: 2×2, 3D + 3 slices, row"),
    (
        "Slice: R G B A Y C",
        "channel: red, green, blue, alpha, luminance, colour",
    ),
    ("O", "NaN/Inf/negative overlay"),
    (
        "Shift+drop, File: Compare with…",
        "load B to compare with the volume on screen (A)",
    ),
    ("B (comparing)", "show A / B (Shift+B: blue channel)"),
    ("D (comparing)", "difference heat map |A-B|"),
    ("Slice: scroll, ↑ ↓, PgUp PgDn", "next / previous slice"),
    (
        "Slice: click, drag",
        "move the crosshair (the other views follow)",
    ),
    (
        "Slice: Shift+drag",
        "ruler (mm, or voxels for textures) and line profile",
    ),
    ("Slice: Ctrl+scroll, + −", "zoom at the pointer"),
    ("Slice: right/middle drag", "pan"),
    ("Slice: double-click, 0", "fit"),
    ("3D: drag", "orbit"),
    ("Scene preview: B, D", "baked / analytic, |A-B|"),
    (
        "Scene preview: Ctrl+drag",
        "move the volume in the view plane",
    ),
    ("3D: right/middle or Shift+drag", "pan"),
    ("3D: scroll, + −", "zoom"),
    ("3D: ← → ↑ ↓ (Shift: pan)", "orbit with keys"),
    ("3D: 1–6", "view along +X −X +Y −Y +Z −Z"),
    ("3D: R, double-click", "reset the camera"),
    ("3D: P", "perspective / orthographic"),
    (
        "TF: drag, double-click, right-click",
        "move, add, delete points",
    ),
];

/// Draw the sheet in a window; `open` is cleared when it is closed.
pub fn show(ctx: &egui::Context, open: &mut bool) {
    egui::Window::new("Keyboard shortcuts")
        .open(open)
        .collapsible(false)
        .resizable(false)
        .show(ctx, |ui| {
            egui::Grid::new("shortcuts").striped(true).show(ui, |ui| {
                for (k, what) in SHORTCUTS {
                    ui.monospace(*k);
                    ui.label(*what);
                    ui.end_row();
                }
            });
        });
}
