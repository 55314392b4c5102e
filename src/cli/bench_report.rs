//! What `volscope bench` writes from its rows: bench.csv, the findings a
//! reader should take from them, the markdown summary and the Pareto plot
//! of time against error.

use super::bench::Row;
use anyhow::Result;
use std::path::Path;

pub(super) fn write_csv(path: &Path, rows: &[Row]) -> Result<()> {
    let mut s = String::from(
        "case,mode,path,classify,target,slices,termination,gpu_ms,timing,rmse,max_lsb,alpha_max,nan\n",
    );
    for r in rows {
        s += &format!(
            "{},{},{},{},{},{},{},{:.4},{},{:.6e},{:.3},{:.6e},{}\n",
            r.case,
            r.mode,
            r.path,
            r.classify,
            r.target,
            r.slices,
            r.termination,
            r.gpu_ms,
            r.timing,
            r.rmse,
            r.max_lsb,
            r.alpha_max,
            r.nan
        );
    }
    std::fs::write(path, s)?;
    Ok(())
}

fn find<'a>(rows: &'a [Row], case: &str, path: &str, classify: &str, target: &str) -> Vec<&'a Row> {
    let mut v: Vec<&Row> = rows
        .iter()
        .filter(|r| {
            r.case == case
                && r.path == path
                && r.classify == classify
                && r.target == target
                && r.termination >= 1.0
                && r.mode == "composite"
        })
        .collect();
    v.sort_by_key(|r| r.slices);
    v
}

/// Headline findings, one line each.
pub fn findings(rows: &[Row]) -> Vec<String> {
    let mut out = Vec::new();
    let mut names: Vec<&str> = rows.iter().map(|r| r.case.as_str()).collect();
    names.dedup();
    for case in names {
        let post = find(rows, case, "compute", "post", "rgba32f");
        let pre = find(rows, case, "compute", "preint", "rgba32f");
        // Pre-integrated at N against the post-classified slice count with
        // the same error or worse.
        for p in &pre {
            let eq = post.iter().find(|q| q.rmse <= p.rmse);
            out.push(match eq {
                Some(q) if q.slices <= p.slices => format!(
                    "{case}: post-classified at {} slices (rmse {:.2e}) already matches pre-integrated at {} (rmse {:.2e}): pre-integration does not pay here",
                    q.slices, q.rmse, p.slices, p.rmse
                ),
                Some(q) => format!(
                    "{case}: pre-integrated at {} slices (rmse {:.2e}) ≈ post-classified at {} (rmse {:.2e})",
                    p.slices, p.rmse, q.slices, q.rmse
                ),
                None => format!(
                    "{case}: pre-integrated at {} slices (rmse {:.2e}) beats post-classified at every measured count (best {:.2e})",
                    p.slices,
                    p.rmse,
                    post.iter().map(|q| q.rmse).fold(f64::INFINITY, f64::min)
                ),
            });
        }
        let r8 = find(rows, case, "raster", "post", "rgba8");
        let r16 = find(rows, case, "raster", "post", "rgba16f");
        if let Some(bad) = r8
            .iter()
            .zip(&r16)
            .find(|(a, b)| a.max_lsb > b.max_lsb + 1.0)
        {
            out.push(format!(
                "{case}: RGBA8 raster collapses from {} slices on (max {:.1} LSB vs {:.1} for RGBA16F)",
                bad.0.slices, bad.0.max_lsb, bad.1.max_lsb
            ));
        }
        let nan: usize = rows.iter().filter(|r| r.case == case).map(|r| r.nan).sum();
        if nan > 0 {
            out.push(format!("{case}: {nan} NaN pixels in total"));
        }
    }
    out
}

pub(super) fn summary(
    rows: &[Row],
    adapter: &str,
    timing: &str,
    size: u32,
    secs: f64,
    findings: &[String],
) -> String {
    let mut s = format!(
        "# volscope bench\n\nAdapter: {adapter}. Images {size}×{size}; times are medians of the timed frames ({timing}{}). {} configurations in {secs:.0} s.\n\n",
        if timing == "wall" {
            " clock: this adapter has no timestamp queries"
        } else {
            " queries; the wall clock where a timestamp was not plausible, see the timing column of bench.csv"
        },
        rows.len()
    );
    s += "Raster rows blend straight into the named target, to show what each format holds; \
          the renderer itself composites in RGBA32F past a format's capacity \
          (src/render/promote.rs), which the raster rgba32f rows measure.\n\n";
    s += "## Findings\n\n";
    for f in findings {
        s += &format!("- {f}\n");
    }
    s += "\nMode rows (mip, minip, average, iso, shaded) are measured against the f64 reference of the same mode \
          (src/reference/modes.rs), densely sampled; projections go through a grey ramp over the case's domain, \
          and projection and iso rows leave out the pixels only one of the two images covers (rays grazing the \
          box's edges or the surface's silhouette).\n";
    s += "\n| case | mode | path | classify | target | slices | term | ms | rmse | max LSB | NaN |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
    for r in rows {
        s += &format!(
            "| {} | {} | {} | {} | {} | {} | {} | {:.2} | {:.2e} | {:.2} | {} |\n",
            r.case,
            r.mode,
            r.path,
            r.classify,
            r.target,
            r.slices,
            r.termination,
            r.gpu_ms,
            r.rmse,
            r.max_lsb,
            r.nan
        );
    }
    s
}

