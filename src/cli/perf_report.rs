//! What `volscope perf` writes from its rows: perf.csv, perf.json (with the
//! texel probe and the peak memory per volume) and perf.md.

use super::perf::{PerfArgs, PerfRow};
use crate::render::probe::ProbeResult;
use anyhow::Result;

/// A volume's edge and the peak resident set after its upload.
pub(super) type Peak = (u32, Option<u64>);

pub(super) fn write_outputs(
    a: &PerfArgs,
    rows: &[PerfRow],
    (probes, peaks): (&[(u32, ProbeResult)], &[Peak]),
    adapter: &str,
    timing: &str,
    secs: f64,
) -> Result<()> {
    std::fs::write(a.out.join("perf.csv"), perf_csv(rows))?;
    std::fs::write(
        a.out.join("perf.json"),
        serde_json::to_string_pretty(&serde_json::json!({
            "adapter": adapter, "timing": timing, "size": a.size, "error_size": a.error_size,
            "tf": a.tf,
            "probes": probes.iter().map(|(n, p)| serde_json::json!({"dims": n, "probe": p})).collect::<Vec<_>>(),
            "peak_rss_bytes": peaks.iter().map(|(n, b)| serde_json::json!({"dims": n, "after_upload": b})).collect::<Vec<_>>(),
            "rows": rows,
        }))?,
    )?;
    let md = perf_md_header(a, rows.len(), (probes, peaks), adapter, secs) + &perf_md_table(rows);
    std::fs::write(a.out.join("perf.md"), md)?;
    Ok(())
}

/// perf.csv: one line per row, every field of [`PerfRow`].
fn perf_csv(rows: &[PerfRow]) -> String {
    let mut csv = String::from(
        "dims,path,classify,slices,termination,skip_empty,workgroup,ms,timing,samples,samples_per_s,fraction_of_texel_rate,bound,rmse,max_lsb,chunks,pool,ablation\n",
    );
    for r in rows {
        csv += &format!(
            "{},{},{},{},{},{},{},{:.4},{},{},{:.4e},{:.4},{},{:.6e},{:.3},{},{},{}\n",
            r.dims,
            r.path,
            r.classify,
            r.slices,
            r.termination,
            r.skip_empty,
            r.workgroup,
            r.ms,
            r.timing,
            r.samples,
            r.samples_per_s,
            r.fraction_of_texel_rate,
            r.bound,
            r.rmse,
            r.max_lsb,
            r.chunks,
            r.pool,
            r.ablation
        );
    }
    csv
}

/// perf.md's opening: the set-up, the texel probes and the peak memory.
fn perf_md_header(
    a: &PerfArgs,
    n_rows: usize,
    (probes, peaks): (&[(u32, ProbeResult)], &[Peak]),
    adapter: &str,
    secs: f64,
) -> String {
    let mut md = format!(
        "Adapter: {adapter}. Image {0}×{0}, turbulence volumes (R8), TF `{1}`, camera azimuth 30° elevation 20°; \
         times are medians of {2} frames (GPU timestamps where plausible, else wall clock: see the timing column of perf.csv); error at {3}×{3} against the f64 reference. {4} rows in {secs:.0} s.\n\n",
        a.size, a.tf, a.frames, a.error_size, n_rows
    );
    for (n, p) in probes {
        md += &format!(
            "- texel probe, {n}³: {:.2} G trilinear samples/s\n",
            p.samples_per_s * 1e-9
        );
    }
    for (n, b) in peaks {
        if let Some(b) = b {
            md += &format!(
                "- peak RSS (VmHWM) after baking, preparing and uploading {n}³: {:.0} MB\n",
                *b as f64 / 1e6
            );
        }
    }
    md
}

/// perf.md's table: one line per row, its volume and path annotated with
/// chunks, streaming and ablation where they apply.
fn perf_md_table(rows: &[PerfRow]) -> String {
    let mut md = String::from("\n| volume | path | classify | slices | term | skip | wg | ms | G samples/s | % of probe | bound | rmse | max LSB |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for r in rows {
        md += &format!(
            "| {}³{} | {}{} | {} | {} | {} | {} | {} | {:.2} | {:.2} | {:.1} | {} | {:.2e} | {:.1} |\n",
            r.dims,
            if r.chunks > 0 {
                format!(" ({} chunks)", r.chunks)
            } else if r.pool > 0 {
                format!(" (streamed, {} bricks)", r.pool)
            } else {
                String::new()
            },
            r.path,
            if r.ablation.is_empty() {
                String::new()
            } else {
                format!(" ({})", r.ablation)
            },
            r.classify,
            r.slices,
            r.termination,
            if r.skip_empty { "on" } else { "off" },
            r.workgroup,
            r.ms,
            r.samples_per_s * 1e-9,
            r.fraction_of_texel_rate * 100.0,
            r.bound,
            r.rmse,
            r.max_lsb
        );
    }
    md
}
