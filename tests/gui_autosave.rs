//! The crash-safe autosave, end to end through the real app: a first run
//! opens a file and changes the view, and ends without eframe's own save
//! (as a crash would); a second start with no file given comes back on the
//! same file and view from the autosave. A clean exit (eframe's storage
//! written after the autosave) is not overridden by it.

mod gui_common;

use egui_kittest::Harness;
use gui_common::*;
use std::path::Path;
use volscope::gui::autosave;
use volscope::gui::command::Command;
use volscope::gui::{AppConfig, VolscopeApp};

fn harness_autosaving(dir: &Path, autosave: &Path) -> Harness<'static, VolscopeApp> {
    harness_with(
        [1100.0, 700.0],
        AppConfig {
            start: Default::default(),
            file: None,
            persist: false,
            screenshot_dir: Some(dir.to_path_buf()),
            autosave: Some(autosave.to_path_buf()),
        },
    )
}

/// Step through more than one autosave interval of egui time.
fn run_a_while(h: &mut Harness<'_, VolscopeApp>) {
    for _ in 0..(autosave::INTERVAL_SECS * 60.0 * 1.5) as usize {
        h.step();
    }
}

#[test]
fn an_unclean_exit_comes_back_from_the_autosave_on_the_next_start() {
    let dir = tempfile::tempdir().unwrap();
    let f = write_ramp(dir.path(), 10, 8, 6);
    let save = dir.path().join("state").join(autosave::FILE_NAME);
    {
        let mut h = harness_autosaving(dir.path(), &save);
        drop_files(&mut h, &[&f]);
        settle(&mut h);
        h.state_mut().apply(Command::SetCrosshair([1, 2, 3]));
        run_a_while(&mut h);
        assert_eq!(h.state().view().crosshair, [1, 2, 3]);
        // Dropped without App::save: what a crash leaves.
    }
    assert!(save.exists(), "no autosave was written");
    let text = std::fs::read_to_string(&save).unwrap();
    assert!(text.contains("ramp_10x8x6_uint8.raw"), "{text}");

    let mut h = harness_autosaving(dir.path(), &save);
    settle(&mut h);
    let app = h.state();
    assert_eq!(app.document().path.as_deref(), Some(f.as_path()));
    assert_eq!(app.document().volume.dims().to_array(), [10, 8, 6]);
    assert_eq!(app.view().crosshair, [1, 2, 3], "the view is restored");
    assert!(
        app.log()
            .entries()
            .iter()
            .any(|e| e.text.contains("restored the autosaved session")),
        "the restore is logged"
    );
}

#[test]
fn a_clean_exit_after_the_autosave_starts_from_eframes_storage_instead() {
    let dir = tempfile::tempdir().unwrap();
    let f = write_ramp(dir.path(), 6, 6, 6);
    let save = dir.path().join(autosave::FILE_NAME);
    {
        let mut h = harness_autosaving(dir.path(), &save);
        drop_files(&mut h, &[&f]);
        settle(&mut h);
        run_a_while(&mut h);
    }
    assert!(save.exists(), "no autosave was written");
    // eframe's storage, written later by a clean exit, wins.
    let storage = save.with_file_name(autosave::STORAGE_FILE_NAME);
    std::fs::write(&storage, "{}").unwrap();
    let old = std::time::SystemTime::now() - std::time::Duration::from_secs(30);
    std::fs::File::options()
        .write(true)
        .open(&save)
        .unwrap()
        .set_modified(old)
        .unwrap();
    let mut h = harness_autosaving(dir.path(), &save);
    settle(&mut h);
    assert_eq!(h.state().document().path, None, "the built-in volume");
}
