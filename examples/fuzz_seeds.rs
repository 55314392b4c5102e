//! Write seed inputs for the `tf_json` and `session_ron` fuzz targets with
//! volscope's own savers: every transfer-function preset (the GUI's and the
//! CLI's) as JSON, and a few sessions as RON.
//!
//!     cargo run --release --example fuzz_seeds -- fuzz/corpus

use std::path::PathBuf;
use volscope::formats::RawLayout;
use volscope::session::state::{Mapping, RenderPath, ViewId};
use volscope::session::tf_model;
use volscope::session::Session;
use volscope::volume::{Dims, SampleType};

fn main() -> anyhow::Result<()> {
    let root = PathBuf::from(std::env::args().nth(1).unwrap_or("fuzz/corpus".into()));
    let tf_dir = root.join("tf_json");
    let session_dir = root.join("session_ron");
    std::fs::create_dir_all(&tf_dir)?;
    std::fs::create_dir_all(&session_dir)?;
    for name in tf_model::PRESETS {
        let mut tf = tf_model::preset(name).expect("a GUI preset");
        tf.fit_range(-1024.0, 3071.0);
        std::fs::write(tf_dir.join(format!("gui_{name}.json")), tf.to_json())?;
    }
    for name in volscope::tf::preset_names() {
        let tf = volscope::tf::preset(name)?;
        std::fs::write(tf_dir.join(format!("cli_{name}.json")), tf.to_json())?;
    }

    let mut sessions = vec![Session::default()];
    let mut s = Session {
        version: 1,
        file: Some("/data/ct_512x512x300_int16.raw".into()),
        raw: Some(
            RawLayout {
                dims: Dims::new(512, 512, 300),
                sample_type: SampleType::I16,
                channels: 1,
                big_endian: false,
            }
            .into(),
        ),
        recent: vec!["/data/a.nrrd".into(), "/data/b.dds".into()],
        files: vec!["/data/a.nrrd".into()],
        ..Default::default()
    };
    s.view.crosshair = [256, 256, 150];
    s.view.zoom[1].points_per_texel = 4.0;
    s.view.zoom[1].centre = Some([10.5, 20.0]);
    s.view.maximised = Some(ViewId::Volume);
    s.view.mapping = Mapping::Tf;
    s.view.render.path = RenderPath::Compute;
    s.view.tf = tf_model::preset("bone").expect("bone");
    sessions.push(s.clone());
    s.raw = None;
    s.view.maximised = Some(ViewId::Slice(volscope::session::state::Axis::X));
    s.view.camera.perspective = false;
    sessions.push(s);
    for (i, s) in sessions.iter().enumerate() {
        std::fs::write(session_dir.join(format!("s{i}.volscope.ron")), s.to_ron()?)?;
    }
    Ok(())
}
