//! The viewer under abuse, driven through egui_kittest on lavapipe: fifty
//! drops in a row, junk, a FIFO, a file deleted while it loads, a folder of
//! junk, a lost GPU device and a volume over a (forced) 3D texture limit.
//! Each test checks that the app did not panic, said what went wrong (log
//! and toast), and kept the last good volume (title and dimensions).
//!
//! The tests run as root, where a mode-000 file is still readable, so
//! "unreadable" is a FIFO (opening one blocks) and files whose content is
//! junk.

mod gui_common;

use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use gui_common::*;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
use volscope::gui::VolscopeApp;

const SIZE: [f32; 2] = [1280.0, 800.0];

fn write_junk(dir: &Path, name: &str, n: usize, seed: u32) -> PathBuf {
    let p = dir.join(name);
    let mut x = seed.wrapping_mul(2_654_435_761).max(1);
    let bytes: Vec<u8> = (0..n)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            x as u8
        })
        .collect();
    std::fs::write(&p, bytes).unwrap();
    p
}

/// The volume on screen is `file` with `dims`, and the title names it.
fn assert_shows(h: &Harness<'_, VolscopeApp>, file: &Path, dims: [u32; 3]) {
    let app = h.state();
    assert_eq!(app.document().path.as_deref(), Some(file));
    assert_eq!(app.document().volume.dims().to_array(), dims);
    let name = file.file_name().unwrap().to_string_lossy();
    assert!(app.title().contains(&*name), "title '{}'", app.title());
}

/// The log has an error naming `what`, and a toast or the status bar says so.
fn assert_error_shown(h: &Harness<'_, VolscopeApp>, what: &str) {
    let app = h.state();
    assert!(
        app.log()
            .entries()
            .iter()
            .any(|e| e.level == volscope::gui::log::Level::Error && e.text.contains(what)),
        "no error about '{what}' in the log: {:#?}",
        app.log()
            .entries()
            .iter()
            .map(|e| &e.text)
            .collect::<Vec<_>>()
    );
    assert!(
        h.query_all_by_label_contains("error").next().is_some(),
        "nothing on screen mentions the error"
    );
}

fn load_good(h: &mut Harness<'_, VolscopeApp>, f: &Path) {
    drop_files(h, &[f]);
    settle(h);
}

#[test]
fn fifty_files_dropped_quickly_keep_the_frames_coming_and_end_on_the_last_good_one() {
    let dir = tempfile::tempdir().unwrap();
    let mut files = Vec::new();
    for i in 0..50u32 {
        let f = match i % 5 {
            0 => write_ramp(dir.path(), 4 + i / 5, 4, 3),
            1 => write_junk(dir.path(), &format!("junk{i}.nii"), 600, i),
            2 => write_junk(dir.path(), &format!("junk{i}.dds"), 200, i),
            3 => write_junk(dir.path(), &format!("junk{i}.ktx2"), 90, i),
            _ => write_junk(dir.path(), &format!("junk{i}.xyz"), 17, i),
        };
        files.push(f);
    }
    // The last drop is a good one.
    let last = write_ramp(dir.path(), 9, 7, 5);
    files.push(last.clone());
    let mut h = harness(dir.path(), SIZE);
    h.step();
    let frames0 = h.state().frames();
    let mut slowest = Duration::ZERO;
    for f in &files {
        let t = Instant::now();
        drop_files(&mut h, &[f]);
        slowest = slowest.max(t.elapsed());
    }
    assert!(
        h.state().frames() >= frames0 + files.len() as u64,
        "a frame ran for every drop"
    );
    // lavapipe renders the 3D view on the CPU: generous, but a blocked UI
    // thread (waiting on a load) would take far longer.
    assert!(slowest < Duration::from_secs(5), "a frame took {slowest:?}");
    settle(&mut h);
    assert_shows(&h, &last, [9, 7, 5]);
    assert!(
        h.state().log().errors() >= 1,
        "the junk that was read is reported"
    );
    // A junk drop after that keeps the last good volume.
    let junk = write_junk(dir.path(), "after.nii", 1000, 99);
    drop_files(&mut h, &[&junk]);
    settle(&mut h);
    assert_shows(&h, &last, [9, 7, 5]);
    assert_error_shown(&h, "after.nii");
    assert!(
        h.state().gpu_error().is_none(),
        "{:?}",
        h.state().gpu_error()
    );
}

