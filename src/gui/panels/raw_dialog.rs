//! The dialog a headerless raw file opens: dims, type, channels and byte
//! order, filled in from the name convention (`name_WxHxD_type.raw`), with
//! the size the layout needs checked against the file's size.

use crate::formats::raw::layout_from_name;
use crate::formats::RawLayout;
use crate::gui::command::Command;
use crate::volume::{Dims, SampleType};
use std::path::PathBuf;

/// Sample types offered.
const TYPES: [SampleType; 6] = [
    SampleType::U8,
    SampleType::I8,
    SampleType::U16,
    SampleType::I16,
    SampleType::F16,
    SampleType::F32,
];

/// The dialog's fields.
#[derive(Debug, Clone, PartialEq)]
pub struct RawDialog {
    /// The file.
    pub path: PathBuf,
    /// Size along x, y, z.
    pub dims: [u32; 3],
    /// Sample type.
    pub sample_type: SampleType,
    /// Channels.
    pub channels: u8,
    /// Big-endian.
    pub big_endian: bool,
    file_bytes: u64,
}

impl RawDialog {
    /// A dialog for `path`, filled in from its name where it follows the
    /// convention; otherwise a guess of a cube of bytes.
    pub fn new(path: PathBuf) -> Self {
        let file_bytes = std::fs::metadata(&path).map_or(0, |m| m.len());
        let l = layout_from_name(&path).unwrap_or_else(|| {
            let edge = (file_bytes as f64).cbrt().round().max(1.0) as u32;
            RawLayout {
                dims: Dims::new(edge, edge, edge),
                sample_type: SampleType::U8,
                channels: 1,
                big_endian: false,
            }
        });
        Self {
            path,
            dims: l.dims.to_array(),
            sample_type: l.sample_type,
            channels: l.channels,
            big_endian: l.big_endian,
            file_bytes,
        }
    }

    /// The layout the fields describe.
    pub fn layout(&self) -> RawLayout {
        RawLayout {
            dims: Dims::new(self.dims[0], self.dims[1], self.dims[2]),
            sample_type: self.sample_type,
            channels: self.channels,
            big_endian: self.big_endian,
        }
    }

    /// Bytes the layout needs (None on overflow).
    pub fn needed_bytes(&self) -> Option<u64> {
        self.layout()
            .dims
            .byte_count(self.channels, self.sample_type.size())
    }

    /// Draw the dialog; returns OpenRaw or CloseRawDialog when a button is pressed.
    pub fn show(&mut self, ctx: &egui::Context) -> Option<Command> {
        let mut cmd = None;
        let name = self
            .path
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
        egui::Window::new("Raw file layout")
            .collapsible(false)
            .resizable(false)
            .show(ctx, |ui| {
                ui.label(format!("{name} has no header: describe its voxels."));
                egui::Grid::new("raw-layout").num_columns(2).show(ui, |ui| {
                    for (i, axis) in ["Width", "Height", "Depth"].iter().enumerate() {
                        let l = ui.label(*axis);
                        ui.add(egui::DragValue::new(&mut self.dims[i]).range(1..=65536))
                            .labelled_by(l.id)
                            .on_hover_text("Voxels along this axis");
                        ui.end_row();
                    }
                    let l = ui.label("Type");
                    egui::ComboBox::from_id_salt("raw-type")
                        .selected_text(self.sample_type.name())
                        .show_ui(ui, |ui| {
                            for t in TYPES {
                                ui.selectable_value(&mut self.sample_type, t, t.name());
                            }
                        })
                        .response
                        .labelled_by(l.id)
                        .on_hover_text("Sample type");
                    ui.end_row();
                    let l = ui.label("Channels");
                    ui.add(egui::DragValue::new(&mut self.channels).range(1..=4))
                        .labelled_by(l.id)
                        .on_hover_text("Interleaved channels per voxel");
                    ui.end_row();
                });
                ui.checkbox(&mut self.big_endian, "Big-endian")
                    .on_hover_text("Byte order of multi-byte samples");
                let need = self.needed_bytes();
                let fits = need == Some(self.file_bytes);
                let msg = match need {
                    Some(n) => {
                        format!("layout needs {} bytes; the file has {}", n, self.file_bytes)
                    }
                    None => "these dimensions overflow".to_string(),
                };
                let colour = if fits {
                    egui::Color32::from_rgb(120, 200, 120)
                } else {
                    egui::Color32::from_rgb(230, 150, 60)
                };
                ui.colored_label(colour, msg);
                ui.horizontal(|ui| {
                    if ui
                        .add_enabled(fits, egui::Button::new("Open"))
                        .on_hover_text("Read the file with this layout")
                        .clicked()
                    {
                        cmd = Some(Command::OpenRaw(self.path.clone(), self.layout()));
                    }
                    if ui
                        .button("Cancel")
                        .on_hover_text("Keep the current volume")
                        .clicked()
                    {
                        cmd = Some(Command::CloseRawDialog);
                    }
                });
            });
        cmd
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fills_in_from_the_name() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("bonsai_4x2x3_uint16.raw");
        std::fs::write(&p, [0u8; 48]).unwrap();
        let d = RawDialog::new(p);
        assert_eq!(d.dims, [4, 2, 3]);
        assert_eq!(d.sample_type, SampleType::U16);
        assert_eq!(d.needed_bytes(), Some(48));
        let q = dir.path().join("plain.raw");
        std::fs::write(&q, [0u8; 27]).unwrap();
        assert_eq!(RawDialog::new(q).dims, [3, 3, 3]);
    }
}
