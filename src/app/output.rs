//! The outputs of a run: `trajectory.csv`, `summary.json` and SVG figures (plotters' SVG
//! backend; text is written as SVG `<text>` elements, so no system font is needed).
//!
//! CSV columns, in this order (joint names from the model, `i` the joint): `t`, then per joint
//! `q_<name>`, `v_<name>`, `qd_<name>`, `sigma_<name>`, `rho_<name>`, `e_sigma_<name>`,
//! `e_rho_<name>`, `tau_cmd_<name>`, `tau_<name>` (applied), then `U`. Quantities a controller
//! does not have are written `NaN`.

use crate::dynamics::TreeModel;
use crate::sim::{Sample, SimResult};
use plotters::prelude::*;
use std::fmt;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// An output file or folder could not be written.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputError {
    /// The file or folder.
    pub path: PathBuf,
    /// The kind of I/O failure (`PermissionDenied`, `NotADirectory`, ...); `Other` for a
    /// failure of the SVG backend.
    pub kind: std::io::ErrorKind,
    /// The system's or the backend's message.
    pub message: String,
}

impl OutputError {
    fn io(path: &Path, e: &std::io::Error) -> Self {
        Self {
            path: path.to_owned(),
            kind: e.kind(),
            message: e.to_string(),
        }
    }

    fn other(path: &Path, e: impl fmt::Display) -> Self {
        Self {
            path: path.to_owned(),
            kind: std::io::ErrorKind::Other,
            message: e.to_string(),
        }
    }
}

impl fmt::Display for OutputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "cannot write {}: {}", self.path.display(), self.message)
    }
}

impl std::error::Error for OutputError {}

/// Writes `bytes` to `path`.
///
/// # Errors
/// [`OutputError`] naming the file.
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    std::fs::write(path, bytes).map_err(|e| OutputError::io(path, &e))
}

/// The CSV header for a model's joint names.
pub fn csv_header(names: &[String]) -> String {
    let mut h = String::from("t");
    for group in [
        "q", "v", "qd", "sigma", "rho", "e_sigma", "e_rho", "tau_cmd", "tau",
    ] {
        for name in names {
            let _ = write!(h, ",{group}_{name}");
        }
    }
    h.push_str(",U");
    h
}

/// The samples as CSV text (header and one line per sample).
pub fn csv(samples: &[Sample], names: &[String]) -> String {
    let mut s = csv_header(names);
    s.push('\n');
    for x in samples {
        let _ = write!(s, "{}", x.t);
        for group in [
            &x.q,
            &x.v,
            &x.q_d,
            &x.sigma,
            &x.rho,
            &x.e_sigma,
            &x.e_rho,
            &x.commanded,
            &x.applied,
        ] {
            for v in group.iter() {
                let _ = write!(s, ",{v}");
            }
        }
        let _ = writeln!(s, ",{}", x.storage);
    }
    s
}