#[test]
fn a_fifo_and_files_of_junk_are_refused_and_the_volume_stays() {
    let dir = tempfile::tempdir().unwrap();
    let good = write_ramp(dir.path(), 8, 6, 4);
    let fifo = dir.path().join("pipe.nii");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    assert!(made.as_ref().is_ok_and(|s| s.success()), "mkfifo: {made:?}");
    let mut h = harness(dir.path(), SIZE);
    load_good(&mut h, &good);
    drop_files(&mut h, &[&fifo]);
    // settle() gives up after a few seconds: a load blocked on the FIFO fails here.
    settle(&mut h);
    assert_shows(&h, &good, [8, 6, 4]);
    assert_error_shown(&h, "named pipe");
    for (i, ext) in ["nii", "dds", "ktx2", "tif", "exr", "png", "vol", "mhd"]
        .iter()
        .enumerate()
    {
        let junk = write_junk(dir.path(), &format!("junk.{ext}"), 300 + i * 50, i as u32);
        drop_files(&mut h, &[&junk]);
        settle(&mut h);
        assert_shows(&h, &good, [8, 6, 4]);
        assert_error_shown(&h, &format!("junk.{ext}"));
    }
    // Loads still work after all that.
    let next = write_ramp(dir.path(), 5, 5, 5);
    load_good(&mut h, &next);
    assert_shows(&h, &next, [5, 5, 5]);
}

#[test]
fn a_file_deleted_while_it_loads_is_reported_or_loaded_never_a_crash() {
    let dir = tempfile::tempdir().unwrap();
    let good = write_ramp(dir.path(), 8, 8, 8);
    let big = write_ramp(dir.path(), 256, 256, 128);
    let queued = write_ramp(dir.path(), 128, 128, 96);
    let mut h = harness(dir.path(), SIZE);
    load_good(&mut h, &good);
    // The big file starts loading and is deleted at once; the second is
    // queued behind it and deleted before its load starts.
    drop_files(&mut h, &[&big]);
    drop_files(&mut h, &[&queued]);
    std::fs::remove_file(&big).unwrap();
    std::fs::remove_file(&queued).unwrap();
    settle(&mut h);
    settle(&mut h);
    // The queued file was gone before its load began: always an error.
    assert_error_shown(&h, "ramp_128x128x96_uint8.raw");
    // The big one may have been opened before it was deleted (then it
    // loads from the open file) or not (then it is an error).
    let app = h.state();
    let loaded_big = app.document().path.as_deref() == Some(big.as_path());
    if loaded_big {
        assert_shows(&h, &big, [256, 256, 128]);
    } else {
        assert_shows(&h, &good, [8, 8, 8]);
        assert_error_shown(&h, "ramp_256x256x128_uint8.raw");
    }
}

#[test]
fn a_folder_of_junk_is_refused_and_the_volume_stays() {
    let dir = tempfile::tempdir().unwrap();
    let good = write_ramp(dir.path(), 6, 6, 6);
    let junk_dir = dir.path().join("junkdir");
    std::fs::create_dir(&junk_dir).unwrap();
    for i in 0..12u32 {
        let ext = ["dcm", "tif", "png", "txt"][i as usize % 4];
        write_junk(&junk_dir, &format!("slice{i:03}.{ext}"), 500, i);
    }
    let empty = dir.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    let mut h = harness(dir.path(), SIZE);
    load_good(&mut h, &good);
    for d in [&junk_dir, &empty] {
        drop_files(&mut h, &[d]);
        settle(&mut h);
        assert_shows(&h, &good, [6, 6, 6]);
        assert_error_shown(&h, &d.display().to_string());
    }
}

#[test]
fn a_lost_gpu_device_is_recreated_and_the_3d_view_comes_back_the_same() {
    let dir = tempfile::tempdir().unwrap();
    let good = write_ramp(dir.path(), 16, 12, 8);
    let mut h = harness(dir.path(), SIZE);
    load_good(&mut h, &good);
    settle_3d(&mut h);
    let view = h.state().view().clone();
    let before = h.state().last_3d_image().expect("a 3D frame");
    h.state_mut().simulate_gpu_device_loss();
    h.step();
    settle_3d(&mut h);
    assert_eq!(h.state().gpu_recoveries(), 1);
    assert!(
        h.state().gpu_error().is_none(),
        "{:?}",
        h.state().gpu_error()
    );
    assert_error_shown(&h, "GPU device was lost");
    assert_shows(&h, &good, [16, 12, 8]);
    assert_eq!(h.state().view().camera, view.camera, "the camera is kept");
    assert_eq!(h.state().view().crosshair, view.crosshair);
    let after = h
        .state()
        .last_3d_image()
        .expect("a 3D frame after recovery");
    assert_eq!(after.size, before.size);
    let worst = before
        .pixels
        .iter()
        .zip(&after.pixels)
        .map(|(a, b)| {
            (0..4)
                .map(|c| (a[c] as i32 - b[c] as i32).abs())
                .max()
                .unwrap_or(0)
        })
        .max()
        .unwrap_or(0);
    assert!(worst <= 1, "the recreated 3D frame differs by {worst}/255");
}

