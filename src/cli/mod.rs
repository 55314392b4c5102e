//! The command-line edge: one module per subcommand. Errors are `anyhow`
//! here and are printed once, as one line naming the file and the problem.

mod args;
mod convert;
mod info;
mod render;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

pub use args::InputArgs;

/// Inspect, check and convert baked 3D textures and volumes.
#[derive(Parser, Debug)]
#[command(name = "volscope", version, about)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Print a volume's format, dimensions, type, spacing and statistics.
    Info(info::InfoArgs),
    /// Convert a volume to another format.
    Convert(convert::ConvertArgs),
    /// Render a volume (or one orthogonal plane) to a PNG or EXR image.
    Render(Box<render::RenderArgs>),
}

/// Run the CLI; returns the process exit code (0 ok, 1 error, 2 usage).
pub fn main() -> ExitCode {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    let cli = Cli::parse();
    let r = match cli.command {
        Command::Info(a) => info::run(a),
        Command::Convert(a) => convert::run(a),
        Command::Render(a) => render::run(*a),
    };
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("volscope: {e:#}");
            ExitCode::FAILURE
        }
    }
}
