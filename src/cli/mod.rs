//! The command-line edge: one module per subcommand. Errors are `anyhow`
//! here and are printed once, as one line naming the file and the problem.

mod args;
mod bake;
mod convert;
mod info;
mod render;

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
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Print a volume's format, dimensions, type, spacing and statistics.
    Info(info::InfoArgs),
    /// Convert a volume to another format.
    Convert(convert::ConvertArgs),
    /// Render a volume (or one orthogonal plane) to a PNG or EXR image.
    Render(Box<render::RenderArgs>),
    /// Bake one of the chapter's procedural volumes (sphere, noise, marble...).
    Bake(bake::BakeArgs),
}

/// Run the CLI; returns the process exit code (0 ok, 1 error, 2 usage).
pub fn main() -> ExitCode {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    let cli = Cli::parse();
    let r = match cli.command {
        Some(Command::Info(a)) => info::run(a),
        Some(Command::Convert(a)) => convert::run(a),
        Some(Command::Render(a)) => render::run(*a),
        Some(Command::Bake(a)) => bake::run(a),
        None => crate::gui::run(cli.file),
    };
    match r {
        Ok(()) => ExitCode::SUCCESS,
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