#[test]
fn a_volume_over_the_3d_limit_is_drawn_from_chunks_with_a_message_and_kept_whole() {
    let dir = tempfile::tempdir().unwrap();
    let f = write_ramp(dir.path(), 40, 24, 10);
    let mut h = harness(dir.path(), SIZE);
    h.state_mut().set_gpu_max_texture_3d(Some(16));
    load_good(&mut h, &f);
    settle_3d(&mut h);
    let app = h.state();
    let note = app
        .log()
        .entries()
        .iter()
        .find(|e| e.text.contains("40x24x10 is over") && e.text.contains("limit of 16"))
        .map(|e| e.text.clone())
        .unwrap_or_else(|| panic!("no chunking message: {:#?}", app.log().entries()));
    // 40x24x10 at a limit of 16: 3 x 2 x 1 chunks of 15 texels plus the
    // apron, at full resolution.
    assert!(
        note.contains("bricked into 6 chunks") && note.contains("full resolution"),
        "{note}"
    );
    // Logged as a warning: the log panel lists it (and a toast shows it).
    assert!(app
        .log()
        .entries()
        .iter()
        .any(|e| e.level == volscope::gui::log::Level::Warning && e.text == note));
    // The original stays on the CPU for the slices, probe and checks.
    assert_shows(&h, &f, [40, 24, 10]);
    assert!(
        h.state().gpu_error().is_none(),
        "{:?}",
        h.state().gpu_error()
    );
}

/// The mean over pixels of the largest RGB difference, in levels.
fn mean_difference(got: &egui::ColorImage, want: &egui::ColorImage) -> f64 {
    assert_eq!(got.size, want.size);
    let n = got.pixels.len() as f64;
    got.pixels
        .iter()
        .zip(&want.pixels)
        .map(|(a, b)| {
            (0..3)
                .map(|c| (a[c] as i32 - b[c] as i32).abs())
                .max()
                .unwrap_or(0) as f64
        })
        .sum::<f64>()
        / n
}

