//! `volscope samples DIR`: write the shipped sample files (what `samples/`
//! holds) into DIR.

use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

/// Arguments of `volscope samples`.
#[derive(Args, Debug)]
pub struct SamplesArgs {
    /// Folder to write into.
    dir: PathBuf,
}

/// Run `samples`.
pub fn run(a: SamplesArgs) -> Result<()> {
    for p in crate::formats::samples::write_samples(&a.dir)? {
        let len = std::fs::metadata(&p).map(|m| m.len()).unwrap_or(0);
        println!(
            "wrote {} ({})",
            p.display(),
            crate::formats::human_bytes(len)
        );
    }
    Ok(())
}
