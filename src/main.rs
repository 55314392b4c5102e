//! The `volscope` binary: parse the command line and hand over.

fn main() -> std::process::ExitCode {
    volscope::cli::main()
}
