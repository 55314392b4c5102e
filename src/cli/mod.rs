//! The command-line edge: one module per subcommand. Errors are `anyhow`
//! here and are printed once, as one line naming the file and the problem.

mod args;
mod bake;
mod bench;
mod bench_modes;
mod bench_report;
mod check;
mod convert;
mod diff;
mod gpu_limits;
mod info;
mod output;
mod perf;
mod perf_report;
mod render;
mod render_draw;
mod render_options;
mod render_reference;
mod render_session;
mod samples;
mod scene;
mod scene_fog;
mod scene_sweep;
mod stream;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

pub use args::InputArgs;

/// Inspect, check and convert baked 3D textures and volumes.
///
/// Without a subcommand, opens the viewer: on FILE, or on the built-in
/// default volume.
#[derive(Parser, Debug)]
#[command(
    name = "volscope",
    version,
    about,
    args_conflicts_with_subcommands = true
)]
pub struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    /// A volume (file or folder of slices) to open in the viewer.
    file: Option<std::path::PathBuf>,
    #[command(flatten)]
    viewer: ViewerArgs,
}

/// How the viewer shows FILE first (its defaults come from the data).
#[derive(clap::Args, Debug, Default)]
struct ViewerArgs {
    /// 3D mode: composite, mip, minip, average, iso or shaded.
    #[arg(long)]
    mode: Option<String>,
    /// Iso-value for --mode iso (data units, HU for CT).
    #[arg(long, allow_hyphen_values = true)]
    iso: Option<f64>,
    /// Transfer-function preset (grey, fire, cool-warm, bone, iso-band,
    /// ct-bone, ct-soft-tissue, ct-lung, ct-angio, ct-skin, mr-default,
    /// mr-angio).
    #[arg(long)]
    tf: Option<String>,
    /// Transfer-function range LO,HI (data units).
    #[arg(long, allow_hyphen_values = true)]
    range: Option<String>,
    /// Clip box X0,Y0,Z0,X1,Y1,Z1 (fractions of the box).
    #[arg(long)]
    clip: Option<String>,
    /// The analytic function the Scene preview compares with, for a file
    /// that records no recipe (DDS, raw): point-light, tube-light, noise,
    /// turbulence, marble or specular-lut.
    #[arg(long)]
    analytic: Option<String>,
}

impl ViewerArgs {
    fn start_view(&self) -> anyhow::Result<crate::session::start_view::StartView> {
        use anyhow::{anyhow, bail};
        let mode = match &self.mode {
            Some(m) => Some(crate::render::RenderMode::parse(m).ok_or_else(|| {
                anyhow!("--mode {m}: expected composite, mip, minip, average, iso or shaded")
            })?),
            None => None,
        };
        if let Some(t) = &self.tf {
            if crate::session::tf_model::preset(t).is_none() {
                bail!(
                    "--tf {t}: no such preset ({})",
                    crate::session::tf_model::PRESETS.join(", ")
                );
            }
        }
        let range = match &self.range {
            Some(r) => {
                let [lo, hi] = render_options::parse_pair(r, "--range")?;
                if lo >= hi {
                    bail!("--range {r}: LO must be below HI");
                }
                Some([lo, hi])
            }
            None => None,
        };
        if let Some(n) = &self.analytic {
            crate::scene::Analytic::named(n).map_err(|e| anyhow!("--analytic {e}"))?;
        }
        Ok(crate::session::start_view::StartView {
            mode,
            iso: self.iso,
            tf: self.tf.clone(),
            range,
            clip: self
                .clip
                .as_deref()
                .map(render_options::parse_clip)
                .transpose()?,
            analytic: self.analytic.clone(),
        })
    }
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Print a volume's format, dimensions, type, spacing and statistics.
    Info(info::InfoArgs),
    /// Convert a volume to another format.
    Convert(convert::ConvertArgs),
    /// Check a baked volume for common mistakes and advise on storage.
    Check(check::CheckArgs),
    /// Compare two volumes voxel by voxel.
    Diff(diff::DiffArgs),
    /// Write the shipped sample volumes into a folder.
    Samples(samples::SamplesArgs),
    /// Bake one of the chapter's procedural volumes (sphere, noise, marble...).
    Bake(bake::BakeArgs),
    /// Render a volume (or one orthogonal plane) to a PNG or EXR image.
    Render(Box<render::RenderArgs>),
    /// Measure speed against accuracy (vs the reference integrator) over
    /// slice counts, classification, targets, paths and early termination.
    Bench(bench::BenchArgs),
    /// Speed at the sizes users render: ms per frame, samples per second
    /// and the fraction of the device's trilinear texel rate.
    Perf(perf::PerfArgs),
    /// A baked volume applied to geometry as the chapter's shaders apply
    /// it, beside the analytic effect, with the error on the lit surface.
    Scene(Box<scene::SceneArgs>),
}

/// Run the CLI; returns the process exit code (0 ok, 1 error, 2 usage).
pub fn main() -> ExitCode {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    let cli = Cli::parse();
    let r = match cli.command {
        Some(Command::Info(a)) => info::run(a).map(|()| ExitCode::SUCCESS),
        Some(Command::Convert(a)) => convert::run(a).map(|()| ExitCode::SUCCESS),
        Some(Command::Check(a)) => check::run(a),
        Some(Command::Diff(a)) => diff::run(a).map(|()| ExitCode::SUCCESS),
        Some(Command::Samples(a)) => samples::run(a).map(|()| ExitCode::SUCCESS),
        Some(Command::Bake(a)) => bake::run(a).map(|()| ExitCode::SUCCESS),
        Some(Command::Render(a)) => render::run(*a).map(|()| ExitCode::SUCCESS),
        Some(Command::Bench(a)) => bench::run(a).map(|()| ExitCode::SUCCESS),
        Some(Command::Perf(a)) => perf::run(a).map(|()| ExitCode::SUCCESS),
        Some(Command::Scene(a)) => scene::run(*a).map(|()| ExitCode::SUCCESS),
        None => cli
            .viewer
            .start_view()
            .and_then(|s| crate::gui::run(cli.file, s))
            .map(|()| ExitCode::SUCCESS),
    };
    match r {
        Ok(code) => code,
        Err(e) => {
            eprintln!("volscope: {e:#}");
            ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_subcommand_opens_the_viewer_on_an_optional_file() {
        let c = Cli::try_parse_from(["volscope"]).unwrap();
        assert!(c.command.is_none() && c.file.is_none());
        let c = Cli::try_parse_from(["volscope", "v.nrrd"]).unwrap();
        assert!(c.command.is_none());
        assert_eq!(c.file.as_deref(), Some(std::path::Path::new("v.nrrd")));
        let c = Cli::try_parse_from(["volscope", "info", "v.nrrd"]).unwrap();
        assert!(matches!(c.command, Some(Command::Info(_))));
    }
}
