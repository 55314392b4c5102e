//! What reaches the app between frames: loaded files, transfer-function
//! tables, comparisons and screenshots from the worker threads, and the
//! session saved on its timer.

use super::*;

impl VolscopeApp {
    /// Put everything that arrived from the workers in place.
    pub(super) fn poll_workers(&mut self, out: &mut Vec<Command>) {
        if let Some(done) = self.workers.loader.poll() {
            self.finish_load(done);
        }
        if let Some(done) = self.workers.compare_worker.poll() {
            self.finish_compare(done);
        }
        if let Some(t) = self.workers.tf_worker.poll() {
            self.views.tables = t;
        }
        while let Ok((path, img)) = self.workers.shot_rx.try_recv() {
            match crate::gui::screenshot::save_png_atomic(&img, &path) {
                Ok(()) => {
                    self.chrome
                        .log
                        .push(Level::Info, format!("screenshot saved: {}", path.display()));
                    self.chrome
                        .notify(Level::Info, format!("Saved {}", path.display()));
                    self.chrome.last_screenshot = Some(path);
                }
                Err(e) => {
                    let msg = format!("screenshot failed: {e:#}");
                    self.chrome.error(msg);
                }
            }
        }
        // Reload when the file changes on disk.
        if self.workers.last_watch.elapsed() > Duration::from_secs(1) {
            self.workers.last_watch = Instant::now();
            if let (Some(p), Some(m)) = (&self.documents.doc.path, self.documents.doc.modified) {
                if self.workers.loader.busy().is_none()
                    && crate::gui::document::modified_time(p).is_some_and(|now| now != m)
                {
                    self.chrome
                        .log
                        .push(Level::Info, format!("{} changed on disk", p.display()));
                    out.push(Command::Reload);
                }
            }
        }
        if self.documents.doc.path.is_some() {
            self.lifecycle
                .ctx
                .request_repaint_after(Duration::from_secs(1));
        }
        if self.workers.loader.busy().is_some() {
            self.lifecycle
                .ctx
                .request_repaint_after(Duration::from_millis(100));
        }
    }

    /// Write the autosave when the session changed (at most once a second);
    /// a failure is reported once, not every frame.
    pub(super) fn autosave_tick(&mut self, ctx: &egui::Context) {
        if self.workers.autosave.is_none() {
            return;
        }
        let now = ctx.input(|i| i.time);
        let session = self.session();
        let Some(a) = &mut self.workers.autosave else {
            return;
        };
        match a.tick(now, &session) {
            Ok(Tick::Later(wait)) => ctx.request_repaint_after(Duration::from_secs_f64(wait)),
            Ok(_) => self.workers.autosave_failed = false,
            Err(e) if !self.workers.autosave_failed => {
                self.workers.autosave_failed = true;
                let msg = format!(
                    "cannot autosave the session to {}: {e:#}",
                    a.path().display()
                );
                self.chrome.log.push(Level::Warning, msg);
            }
            Err(_) => {}
        }
    }
}
