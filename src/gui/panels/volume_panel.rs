//! The volume section: file, dims, type, channels, spacing, origin,
//! statistics, warnings and metadata; the channel-semantics selector; the
//! file list for stepping through several dropped files.

use super::PanelCtx;
use crate::formats::human_bytes;
use crate::gui::command::Command;
use crate::gui::probe::fmt_value;
use crate::volume::ChannelSemantics;

/// Human names of the semantics, for the selector.
pub fn semantics_label(s: ChannelSemantics) -> &'static str {
    match s {
        ChannelSemantics::Scalar => "scalar channels",
        ChannelSemantics::ColourOpacity => "colour + opacity",
        ChannelSemantics::Bx2Vector => "bx2 vector (2c − 1)",
        ChannelSemantics::SnormVector => "snorm vector",
    }
}

/// Draw the section.
pub fn show(ui: &mut egui::Ui, p: &PanelCtx<'_>, out: &mut Vec<Command>) {
    let doc = p.doc;
    let v = &doc.volume;
    let d = v.dims();
    if let Some((c, n)) = doc.components() {
        ui.horizontal(|ui| {
            ui.label("Component").on_hover_text(
                "The file has more than 4 values per voxel (a tensor, a gradient list); one is shown",
            );
            if ui
                .add_enabled(c > 0, egui::Button::new("<"))
                .on_hover_text("Previous component")
                .clicked()
            {
                out.push(Command::LoadComponent(c - 1));
            }
            ui.label(format!("{} of {n}", c + 1));
            if ui
                .add_enabled(c + 1 < n, egui::Button::new(">"))
                .on_hover_text("Next component")
                .clicked()
            {
                out.push(Command::LoadComponent(c + 1));
            }
        });
    }
    egui::Grid::new("volume-info")
        .num_columns(2)
        .striped(true)
        .show(ui, |ui| {
            let row = |ui: &mut egui::Ui, k: &str, val: String, tip: &str| {
                ui.label(k).on_hover_text(tip);
                ui.label(val).on_hover_text(tip);
                ui.end_row();
            };
            let file = doc
                .path
                .as_ref()
                .map_or_else(|| "(built in)".to_string(), |p| p.display().to_string());
            row(ui, "File", file, "Where the volume was read from");
            row(
                ui,
                "Format",
                v.format.clone(),
                "The file format that read it",
            );
            match &v.streamed {
                Some(st) => {
                    let l0 = st.level0.dims;
                    row(
                        ui,
                        "Dims",
                        format!("{} × {} × {} (streamed)", l0.w, l0.h, l0.d),
                        "Voxels along x, y, z of full resolution: the 3D view fetches its bricks as it needs them",
                    );
                    row(
                        ui,
                        "Shown whole",
                        format!("{} × {} × {}", d.w, d.h, d.d),
                        "The coarsest level, read whole: the slices, the histogram and the probe read it",
                    );
                }
                None => row(
                    ui,
                    "Dims",
                    format!("{} × {} × {}", d.w, d.h, d.d),
                    "Voxels along x, y, z",
                ),
            }
            let ty = match &v.compressed {
                Some(c) => format!("{} (decoded to {})", c.format.name(), v.sample_type()),
                None => v.sample_type().to_string(),
            };
            let norm = if v.sample_type().is_float() {
                ""
            } else if v.normalized {
                " normalized"
            } else {
                " integer values"
            };
            row(
                ui,
                "Type",
                format!("{ty}{norm}{}", if v.srgb { " sRGB" } else { "" }),
                "Sample type as stored",
            );
            row(
                ui,
                "Channels",
                v.channels.to_string(),
                "Interleaved channels per voxel",
            );
            let s = v.grid.spacing;
            row(
                ui,
                "Spacing",
                format!("{} × {} × {}", s[0], s[1], s[2]),
                "Distance between voxel centres",
            );
            let o = v.grid.origin;
            row(
                ui,
                "Origin",
                format!("{}, {}, {}", o[0], o[1], o[2]),
                "World position of voxel (0,0,0)'s centre",
            );
            row(
                ui,
                "Mips",
                v.mip_levels().to_string(),
                "Mip levels in the file",
            );
            row(
                ui,
                "Memory",
                human_bytes(v.bytes_in_memory()),
                "Bytes held in memory",
            );
            if v.bytes_mapped() > 0 {
                row(
                    ui,
                    "Mapped",
                    human_bytes(v.bytes_mapped()),
                    "Level 0 is read from the file on demand, through the page cache",
                );
            }
            if doc.load_secs > 0.0 {
                row(
                    ui,
                    "Load time",
                    format!("{:.2} s", doc.load_secs),
                    "Time spent reading the file",
                );
            }
        });
    ui.add_space(4.0);
    egui::Grid::new("volume-stats")
        .num_columns(6)
        .striped(true)
        .show(ui, |ui| {
            for h in ["ch", "min", "max", "mean", "NaN", "Inf"] {
                ui.strong(h);
            }
            ui.end_row();
            let names = ["R", "G", "B", "A"];
            for (i, st) in v.stats().iter().enumerate() {
                let short = names.get(i).copied().unwrap_or("?");
                // A file's own channel name ("DAPI") in its own colour.
                match v.channel_display.get(i) {
                    Some(d) if d.name.is_some() || d.colour.is_some() => {
                        let text = d.name.clone().unwrap_or_else(|| short.to_string());
                        ui.horizontal(|ui| {
                            if let Some(rgb) = d.colour {
                                let [r, g, b] = rgb.map(|c| (c * 255.0).round() as u8);
                                let (rect, _) = ui.allocate_exact_size(
                                    egui::vec2(10.0, 10.0),
                                    egui::Sense::hover(),
                                );
                                ui.painter().rect_filled(
                                    rect,
                                    2.0,
                                    egui::Color32::from_rgb(r, g, b),
                                );
                            }
                            ui.label(text)
                                .on_hover_text(format!("channel {short}, as the file names it"));
                        });
                    }
                    _ => {
                        ui.label(short);
                    }
                }
                ui.monospace(fmt_value(st.min as f32));
                ui.monospace(fmt_value(st.max as f32));
                ui.monospace(fmt_value(st.mean as f32));
                ui.monospace(st.nan.to_string());
                ui.monospace(st.inf.to_string());
                ui.end_row();
            }
        });
    let mut sem = v.semantics;
    egui::ComboBox::from_label("Channel semantics")
        .selected_text(semantics_label(sem))
        .show_ui(ui, |ui| {
            for s in [
                ChannelSemantics::Scalar,
                ChannelSemantics::ColourOpacity,
                ChannelSemantics::Bx2Vector,
                ChannelSemantics::SnormVector,
            ] {
                ui.selectable_value(&mut sem, s, semantics_label(s));
            }
        })
        .response
        .on_hover_text("How the channels are read: a file cannot say it holds bx2 light vectors");
    if sem != v.semantics {
        out.push(Command::SetSemantics(sem));
    }
    for w in &v.warnings {
        ui.colored_label(
            egui::Color32::from_rgb(230, 180, 60),
            format!("warning: {w}"),
        );
    }
    if !v.metadata.is_empty() {
        egui::CollapsingHeader::new("Metadata").show(ui, |ui| {
            for (k, val) in &v.metadata {
                ui.label(format!("{k}: {val}"));
            }
        });
    }
    if p.files.len() > 1 {
        egui::CollapsingHeader::new(format!("Files ({})", p.files.len()))
            .default_open(true)
            .show(ui, |ui| {
                for f in p.files {
                    let name = f.file_name().map_or_else(
                        || f.display().to_string(),
                        |n| n.to_string_lossy().into_owned(),
                    );
                    let current = doc.path.as_ref() == Some(f);
                    if ui
                        .selectable_label(current, name)
                        .on_hover_text(format!("{} — [ and ] step through the list", f.display()))
                        .clicked()
                        && !current
                    {
                        out.push(Command::Open(f.clone()));
                    }
                }
            });
    }
}