/// Writes `trajectory.csv`, `summary.json` and the figures `positions.svg`, `windows_state.svg`
/// (σ, ρ), `windows.svg` (E_σ, E_ρ), `torques.svg`, `storage.svg` (U) into `dir`.
///
/// # Errors
/// [`OutputError`] naming the file or folder that cannot be written.
pub fn write_all(
    dir: &Path,
    title: &str,
    result: &SimResult,
    model: &TreeModel,
) -> Result<(), OutputError> {
    std::fs::create_dir_all(dir).map_err(|e| OutputError::io(dir, &e))?;
    let names: Vec<String> = model.joint_names().map(str::to_owned).collect();
    write_file(
        &dir.join("trajectory.csv"),
        csv(&result.samples, &names).as_bytes(),
    )?;
    let path = dir.join("summary.json");
    let json =
        serde_json::to_string_pretty(&result.summary).map_err(|e| OutputError::other(&path, e))?;
    write_file(&path, (json + "\n").as_bytes())?;
    let s = &result.samples;
    let n = names.len();
    let per = |f: fn(&Sample) -> &Vec<f64>, label: &str| -> Lines {
        (0..n)
            .map(|j| {
                (
                    format!("{label} {}", names[j]),
                    s.iter().map(|x| (x.t, f(x)[j])).collect(),
                )
            })
            .collect()
    };
    let figures: [(&str, &str, Vec<Lines>); 5] = [
        (
            "positions.svg",
            "joint positions q (solid) and desired q_d (dashed) [rad]",
            vec![per(|x| &x.q, "q"), per(|x| &x.q_d, "q_d")],
        ),
        (
            "windows_state.svg",
            "window states sigma [rad] (solid) and rho [rad/s] (dashed)",
            vec![per(|x| &x.sigma, "sigma"), per(|x| &x.rho, "rho")],
        ),
        (
            "windows.svg",
            "windows E_sigma (solid) and E_rho (dashed)",
            vec![per(|x| &x.e_sigma, "E_sigma"), per(|x| &x.e_rho, "E_rho")],
        ),
        (
            "torques.svg",
            "applied torque (solid) and commanded (dashed) [N m]",
            vec![per(|x| &x.applied, "tau"), per(|x| &x.commanded, "tau_cmd")],
        ),
        (
            "storage.svg",
            "U = 1/2 s^T M s",
            vec![vec![(
                "U".to_owned(),
                s.iter().map(|x| (x.t, x.storage)).collect(),
            )]],
        ),
    ];
    for (file, caption, groups) in figures {
        let path = dir.join(file);
        plot(&path, &format!("{title}: {caption}"), &groups)
            .map_err(|e| OutputError::other(&path, e))?;
    }
    Ok(())
}

/// Named lines of (t, value) points.
type Lines = Vec<(String, Vec<(f64, f64)>)>;

/// At most this many points per line (the figures thin the record evenly).
const MAX_POINTS: usize = 2000;

/// Draws line groups (first group solid, second dashed, same colour per index) into an SVG.
fn plot(path: &Path, caption: &str, groups: &[Lines]) -> Result<(), Box<dyn std::error::Error>> {
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    // The time axis spans the whole run, also where a quantity is absent (NaN).
    for (x, y) in groups.iter().flatten().flat_map(|(_, pts)| pts.iter()) {
        x0 = x0.min(*x);
        x1 = x1.max(*x);
        if y.is_finite() {
            y0 = y0.min(*y);
            y1 = y1.max(*y);
        }
    }
    let root = SVGBackend::new(path, (1000, 600)).into_drawing_area();
    root.fill(&WHITE)?;
    if !(x0.is_finite() && y0.is_finite()) {
        root.titled(&format!("{caption}: no data"), ("sans-serif", 20))?;
        root.present()?;
        return Ok(());
    }
    if x1 <= x0 {
        x1 = x0 + 1.0;
    }
    let pad = ((y1 - y0) * 0.05).max(1e-9);
    let (y0, y1) = (y0 - pad, y1 + pad);
    let mut chart = ChartBuilder::on(&root)
        .caption(caption, ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc("t [s]")
        .label_style(("sans-serif", 13))
        .draw()?;
    for (g, group) in groups.iter().enumerate() {
        for (i, (label, pts)) in group.iter().enumerate() {
            let color = Palette99::pick(i).to_rgba();
            let stride = pts.len().div_ceil(MAX_POINTS).max(1);
            let thinned: Vec<(f64, f64)> = pts
                .iter()
                .step_by(stride)
                .chain(pts.last())
                .filter(|(_, y)| y.is_finite())
                .copied()
                .collect();
            if thinned.is_empty() {
                continue;
            }
            if g == 0 {
                chart
                    .draw_series(LineSeries::new(thinned, color.stroke_width(2)))?
                    .label(label.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
            } else {
                chart.draw_series(DashedLineSeries::new(thinned, 6, 4, color.stroke_width(1)))?;
            }
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 12))
        .draw()?;
    root.present()?;
    Ok(())
}
