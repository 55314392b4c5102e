//! `volscope check`: run the analysis checks on a volume for an asset
//! pipeline. Exit 0 when clean, 1 when a finding reaches `--fail-on`, 2 when
//! the file can't be read.

use super::InputArgs;
use crate::analysis::{self, CheckOptions, Expect, Report, Severity};
use anyhow::{anyhow, Result};
use clap::Args;
use std::process::ExitCode;

/// Arguments of `volscope check`.
#[derive(Args, Debug)]
pub struct CheckArgs {
    #[command(flatten)]
    input: InputArgs,
    /// Print the report as JSON (fields documented in the README).
    #[arg(long)]
    json: bool,
    /// What the volume should be: vector, attenuation, noise, lut or scalar (default: what its bake recipe records, else from its semantics).
    #[arg(long)]
    expect: Option<String>,
    /// Exit 1 when a finding is at least this severe: warn or error.
    #[arg(long, default_value = "error")]
    fail_on: String,
    /// Channels are bx2 vectors (RGB = 2c − 1), whatever the file says.
    #[arg(long)]
    bx2: bool,
    /// Storage advisor: largest acceptable error, as a fraction of the value range.
    #[arg(long, default_value_t = 1.0 / 255.0)]
    tolerance: f64,
}

/// Run `check`; the exit code carries the verdict.
pub fn run(a: CheckArgs) -> Result<ExitCode> {
    let expect = match a.expect.as_deref() {
        None => None,
        Some(s) => Some(Expect::parse(s).ok_or_else(|| {
            anyhow!("--expect {s}: expected vector, attenuation, noise, lut or scalar")
        })?),
    };
    let fail_on = match a.fail_on.as_str() {
        "warn" => Severity::Warn,
        "error" => Severity::Error,
        o => return Err(anyhow!("--fail-on {o}: expected warn or error")),
    };
    let mut v = match a.input.load() {
        Ok(v) => v,
        Err(e) => {
            eprintln!("volscope: {e:#}");
            return Ok(ExitCode::from(2));
        }
    };
    // A vector volume (as asked, or as its recipe says) stored as colour
    // is read as bx2.
    if a.bx2
        || (expect.unwrap_or_else(|| Expect::infer(&v)) == Expect::Vector
            && v.semantics == crate::volume::ChannelSemantics::ColourOpacity)
    {
        v.semantics = crate::volume::ChannelSemantics::Bx2Vector;
    }
    let report = analysis::check(
        &v,
        &CheckOptions {
            expect,
            tolerance: a.tolerance,
        },
    );
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print!("{}", render_text(&report));
    }
    Ok(if report.worst().is_some_and(|w| w >= fail_on) {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    })
}

/// The report as text, one finding a paragraph.
pub fn render_text(r: &Report) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(s, "{}", r.summary);
    for f in &r.findings {
        let tag = match f.severity {
            Severity::Error => "ERROR",
            Severity::Warn => "warn ",
            Severity::Info => "info ",
        };
        let at = f.voxel.map_or(String::new(), |v| {
            format!(" at ({},{},{})", v[0], v[1], v[2])
        });
        let _ = writeln!(s, "{tag} {:<18} {}{at}", f.id, f.message);
        let _ = writeln!(
            s,
            "      {:<18} value {:.4e}, threshold {:.4e}",
            "", f.value, f.threshold
        );
        if !f.advice.is_empty() {
            let _ = writeln!(s, "      {:<18} → {}", "", f.advice);
        }
    }
    let st = &r.storage;
    let _ = writeln!(s, "storage: tolerance {:.3e}", st.tolerance);
    for o in &st.options {
        let _ = writeln!(
            s,
            "  {} {:<14} {:>5} B/voxel  max error {:.3e}  RMS {:.3e}",
            if o.ok { "✓" } else { "✗" },
            o.format,
            o.bytes_per_voxel,
            o.max_error,
            o.rms_error
        );
    }
    if !st.advice.is_empty() {
        let _ = writeln!(s, "  → {}", st.advice);
    }
    s
}
