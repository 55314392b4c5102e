//! Slice display settings: channel isolation, window/level or transfer
//! function, the NaN/Inf/negative overlay, vector arrows, filter, address
//! mode per axis and tile count.

use super::{edit_view, radio_row, PanelCtx};
use crate::gui::command::Command;
use crate::gui::document::Document;
use crate::session::orientation::Convention;
use crate::session::state::{AddressMode, ChannelView, Filter, Mapping, ViewState};
use crate::session::state_limits as limits;

/// Draw the section.
pub fn show(ui: &mut egui::Ui, p: &PanelCtx<'_>, out: &mut Vec<Command>) {
    let doc = p.doc;
    edit_view(p.view, out, |v| {
        channel_selector(ui, v, doc.volume.channels);
        mapping_controls(ui, v, doc);
        ui.checkbox(&mut v.bad_value_overlay, "NaN / Inf / negative overlay")
            .on_hover_text("NaN magenta, +Inf yellow, −Inf cyan, negative tinted blue (key O)");
        if doc.volume.grid.frame.is_anatomical() {
            ui.horizontal(|ui| {
                ui.label("Display:");
                for c in [Convention::Radiological, Convention::Neurological] {
                    ui.radio_value(&mut v.convention, c, c.label())
                        .on_hover_text(
                            "Which side of the patient the slice views put on screen left",
                        );
                }
            });
        }
        ui.checkbox(&mut v.arrows, "Vector arrows")
            .on_hover_text("Draw direction arrows for vector semantics");
        sampling_controls(ui, v);
    });
}

/// The channel buttons; those the volume lacks are disabled.
fn channel_selector(ui: &mut egui::Ui, v: &mut ViewState, channels: u8) {
    ui.horizontal_wrapped(|ui| {
        ui.label("Channel:");
        for c in ChannelView::ALL {
            let available = match c.single() {
                Some(i) => i < channels,
                None => c != ChannelView::Luminance || channels >= 3,
            };
            ui.add_enabled_ui(available, |ui| {
                ui.selectable_value(&mut v.channel, c, c.label())
                    .on_hover_text(format!(
                        "Show {} (over a slice view: R, G, B, A, Y, C)",
                        c.label()
                    ));
            });
        }
    });
}

/// Window/level or transfer function for the slices, and the window and
/// level themselves, starting from the channel's range when switched on.
fn mapping_controls(ui: &mut egui::Ui, v: &mut ViewState, doc: &Document) {
    let ch = v
        .channel
        .single()
        .unwrap_or(0)
        .min(doc.volume.channels.saturating_sub(1));
    let (lo, hi) = doc.range(ch);
    #[derive(PartialEq, Clone, Copy)]
    enum Pick {
        Stored,
        Window,
        Tf,
    }
    let was = match v.mapping {
        Mapping::Stored => Pick::Stored,
        Mapping::WindowLevel { .. } => Pick::Window,
        Mapping::Tf => Pick::Tf,
    };
    let mut pick = was;
    // Wrapped, so the three choices never widen the side panel.
    ui.horizontal_wrapped(|ui| {
        ui.radio_value(&mut pick, Pick::Stored, "As stored")
            .on_hover_text("The stored values themselves: a colour texture's own colours");
        ui.radio_value(&mut pick, Pick::Window, "Window/level")
            .on_hover_text("Map values to grey with a linear ramp (starts on the channel's range)");
        ui.radio_value(&mut pick, Pick::Tf, "Transfer function")
            .on_hover_text("Colour the slices with the transfer function");
    });
    v.mapping = match pick {
        Pick::Stored => Mapping::Stored,
        Pick::Tf => Mapping::Tf,
        Pick::Window => window_level(ui, &v.mapping, lo, hi),
    };
}

/// The window and level sliders, the CT presets and Auto window, for a
/// channel whose finite range is `lo..=hi`; returns the mapping they set.
fn window_level(ui: &mut egui::Ui, mapping: &Mapping, lo: f32, hi: f32) -> Mapping {
    let (mut window, mut level) = match *mapping {
        Mapping::WindowLevel { window, level } => (window, level),
        Mapping::Tf | Mapping::Stored => (hi - lo, (lo + hi) / 2.0),
    };
    let span = (hi - lo).abs().max(f32::EPSILON);
    // The sliders span the data's range but do not clamp: a CT
    // preset (bone, W 2800) may lie outside it and must stay.
    ui.add(
        egui::Slider::new(&mut window, span * 1e-3..=span * 2.0)
            .text("Window")
            .logarithmic(true)
            .clamping(egui::SliderClamping::Never),
    )
    .on_hover_text("Width of the grey ramp");
    ui.add(
        egui::Slider::new(&mut level, (lo - span * 0.5)..=(hi + span * 0.5))
            .text("Level")
            .clamping(egui::SliderClamping::Never),
    )
    .on_hover_text("Centre of the grey ramp");
    ui.horizontal(|ui| ct_preset(ui, &mut window, &mut level));
    if ui
        .button("Auto window")
        .on_hover_text("Fit the ramp to the channel's finite range")
        .clicked()
    {
        window = span;
        level = (lo + hi) / 2.0;
    }
    // Typed values are not clamped: keep the window a width.
    let window = if window.is_finite() && window > 0.0 {
        window
    } else {
        span
    };
    Mapping::WindowLevel { window, level }
}

/// The CT preset selector: shows the preset the window and level match,
/// and sets them to the one chosen.
fn ct_preset(ui: &mut egui::Ui, window: &mut f32, level: &mut f32) {
    let current = crate::gui::wl_presets::Preset::matching(&Mapping::WindowLevel {
        window: *window,
        level: *level,
    })
    .map_or("choose…", |p| p.name);
    egui::ComboBox::from_label("CT preset")
        .selected_text(current)
        .show_ui(ui, |ui| {
            for (i, p) in crate::gui::wl_presets::PRESETS.iter().enumerate() {
                let text = format!("{}  W {} L {}  (key {})", p.name, p.window, p.level, i + 1);
                if ui.selectable_label(current == p.name, text).clicked() {
                    *window = p.window;
                    *level = p.level;
                }
            }
        })
        .response
        .on_hover_text("Radiology's windows in Hounsfield units (keys 1–8 over a slice view)");
}

/// How texels are sampled: the filter, the address mode per axis and the
/// tile count that shows them.
fn sampling_controls(ui: &mut egui::Ui, v: &mut ViewState) {
    let linear = "Bilinear when magnified (nearest is used anyway at high zoom)";
    radio_row(
        ui,
        "Filter:",
        &mut v.filter,
        [
            (Filter::Nearest, "nearest", "Nearest texel when magnified"),
            (Filter::Linear, "linear", linear),
        ],
    );
    let names = ["Address x", "Address y", "Address z"];
    for (a, name) in names.iter().enumerate() {
        egui::ComboBox::from_label(*name)
            .selected_text(v.address[a].label())
            .show_ui(ui, |ui| {
                for m in AddressMode::ALL {
                    ui.selectable_value(&mut v.address[a], m, m.label());
                }
            })
            .response
            .on_hover_text(
                "How coordinates outside the volume wrap along this axis, seen when tiling",
            );
    }
    ui.add(egui::Slider::new(&mut v.tiles, limits::TILES).text("Tiles"))
        .on_hover_text("Repeat the slice to see the address modes and seams");
}
