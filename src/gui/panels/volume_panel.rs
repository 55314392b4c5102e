//! The volume section: file, dims, type, channels, spacing, origin,
//! statistics, warnings and metadata; the channel-semantics selector; the
//! file list for stepping through several dropped files.

use super::PanelCtx;
use crate::formats::human_bytes;
use crate::gui::command::Command;
use crate::gui::document::Document;
use crate::gui::probe::fmt_value;
use crate::volume::sig6_triple;
use crate::volume::{ChannelSemantics, Volume};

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
    if let Some((c, n)) = doc.components() {
        component_stepper(ui, c, n, out);
    }
    egui::Grid::new("volume-info")
        .num_columns(2)
        .striped(true)
        .show(ui, |ui| {
            for (k, val, tip) in layout_rows(doc).into_iter().chain(memory_rows(doc)) {
                ui.label(k).on_hover_text(tip);
                ui.label(val).on_hover_text(tip);
                ui.end_row();
            }
        });
    ui.add_space(4.0);
    statistics_table(ui, v);
    semantics_selector(ui, v, out);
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
        file_list(ui, p, out);
    }
}

/// The stepper through a file's components (component `c` of `n` shown)
/// when it has more values per voxel than a volume shows at once.
fn component_stepper(ui: &mut egui::Ui, c: usize, n: usize, out: &mut Vec<Command>) {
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

/// A row of the info table: a key, its value and the tooltip of both.
type InfoRow = (&'static str, String, &'static str);

/// The info table's rows on what the file holds: where it came from, its
/// format, dims (full and shown, when streamed), type, channels, spacing
/// and origin.
fn layout_rows(doc: &Document) -> Vec<InfoRow> {
    let v = &doc.volume;
    let d = v.dims();
    let file = doc
        .path
        .as_ref()
        .map_or_else(|| "(built in)".to_string(), |p| p.display().to_string());
    let mut rows = vec![
        ("File", file, "Where the volume was read from"),
        ("Format", v.format.clone(), "The file format that read it"),
    ];
    let whole = format!("{} × {} × {}", d.w, d.h, d.d);
    match &v.streamed {
        Some(st) => {
            let l0 = st.level0.dims;
            rows.push((
                "Dims",
                format!("{} × {} × {} (streamed)", l0.w, l0.h, l0.d),
                "Voxels along x, y, z of full resolution: the 3D view fetches its bricks as it needs them",
            ));
            rows.push((
                "Shown whole",
                whole,
                "The coarsest level, read whole: the slices, the histogram and the probe read it",
            ));
        }
        None => rows.push(("Dims", whole, "Voxels along x, y, z")),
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
    let srgb = if v.srgb { " sRGB" } else { "" };
    let (s, o) = (v.grid.spacing, v.grid.origin);
    let unit = v.length_unit().map(|u| format!(" {u}")).unwrap_or_default();
    rows.extend([
        ("Type", format!("{ty}{norm}{srgb}"), "Sample type as stored"),
        (
            "Channels",
            v.channels.to_string(),
            "Interleaved channels per voxel",
        ),
        (
            "Spacing",
            format!("{}{unit}", sig6_triple(s, " × ")),
            "Distance between voxel centres",
        ),
        (
            "Origin",
            format!("{}{unit}", sig6_triple(o, ", ")),
            "World position of voxel (0,0,0)'s centre",
        ),
    ]);
    rows
}

/// The info table's rows on what the volume costs: mip levels, memory
/// held and mapped, and the time the load took.
fn memory_rows(doc: &Document) -> Vec<InfoRow> {
    let v = &doc.volume;
    let mut rows = vec![
        ("Mips", v.mip_levels().to_string(), "Mip levels in the file"),
        (
            "Memory",
            human_bytes(v.bytes_in_memory()),
            "Bytes held in memory",
        ),
    ];
    if v.bytes_mapped() > 0 {
        rows.push((
            "Mapped",
            human_bytes(v.bytes_mapped()),
            "Level 0 is read from the file on demand, through the page cache",
        ));
    }
    if doc.load_secs > 0.0 {
        rows.push((
            "Load time",
            format!("{:.2} s", doc.load_secs),
            "Time spent reading the file",
        ));
    }
    rows
}

/// Per-channel min, max, mean and the counts of NaN and Inf.
fn statistics_table(ui: &mut egui::Ui, v: &Volume) {
    egui::Grid::new("volume-stats")
        .num_columns(6)
        .striped(true)
        .show(ui, |ui| {
            for h in ["ch", "min", "max", "mean", "NaN", "Inf"] {
                ui.strong(h);
            }
            ui.end_row();
            for (i, st) in v.stats().iter().enumerate() {
                channel_name(ui, v, i);
                ui.monospace(fmt_value(st.min as f32));
                ui.monospace(fmt_value(st.max as f32));
                ui.monospace(fmt_value(st.mean as f32));
                ui.monospace(st.nan.to_string());
                ui.monospace(st.inf.to_string());
                ui.end_row();
            }
        });
}

/// Channel `i`'s cell in the statistics: R, G, B or A, or the file's own
/// name for it ("DAPI") in its own colour.
fn channel_name(ui: &mut egui::Ui, v: &Volume, i: usize) {
    let names = ["R", "G", "B", "A"];
    let short = names.get(i).copied().unwrap_or("?");
    match v.channel_display.get(i) {
        Some(d) if d.name.is_some() || d.colour.is_some() => {
            let text = d.name.clone().unwrap_or_else(|| short.to_string());
            ui.horizontal(|ui| {
                if let Some(rgb) = d.colour {
                    let [r, g, b] = rgb.map(|c| (c * 255.0).round() as u8);
                    let (rect, _) =
                        ui.allocate_exact_size(egui::vec2(10.0, 10.0), egui::Sense::hover());
                    ui.painter()
                        .rect_filled(rect, 2.0, egui::Color32::from_rgb(r, g, b));
                }
                ui.label(text)
                    .on_hover_text(format!("channel {short}, as the file names it"));
            });
        }
        _ => {
            ui.label(short);
        }
    }
}

/// How the channels are read; a file cannot say it holds bx2 vectors.
fn semantics_selector(ui: &mut egui::Ui, v: &Volume, out: &mut Vec<Command>) {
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
}

/// The dropped files, the one shown selected; a click opens another.
fn file_list(ui: &mut egui::Ui, p: &PanelCtx<'_>, out: &mut Vec<Command>) {
    egui::CollapsingHeader::new(format!("Files ({})", p.files.len()))
        .default_open(true)
        .show(ui, |ui| {
            for f in p.files {
                let name = f.file_name().map_or_else(
                    || f.display().to_string(),
                    |n| n.to_string_lossy().into_owned(),
                );
                let current = p.doc.path.as_ref() == Some(f);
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