/// Error against time on log-log axes: one line per case and
/// classification (compute path, RGBA32F, no termination) over the slice
/// counts, every configuration as a dot, and the Pareto front of each case
/// (the configurations no other one beats in both time and error).
pub(super) fn pareto(path: &Path, rows: &[Row]) -> Result<()> {
    use plotters::prelude::*;
    let fin: Vec<&Row> = rows
        .iter()
        .filter(|r| r.gpu_ms > 0.0 && r.rmse > 0.0 && r.gpu_ms.is_finite() && r.rmse.is_finite())
        .collect();
    let (t0, t1, e0, e1) = extents(&fin);
    let err = |e: String| anyhow::anyhow!("drawing {}: {e}", path.display());
    let root = SVGBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let mut chart = ChartBuilder::on(&root)
        .caption("error vs GPU time", ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(
            (t0 * 0.8..t1 * 1.25).log_scale(),
            (e0 * 0.8..e1 * 1.25).log_scale(),
        )
        .map_err(|e| err(e.to_string()))?;
    chart
        .configure_mesh()
        .x_desc("GPU ms per frame")
        .y_desc("RMSE vs reference")
        .draw()
        .map_err(|e| err(e.to_string()))?;
    let mut names: Vec<&str> = fin.iter().map(|r| r.case.as_str()).collect();
    names.dedup();
    for (ci, case) in names.iter().enumerate() {
        let colour = Palette99::pick(ci);
        let mine: Vec<&&Row> = fin.iter().filter(|r| r.case == *case).collect();
        chart
            .draw_series(
                mine.iter()
                    .map(|r| Circle::new((r.gpu_ms, r.rmse), 2, colour.mix(0.5).filled())),
            )
            .map_err(|e| err(e.to_string()))?;
        for classify in ["post", "preint"] {
            let mut line: Vec<(f64, f64)> = mine
                .iter()
                .filter(|r| {
                    r.classify == classify
                        && r.mode == "composite"
                        && r.path == "compute"
                        && r.target == "rgba32f"
                        && r.termination >= 1.0
                })
                .map(|r| (r.gpu_ms, r.rmse))
                .collect();
            line.sort_by(|a, b| a.0.total_cmp(&b.0));
            let style = if classify == "post" {
                colour.stroke_width(1)
            } else {
                colour.stroke_width(3)
            };
            chart
                .draw_series(LineSeries::new(line, style))
                .map_err(|e| err(e.to_string()))?
                .label(format!("{case} {classify}"))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        }
        let front = pareto_front(mine.iter().map(|r| (r.gpu_ms, r.rmse)).collect());
        chart
            .draw_series(
                front
                    .iter()
                    .map(|&p| Cross::new(p, 5, colour.stroke_width(2))),
            )
            .map_err(|e| err(e.to_string()))?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| err(e.to_string()))?;
    root.present().map_err(|e| err(e.to_string()))?;
    Ok(())
}

/// The smallest and largest time and error of the rows (t0, t1, e0, e1),
/// or a decade-wide default when there are none, so the axes stay valid.
fn extents(fin: &[&Row]) -> (f64, f64, f64, f64) {
    if fin.is_empty() {
        return (0.1, 10.0, 1e-4, 1e-1);
    }
    let (mut t0, mut t1, mut e0, mut e1) = (f64::INFINITY, 0.0f64, f64::INFINITY, 0.0f64);
    for r in fin {
        t0 = t0.min(r.gpu_ms);
        t1 = t1.max(r.gpu_ms);
        e0 = e0.min(r.rmse);
        e1 = e1.max(r.rmse);
    }
    (t0, t1, e0, e1)
}

/// The Pareto front of (time, error) points: sorted by time, each point
/// that brings a new lowest error.
fn pareto_front(mut pts: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut front = Vec::new();
    let mut best = f64::INFINITY;
    for p in pts {
        if p.1 < best {
            best = p.1;
            front.push(p);
        }
    }
    front
}
