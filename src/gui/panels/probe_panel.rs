//! The probe readout: voxel, texture and world coordinates, raw and decoded
//! values, the decoded vector, and the trilinear value under the pointer.

use super::PanelCtx;
use crate::gui::probe::fmt_value;

/// Draw the section.
pub fn show(ui: &mut egui::Ui, p: &PanelCtx<'_>) {
    let Some(pr) = p.probe else {
        ui.weak("Hover a slice view to probe it.");
        return;
    };
    let f3 = |v: [f64; 3]| crate::volume::sig6_triple(v, ", ");
    egui::Grid::new("probe").num_columns(2).show(ui, |ui| {
        ui.label("voxel (i,j,k)")
            .on_hover_text("Nearest voxel index");
        ui.monospace(format!("{}, {}, {}", pr.ijk[0], pr.ijk[1], pr.ijk[2]));
        ui.end_row();
        ui.label("texture (s,t,r)")
            .on_hover_text("Texture coordinate, texel centres at (i + 0.5) / n");
        ui.monospace(f3(pr.str_));
        ui.end_row();
        let frame = p.doc.volume.grid.frame;
        if frame == crate::volume::Frame::None {
            ui.label("world")
                .on_hover_text("World position: the affine applied to the voxel index");
            ui.monospace(f3(pr.world));
        } else {
            let names = frame.axis_names();
            ui.label(format!("world ({})", frame.name())).on_hover_text(
                "World position in the file's frame: the affine applied to the voxel index",
            );
            let w = pr.world.map(crate::volume::sig6);
            ui.monospace(format!(
                "{} {}  {} {}  {} {}",
                names[0], w[0], names[1], w[1], names[2], w[2]
            ));
        }
        ui.end_row();
        ui.label("raw")
            .on_hover_text("Stored values of the nearest voxel");
        ui.monospace(pr.raw.join("  "));
        ui.end_row();
        ui.label("decoded")
            .on_hover_text("Values as a shader reads them (unorm/snorm applied)");
        ui.monospace(
            pr.decoded
                .iter()
                .map(|v| fmt_value(*v))
                .collect::<Vec<_>>()
                .join("  "),
        );
        ui.end_row();
        if let Some((v, len)) = pr.vector {
            ui.label("vector")
                .on_hover_text("Decoded direction and its length");
            ui.monospace(format!(
                "({}, {}, {})  |v| = {}",
                fmt_value(v[0]),
                fmt_value(v[1]),
                fmt_value(v[2]),
                fmt_value(len)
            ));
            ui.end_row();
        }
        if let Some(cp) = &pr.compare {
            let row = |ui: &mut egui::Ui, name: &str, tip: &str, v: &[f32]| {
                ui.label(name).on_hover_text(tip);
                ui.monospace(
                    v.iter()
                        .map(|x| fmt_value(*x))
                        .collect::<Vec<_>>()
                        .join("  "),
                );
                ui.end_row();
            };
            row(ui, "A", "The volume that was open, at this voxel", &cp.a);
            row(ui, "B", "The comparison volume, at this voxel", &cp.b);
            row(ui, "A-B", "A minus B per channel", &cp.diff);
        }
        ui.label("trilinear")
            .on_hover_text("Trilinear interpolation at the sub-voxel point");
        ui.monospace(
            pr.trilinear
                .iter()
                .map(|v| fmt_value(*v))
                .collect::<Vec<_>>()
                .join("  "),
        );
        ui.end_row();
    });
}