/// A large volume is prepared for the GPU on a worker thread: the window
/// keeps drawing frames meanwhile, the slice views show the new volume
/// before its 3D view is ready, the 3D view says it is preparing, and then
/// it shows what the same volume prepared in the frame shows.
#[test]
fn a_large_volume_is_prepared_in_the_background_while_the_slices_work() {
    let dir = tempfile::tempdir().unwrap();
    let f = write_ramp(dir.path(), 96, 80, 64);
    let mut plain = harness(dir.path(), SIZE);
    load_good(&mut plain, &f);
    settle_3d(&mut plain);
    assert!(
        plain.state().preparing_3d().is_none(),
        "prepared in the frame"
    );
    let want = plain.state().last_3d_image().expect("a 3D frame");
    drop(plain);

    let mut h = harness(dir.path(), SIZE);
    // Every volume goes to the worker. The frame that starts it returns at
    // once, so at least that frame is drawn while it prepares.
    h.state_mut().set_background_upload_bytes(0);
    drop_files(&mut h, &[f.as_path()]);
    let mut saw_preparing = false;
    let mut frames_while_preparing = 0;
    let mut labelled = 0;
    for _ in 0..2000 {
        h.step();
        if h.state().preparing_3d().is_some() {
            saw_preparing = true;
            frames_while_preparing += 1;
            // The document, and so the slice views, already hold it.
            assert_shows(&h, &f, [96, 80, 64]);
            if h.query_by_label_contains("preparing the 3D view").is_some() {
                labelled += 1;
            }
        } else if saw_preparing && !h.state().is_refining() && !h.state().is_loading() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    eprintln!("{frames_while_preparing} frames drawn while the 3D view was preparing");
    assert!(saw_preparing, "the volume went to the worker thread");
    assert!(labelled >= 1, "the 3D view says it is preparing");
    settle_3d(&mut h);
    assert!(h.state().preparing_3d().is_none(), "the worker finished");
    assert!(
        h.state().gpu_error().is_none(),
        "{:?}",
        h.state().gpu_error()
    );
    let got = h
        .state()
        .last_3d_image()
        .expect("a 3D frame after the worker");
    let mean = mean_difference(&got, &want);
    eprintln!("mean difference to the view prepared in the frame: {mean:.3}/255");
    assert!(mean < 0.01, "the same texture, the same image: {mean}");
}

/// A volume over the GPU budget streams: the first frames show it coarse
/// while bricks load a few per frame, the status bar counts them, and the
/// view settles on the refined image, close to the one-texture view.
#[test]
fn a_volume_over_the_gpu_budget_streams_and_refines_while_the_view_is_still() {
    let dir = tempfile::tempdir().unwrap();
    // 3840 bricks of 8³ against a pool of about 1400 and 128 loads a
    // frame: several frames of refinement.
    let f = write_ramp(dir.path(), 160, 128, 96);
    // Reference: the same volume in one texture.
    let mut plain = harness(dir.path(), SIZE);
    load_good(&mut plain, &f);
    settle_3d(&mut plain);
    let want = plain.state().last_3d_image().expect("a 3D frame");
    drop(plain);

    let mut h = harness(dir.path(), SIZE);
    h.state_mut().set_gpu_budget(Some(1 << 20), Some(8));
    drop_files(&mut h, &[f.as_path()]);
    let mut states = Vec::new();
    // Until streaming completes: the preparation runs on a worker thread,
    // which on a loaded machine (the whole suite at once) can take longer
    // than a fixed count of frames allowed.
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
    while std::time::Instant::now() < deadline {
        h.step();
        if let Some(s) = h.state().stream_status() {
            states.push(s);
            if s.complete() && !h.state().is_loading() {
                break;
            }
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    settle_3d(&mut h);
    let app = h.state();
    let note = app
        .log()
        .entries()
        .iter()
        .find(|e| e.text.contains("over the GPU budget"))
        .map(|e| e.text.clone())
        .unwrap_or_else(|| panic!("no streaming message: {:#?}", app.log().entries()));
    assert!(
        note.contains("streamed at full resolution in bricks of 8^3"),
        "{note}"
    );
    let first = states.first().expect("a streamed frame");
    let last = states.last().unwrap();
    eprintln!("{} frames: first {first:?}, last {last:?}", states.len());
    assert!(
        !first.complete(),
        "the first frame is still loading: {first:?}"
    );
    assert!(last.complete(), "{last:?}");
    assert!(states.len() >= 3, "refined over several frames");
    assert!(last.resident <= last.capacity && last.pool_bytes <= 1 << 20);
    // The status bar names the bricks.
    assert!(h
        .query_by_label_contains(&format!("{} / {} bricks", last.resident, last.capacity))
        .is_some());
    let got = h.state().last_3d_image().expect("a 3D frame");
    let mean = mean_difference(&got, &want);
    eprintln!("mean difference to the one-texture view: {mean:.3}/255");
    assert!(mean < 2.0, "{mean}");
    assert_shows(&h, &f, [160, 128, 96]);
}

#[test]
fn a_lost_window_device_restarts_on_a_saved_session_with_the_same_volume_and_settings() {
    use volscope::gui::command::Command;
    use volscope::gui::AppConfig;
    use volscope::session::camera::OrbitCamera;
    use volscope::session::state::Layout;
    let dir = tempfile::tempdir().unwrap();
    let good = write_ramp(dir.path(), 16, 12, 8);
    let mut h = harness(dir.path(), SIZE);
    h.state_mut().record_restarts();
    load_good(&mut h, &good);
    // Settings a restart must keep: crosshair, layout, camera, slices.
    h.state_mut().apply(Command::SetCrosshair([3, 4, 5]));
    h.state_mut().apply(Command::SetLayout(Layout::Row));
    let mut cam = OrbitCamera::default();
    cam.yaw += 0.7;
    cam.pitch -= 0.2;
    h.state_mut().apply(Command::Camera(cam));
    let mut view = h.state().view().clone();
    view.render.slices += 17;
    h.state_mut().apply(Command::SetView(Box::new(view)));
    settle_3d(&mut h);
    let before = h.state().session();

    h.state_mut()
        .simulate_window_device_loss("the device was destroyed");
    h.step();
    h.step();
    let restarts = h.state().recorded_restarts().to_vec();
    assert_eq!(restarts.len(), 1, "one restart, not one per frame");
    let saved = volscope::session::Session::load(&restarts[0]).expect("the restart session");
    assert_eq!(saved.file.as_deref(), Some(good.as_path()));
    assert_eq!(
        saved.view, before.view,
        "the restart session holds the view"
    );
    assert!(
        h.state()
            .log()
            .entries()
            .iter()
            .any(|e| e.text.contains("restarting on the session")),
        "the log says a restart is under way"
    );

    // The restarted process: a new app on that session file.
    let mut h2 = harness_with(
        SIZE,
        AppConfig {
            start: Default::default(),
            file: Some(restarts[0].clone()),
            persist: false,
            screenshot_dir: Some(dir.path().to_path_buf()),
            autosave: None,
        },
    );
    settle(&mut h2);
    settle_3d(&mut h2);
    assert_shows(&h2, &good, [16, 12, 8]);
    let after = h2.state().view();
    assert_eq!(after.crosshair, [3, 4, 5]);
    assert_eq!(after.layout, Layout::Row);
    assert_eq!(after.camera, before.view.camera);
    assert_eq!(after.render, before.view.render);
    assert_eq!(after.tf, before.view.tf);
    let _ = std::fs::remove_file(&restarts[0]);
}
