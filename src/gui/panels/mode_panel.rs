//! The 3D view's mode: composite, MIP (with depth cueing), MinIP, average,
//! iso-surface (with its value) and shaded, and the lighting of the last
//! two. Modes that do not apply to the channel shown are greyed, with the
//! reason on hover.

use super::PanelCtx;
use crate::render::{Light, RenderMode};
use crate::session::state::RenderSettings;
use crate::session::state_limits as limits;

/// What each mode does, for its tooltip.
fn about(m: RenderMode) -> &'static str {
    match m {
        RenderMode::Composite => "Emission and absorption through the transfer function",
        RenderMode::Mip => {
            "Maximum intensity along each ray, coloured by the transfer function (angiograms)"
        }
        RenderMode::Minip => "Minimum intensity along each ray (airways, sinuses)",
        RenderMode::Average => "Mean value along each ray (a simulated radiograph)",
        RenderMode::Iso => "The first surface where the value crosses the iso-value, lit",
        RenderMode::Shaded => "Composite with each sample lit by its gradient",
    }
}

/// Draw the mode controls into `r` (the view's render settings).
pub fn show(ui: &mut egui::Ui, p: &PanelCtx<'_>, r: &mut RenderSettings) {
    let channel = crate::session::headless::channel_mode(&p.doc.volume, p.view.channel);
    egui::ComboBox::from_label("Mode")
        .selected_text(r.mode.name())
        .show_ui(ui, |ui| {
            for m in RenderMode::ALL {
                let why = m.unavailable_for(channel);
                ui.add_enabled_ui(why.is_none(), |ui| {
                    ui.selectable_value(&mut r.mode, m, m.name())
                        .on_hover_text(about(m))
                        .on_disabled_hover_text(why.unwrap_or(""));
                });
            }
        })
        .response
        .on_hover_text("What each ray computes");
    if let Some(why) = r.mode.unavailable_for(channel) {
        ui.label(format!("{} does not apply here: {why}", r.mode.name()));
    }
    clip(ui, &mut r.clip);
    let m = &mut r.mode_params;
    match r.mode {
        RenderMode::Mip => {
            ui.add(
                egui::Slider::new(&mut m.depth_cue, 0.0..=limits::DEPTH_CUE_MAX).text("Depth cue"),
            )
            .on_hover_text(
                "Attenuated MIP: the maximum of value x exp(-k depth), depth from where \
                 the ray enters the box over the box diagonal (0: plain MIP)",
            );
        }
        RenderMode::Iso => {
            let ch = p.view.channel.single().unwrap_or(0);
            let (lo, hi) = p.doc.range(ch);
            let (lo, hi) = if hi > lo { (lo, hi) } else { (lo, lo + 1.0) };
            ui.add(
                egui::Slider::new(&mut m.iso, lo as f64..=hi as f64)
                    .text("Iso-value")
                    .clamping(egui::SliderClamping::Never),
            )
            .on_hover_text("The value whose surface is drawn, in the data's units (HU for CT)");
            let mut fixed = m.surface.is_some();
            ui.horizontal(|ui| {
                ui.checkbox(&mut fixed, "Surface colour").on_hover_text(
                    "One colour instead of the transfer function's at the iso-value",
                );
                if fixed {
                    let c = m.surface.get_or_insert([0.9, 0.85, 0.75]);
                    ui.color_edit_button_rgb(c);
                } else {
                    m.surface = None;
                }
            });
            lighting(ui, m);
        }
        RenderMode::Shaded => {
            let mut levoy = m.gradient_opacity.is_some();
            ui.checkbox(&mut levoy, "Gradient opacity").on_hover_text(
                "Levoy's surface enhancement: opacity scaled by the gradient magnitude, \
                 so boundaries show and homogeneous regions clear",
            );
            if levoy {
                let g = m.gradient_opacity.get_or_insert(0.05);
                ui.add(
                    egui::Slider::new(g, limits::GRADIENT_OPACITY)
                        .logarithmic(true)
                        .text("Full at |grad u|"),
                );
            } else {
                m.gradient_opacity = None;
            }
            lighting(ui, m);
        }
        _ => {}
    }
}

fn lighting(ui: &mut egui::Ui, m: &mut crate::render::ModeParams) {
    ui.horizontal(|ui| {
        let mut head = m.light == Light::Headlight;
        ui.radio_value(&mut head, true, "headlight")
            .on_hover_text("Light from the eye");
        ui.radio_value(&mut head, false, "fixed")
            .on_hover_text("Light from a fixed direction in the scene (upper left front)");
        if head {
            m.light = Light::Headlight;
        } else if m.light == Light::Headlight {
            let n = (1.0f64 + 1.0 + 1.0).sqrt();
            m.light = Light::Fixed([-1.0 / n, 1.0 / n, 1.0 / n]);
        }
    });
    ui.add(egui::Slider::new(&mut m.ambient, 0.0..=1.0).text("Ambient"));
    ui.add(egui::Slider::new(&mut m.diffuse, 0.0..=1.0).text("Diffuse"));
    ui.add(egui::Slider::new(&mut m.specular, 0.0..=1.0).text("Specular"));
    ui.add(
        egui::Slider::new(&mut m.shininess, limits::SHININESS)
            .logarithmic(true)
            .text("Shininess"),
    );
}

/// The clip box: low and high fraction of the box per axis.
fn clip(ui: &mut egui::Ui, c: &mut Option<[[f64; 3]; 2]>) {
    let mut on = c.is_some();
    ui.checkbox(&mut on, "Clip box").on_hover_text(
        "Draw only part of the box: a slab for MinIP of the airways, a crop for MIP",
    );
    if !on {
        *c = None;
        return;
    }
    let b = c.get_or_insert([[0.0; 3], [1.0; 3]]);
    for (a, name) in ["x", "y", "z"].iter().enumerate() {
        ui.horizontal(|ui| {
            ui.label(*name);
            let hi = b[1][a];
            ui.add(egui::Slider::new(&mut b[0][a], 0.0..=hi - 0.01).text("from"));
            let lo = b[0][a];
            ui.add(egui::Slider::new(&mut b[1][a], lo + 0.01..=1.0).text("to"));
        });
    }
}
