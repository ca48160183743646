//! The outputs of a campaign: `report.json` (the whole [`CampaignReport`]), `report.md` (the
//! summary table and the flagged cases), `convergence.svg` (a histogram of the convergence
//! times) and `cases/case-INDEX.toml` (a replayable file per flagged case). `ava campaign`
//! writes them after its run; the Python package writes them for a campaign merged from
//! shards ([`CampaignReport::merge`]), so that both give the same files for the same cases.

use super::output::{OutputDir, OutputError};
use crate::verification::campaign::{CampaignReport, CaseFile, Sampler};
use std::fmt::Write as _;
use std::io::ErrorKind;

/// The median, 99th percentile and maximum of `xs` (nearest rank), `None` if empty.
pub fn quantiles(xs: &[f64]) -> Option<(f64, f64, f64)> {
    if xs.is_empty() {
        return None;
    }
    let mut v = xs.to_vec();
    v.sort_by(f64::total_cmp);
    let at = |q: f64| v[((v.len() - 1) as f64 * q).round() as usize];
    Some((at(0.5), at(0.99), at(1.0)))
}

/// Writes the outputs of `report` into the staged folder `staged` (the texts name
/// `staged.target()`, where they will be once committed). `sampler` is the campaign's: the
/// case files regenerate each flagged case from it.
///
/// # Errors
/// [`OutputError`] naming the file; kind `InvalidInput` if `sampler` is not of the report's
/// family (the case files would be of another campaign), `Other` for a failure of the SVG
/// backend or of the TOML writer.
pub fn write_campaign(
    staged: &OutputDir,
    sampler: &Sampler,
    report: &CampaignReport,
) -> Result<(), OutputError> {
    let dir = staged.target();
    let family = sampler.family().describe();
    if family != report.family {
        return Err(OutputError::refused(
            dir,
            ErrorKind::InvalidInput,
            format!(
                "the report is of the family {}, the sampler of {family}: the case files would \
                 be of another campaign",
                report.family
            ),
        ));
    }
    let json = serde_json::to_string_pretty(report)
        .map_err(|e| OutputError::other(&dir.join("report.json"), e))?;
    staged.write("report.json", json.as_bytes())?;
    for record in &report.flagged {
        let name = format!("cases/case-{}.toml", record.index);
        let file = CaseFile::new(sampler, report.seed, record.index).with_budget(report.budget);
        let text = toml::to_string(&file).map_err(|e| OutputError::other(&dir.join(&name), e))?;
        staged.write(&name, text.as_bytes())?;
    }
    let caption = format!("convergence time, {} cases", report.convergence_times.len());
    let mut figure = String::new();
    histogram(&mut figure, &report.convergence_times, &caption)
        .map_err(|e| OutputError::other(&dir.join("convergence.svg"), e))?;
    staged.write("convergence.svg", figure.as_bytes())?;
    staged.write(
        "report.md",
        markdown(report, &dir.display().to_string()).as_bytes(),
    )
}

/// `report.md`: the counts, the table of obligations, the convergence quantiles and the
/// flagged cases (`dir` for the replay command).
fn markdown(r: &CampaignReport, dir: &str) -> String {
    let mut text = String::new();
    // Writing into a String cannot fail.
    let _ = write_markdown(&mut text, r, dir);
    text
}

fn write_markdown(text: &mut String, r: &CampaignReport, dir: &str) -> std::fmt::Result {
    writeln!(text, "# Campaign report\n")?;
    writeln!(
        text,
        "- family: {}\n- seed: {}\n- cases: {} (indices from {})\n- passed: {}\n- failed: {}\n- inconclusive: {} (budget {} s)\n- wall time: {:.1} s (a campaign merged from shards: the sum of theirs)\n",
        r.family, r.seed, r.cases, r.first, r.passed, r.failed, r.inconclusive, r.budget, r.elapsed
    )?;
    if let Some(f) = &r.fault {
        writeln!(
            text,
            "- wrong loop: `{f}` (a failure is the checks flagging it)\n"
        )?;
    }
    writeln!(
        text,
        "| obligation | failures | inconclusive | worst margin | worst case | about |\n|---|---|---|---|---|---|"
    )?;
    for o in &r.obligations {
        writeln!(
            text,
            "| `{}` | {} | {} | {:.3e} | {} | {} |",
            o.id,
            o.failures,
            o.inconclusive,
            o.worst_margin,
            o.worst_case,
            o.worst_detail.replace('|', "/")
        )?;
    }
    if let Some((median, p99, max)) = quantiles(&r.convergence_times) {
        writeln!(
            text,
            "\nConvergence time: median {median:.2} s, 99th percentile {p99:.2} s, max {max:.2} s (`convergence.svg`)."
        )?;
    }
    if !r.flagged.is_empty() {
        writeln!(
            text,
            "\n## Flagged cases\n\nReplay with `ava campaign --replay {dir}/cases/case-INDEX.toml`.\n"
        )?;
        if r.flagged_total > r.flagged.len() as u64 {
            writeln!(
                text,
                "{} cases were flagged; the first {} by index are listed and have files.\n",
                r.flagged_total,
                r.flagged.len()
            )?;
        }
        for c in &r.flagged {
            let what: Vec<String> = c
                .outcomes
                .iter()
                .filter(|o| !o.holds || o.inconclusive)
                .map(|o| format!("{} ({})", o.id, o.detail))
                .chain(c.setup_error.clone())
                .collect();
            writeln!(
                text,
                "- case {} ({} joints, {}): {}",
                c.index,
                c.dof,
                if c.holds { "inconclusive" } else { "FAILED" },
                what.join("; ")
            )?;
        }
    }
    Ok(())
}

/// A histogram of `xs` on a log-spaced axis (convergence times spread over decades).
fn histogram(
    svg: &mut String,
    xs: &[f64],
    caption: &str,
) -> Result<(), Box<dyn std::error::Error>> {
    use plotters::prelude::*;
    let root = SVGBackend::with_string(svg, (900, 500)).into_drawing_area();
    root.fill(&WHITE)?;
    let positive: Vec<f64> = xs.iter().copied().filter(|x| *x > 0.0).collect();
    if positive.is_empty() {
        root.titled(&format!("{caption}: no data"), ("sans-serif", 20))?;
        root.present()?;
        return Ok(());
    }
    let (lo, hi) = positive
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), x| (a.min(*x), b.max(*x)));
    let (l0, l1) = (
        lo.log10().floor(),
        (hi.log10().ceil()).max(lo.log10().floor() + 1.0),
    );
    let bins = 40;
    let width = (l1 - l0) / bins as f64;
    let mut counts = vec![0u64; bins];
    for x in &positive {
        let k = (((x.log10() - l0) / width) as usize).min(bins - 1);
        counts[k] += 1;
    }
    let top = *counts.iter().max().unwrap_or(&1) as f64;
    let mut chart = ChartBuilder::on(&root)
        .caption(caption, ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(l0..l1, 0.0..top * 1.05)?;
    chart
        .configure_mesh()
        .x_desc("log10(convergence time [s])")
        .y_desc("cases")
        .label_style(("sans-serif", 13))
        .draw()?;
    chart.draw_series(counts.iter().enumerate().map(|(k, c)| {
        let x0 = l0 + k as f64 * width;
        Rectangle::new([(x0, 0.0), (x0 + width, *c as f64)], BLUE.mix(0.6).filled())
    }))?;
    root.present()?;
    Ok(())
}
