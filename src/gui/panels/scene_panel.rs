//! The Scene preview section: turn it on, pick the use, the geometry (a
//! built-in shape or the last mesh dropped) and the image (baked, analytic
//! or their difference), and place the volume in the scene.

use super::{edit_view, PanelCtx};
use crate::gui::command::Command;
use crate::gui::scene_preview::Show;
use crate::mesh::Shape;
use crate::scene::Use;

/// Draw the section; `mesh` names the mesh loaded, if any.
pub fn show(ui: &mut egui::Ui, p: &PanelCtx<'_>, mesh: Option<&str>, out: &mut Vec<Command>) {
    edit_view(p.view, out, |v| {
        let s = &mut v.scene;
        ui.checkbox(&mut s.enabled, "Scene preview").on_hover_text(
            "Show the volume applied to geometry as the chapter's shaders apply it, \
             beside the analytic effect (drop a .glb/.gltf/.obj for your own mesh)",
        );
        if !s.enabled {
            return;
        }
        let auto = s.file_use;
        let before = s.usage();
        egui::ComboBox::from_label("Use")
            .selected_text(
                s.usage
                    .map_or(format!("{} (from the file)", auto.name()), |u| {
                        u.name().to_string()
                    }),
            )
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut s.usage, None, "from the file");
                for u in Use::ALL {
                    ui.selectable_value(&mut s.usage, Some(u), u.name());
                }
            });
        if s.usage() != before {
            // Each use is seen on its own receiver.
            s.set_stage(s.usage());
        }
        analytic_combo(ui, s, p.doc.volume.recipe.as_ref().map(|r| r.kind()));
        egui::ComboBox::from_label("Geometry")
            .selected_text(s.geometry.clone())
            .show_ui(ui, |ui| {
                for g in Shape::ALL {
                    ui.selectable_value(&mut s.geometry, g.name().to_string(), g.name());
                }
                if let Some(m) = mesh {
                    ui.selectable_value(&mut s.geometry, "mesh".to_string(), format!("mesh: {m}"));
                }
            });
        ui.horizontal(|ui| {
            ui.radio_value(&mut s.show, Show::Baked, "baked")
                .on_hover_text("The shader reading the volume (A)");
            ui.radio_value(&mut s.show, Show::Analytic, "analytic")
                .on_hover_text("The chapter's function evaluated exactly (B)");
            ui.radio_value(&mut s.show, Show::Difference, "|A-B|")
                .on_hover_text("The difference, red at the largest error");
        });
        let pl = &mut s.placement;
        for (name, vals, speed) in [
            ("Translate", &mut pl.translate, 0.01),
            ("Rotate °", &mut pl.rotate_deg, 1.0),
            ("Scale", &mut pl.scale, 0.01),
        ] {
            ui.horizontal(|ui| {
                ui.label(name);
                for x in vals.iter_mut() {
                    ui.add(egui::DragValue::new(x).speed(speed));
                }
            });
        }
        for x in pl.scale.iter_mut() {
            if x.abs() < 1e-3 || !x.is_finite() {
                *x = 1e-3;
            }
        }
        if s.usage() == Use::Fog {
            ui.add(
                egui::Slider::new(&mut s.fog_spacing, 0.1..=4.0)
                    .logarithmic(true)
                    .text("Fog slab spacing (voxels)"),
            )
            .on_hover_text(
                "Distance between the view-aligned slabs; the error against the \
                 reference integral falls about in proportion",
            );
        }
        if s.geometry == "wall" {
            ui.add(egui::Slider::new(&mut s.bump, 0.0..=1.0).text("Bump"))
                .on_hover_text("Slope of the wall's procedural normal map");
        }
    });
}

/// The analytic function compared with: the recipe's, or one named.
fn analytic_combo(
    ui: &mut egui::Ui,
    s: &mut crate::session::scene_state::SceneState,
    recorded: Option<&str>,
) {
    let from_file = match recorded {
        Some(kind) => format!("{kind} (the file's recipe)"),
        None => "none (no recipe in the file)".into(),
    };
    egui::ComboBox::from_label("Analytic")
        .selected_text(s.analytic.clone().unwrap_or_else(|| from_file.clone()))
        .show_ui(ui, |ui| {
            ui.selectable_value(&mut s.analytic, None, from_file);
            for n in crate::scene::named::NAMES {
                ui.selectable_value(&mut s.analytic, Some(n.to_string()), n);
            }
        })
        .response
        .on_hover_text(
            "The chapter function the baked image is measured against; files with no \
             room for a recipe (DDS, raw) need it named",
        );
}
