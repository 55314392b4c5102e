//! The status bar: frame time, the 3D view's slice count and render time,
//! the adapter, the load in progress and the probe in one line.

use crate::gui::probe::{fmt_value, Probe};

/// What the status bar shows.
pub struct Status<'a> {
    /// Smoothed UI frame time, milliseconds.
    pub frame_ms: f32,
    /// Last 3D render time, milliseconds.
    pub render_ms: Option<f32>,
    /// Slices of the last 3D frame.
    pub slices: Option<u32>,
    /// The last 3D frame was drawn at reduced quality.
    pub reduced: bool,
    /// A streamed volume's bricks after the last 3D frame.
    pub stream: Option<crate::render::paging::StreamStatus>,
    /// Adapter name.
    pub adapter: &'a str,
    /// Renderer path.
    pub path: &'a str,
    /// Load in progress: file name, seconds, bytes.
    pub loading: Option<(String, f32, u64)>,
    /// Files read and files in all, for a DICOM folder.
    pub load_progress: Option<(usize, usize)>,
    /// The probe.
    pub probe: Option<&'a Probe>,
    /// Errors in the log.
    pub errors: usize,
}

/// Draw the bar.
pub fn show(ui: &mut egui::Ui, s: &Status<'_>) -> bool {
    let mut open_log = false;
    ui.horizontal(|ui| {
        ui.monospace(format!("{:5.1} ms", s.frame_ms))
            .on_hover_text("Time per UI frame");
        ui.separator();
        match (s.slices, s.render_ms) {
            (Some(n), Some(ms)) => {
                ui.monospace(format!(
                    "{n} slices{} · 3D {ms:.1} ms",
                    if s.reduced { " (moving)" } else { "" }
                ))
                .on_hover_text("Slices and render time of the last 3D frame");
            }
            _ => {
                ui.monospace("no 3D frame");
            }
        }
        if let Some(st) = &s.stream {
            ui.separator();
            if !st.complete() {
                ui.spinner();
            }
            let share = st.resident as f32 / st.capacity.max(1) as f32;
            ui.add(
                egui::ProgressBar::new(share)
                    .desired_width(120.0)
                    .text(format!("{} / {} bricks", st.resident, st.capacity)),
            )
            .on_hover_text(st.describe());
            if st.source.bytes > 0 {
                ui.label(format!(
                    "{} fetched",
                    crate::formats::human_bytes(st.source.bytes)
                ))
                .on_hover_text("Bytes fetched from the store for this volume");
            }
        }
        ui.separator();
        ui.label(s.adapter)
            .on_hover_text(format!("GPU adapter; 3D view by {}", s.path));
        if let Some((name, secs, bytes)) = &s.loading {
            ui.separator();
            ui.spinner();
            ui.label(format!(
                "Loading {name} ({}) … {secs:.1} s",
                crate::formats::human_bytes(*bytes)
            ));
            if let Some((done, total)) = s.load_progress {
                ui.add(
                    egui::ProgressBar::new(done as f32 / total.max(1) as f32)
                        .desired_width(120.0)
                        .text(format!("{done} / {total} files")),
                );
            }
        }
        if let Some(p) = s.probe {
            ui.separator();
            ui.monospace(format!(
                "({}, {}, {}) = {}",
                p.ijk[0],
                p.ijk[1],
                p.ijk[2],
                p.decoded
                    .iter()
                    .map(|v| fmt_value(*v))
                    .collect::<Vec<_>>()
                    .join(" ")
            ));
        }
        if s.errors > 0 {
            ui.separator();
            if ui
                .button(format!(
                    "{} error{}",
                    s.errors,
                    if s.errors == 1 { "" } else { "s" }
                ))
                .on_hover_text("Open the log")
                .clicked()
            {
                open_log = true;
            }
        }
    });
    open_log
}
