//! `volscope render SESSION`: a saved session drawn as the viewer's export
//! would, through the same volume, view and renderer code path.

use super::render::RenderArgs;
use anyhow::{anyhow, bail, Context, Result};
use std::io::Write;

/// Render a session as the viewer's export would: same volume, view and
/// renderer code path ([`crate::session::headless`], [`crate::session::compose`]).
pub(super) fn run_session(a: &RenderArgs, size: [u32; 2]) -> Result<()> {
    use crate::session::compose::{self as export, ExportFormat, ExportViews};
    use crate::session::{self, Session};
    let format = ExportFormat::of_path(&a.output)
        .ok_or_else(|| anyhow!("-o {}: the image must be .png or .exr", a.output.display()))?;
    let views = match a.views.to_ascii_lowercase().as_str() {
        "3d" | "volume" => ExportViews::Volume3d,
        "all" => ExportViews::All,
        o => bail!("--views {o}: expected 3d or all"),
    };
    let spath = &a.input.file;
    let s = Session::load(spath)?;
    let vol = match &s.file {
        Some(f) => {
            let f = session::resolve_file(f, spath);
            let mut opts = a.input.load_options()?;
            opts.raw = s.raw.map(Into::into).or(opts.raw);
            crate::formats::load(&f, &opts)
                .map_err(anyhow::Error::from)
                .with_context(|| format!("session {}", spath.display()))?
        }
        None => crate::session::default_volume::default_volume(),
    };
    let mut view = s.view.clone();
    let n = vol.dims().to_array();
    view.crosshair = [0, 1, 2].map(|i| view.crosshair[i].min(n[i] - 1));
    let ctx = super::render::open_gpu(a)?;
    let mut hr = crate::session::headless::Headless::new(ctx, &vol, &view)?;
    for n in hr.notes() {
        eprintln!("volscope: {n}");
    }
    let pic = export::compose::<anyhow::Error>(&vol, &view, views, size, &mut |sz| {
        Ok(hr.render(&vol, &view, sz)?)
    })?;
    let text = export::settings_text(&pic, &s, &vol, &hr.ctx.describe(), views);
    export::write(&a.output, format, &pic, &text)?;
    let what = pic.render.as_ref().map_or_else(String::new, |r| {
        format!(
            ", {} slices, {:?}, {:?}",
            r.slices, r.settings.classify, r.settings.path
        )
    });
    let _ = writeln!(
        std::io::stdout(),
        "wrote {} ({}x{}, session {}, {} view{what})",
        a.output.display(),
        pic.width,
        pic.height,
        spath.display(),
        views.name()
    );
    Ok(())
}
