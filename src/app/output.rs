//! The outputs of a run: `trajectory.csv`, `summary.json` and SVG figures (plotters' SVG
//! backend; text is written as SVG `<text>` elements, so no system font is needed), and the
//! output contract every command that writes a folder follows ([`OutputDir`]).
//!
//! CSV columns, in this order (joint names from the model, `i` the joint): `t`, then per joint
//! `q_<name>`, `v_<name>`, `qd_<name>`, `sigma_<name>`, `rho_<name>`, `e_sigma_<name>`,
//! `e_rho_<name>`, `tau_cmd_<name>`, `tau_<name>` (applied), then `U`. Quantities a controller
//! does not have are written `NaN`. The file is written by the `csv` crate (RFC 4180 quoting:
//! a joint name with a comma, a quote or a line break is quoted, so header and rows align).
//!
//! # The output contract
//!
//! - The folder is checked, and a staging folder beside it created, before any work starts
//!   ([`OutputDir::prepare`]): a `--out` that is a file, a symbolic link or unwritable fails at
//!   once, not after the run.
//! - Everything is written into the staging folder, each file created new
//!   (`O_CREAT | O_EXCL`, which never follows a symbolic link), the CSV streamed as the run
//!   goes; [`OutputDir::commit`] then renames the staging folder into place.
//! - An existing folder is replaced as a whole, never merged into: if it holds an earlier
//!   run's outputs (its marker file [`MARKER`]) or is empty, silently; if it holds anything
//!   else, only with `force` (`--force`), else [`OutputError`] with kind `AlreadyExists`
//!   says so. [`Replaced`] says which happened.
//! - A run that fails drops its staging folder: the previous results stay as they were.

pub use super::background_sink::BackgroundSink;
use crate::dynamics::TreeModel;
use crate::sim::{Sample, SampleSink, SimResult};
use plotters::prelude::*;
use std::fmt;
use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write as _};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// An output file or folder could not be written.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputError {
    /// The file or folder.
    pub path: PathBuf,
    /// The kind of I/O failure (`PermissionDenied`, `NotADirectory`, `AlreadyExists` for a
    /// folder the contract refuses to replace, `InvalidInput` for a symbolic link or a path
    /// that names no folder, ...); `Other` for a failure of the SVG backend.
    pub kind: std::io::ErrorKind,
    /// The system's or the backend's message, or what the contract refuses.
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

    pub(crate) fn other(path: &Path, e: impl fmt::Display) -> Self {
        Self {
            path: path.to_owned(),
            kind: std::io::ErrorKind::Other,
            message: e.to_string(),
        }
    }

    pub(crate) fn refused(
        path: &Path,
        kind: std::io::ErrorKind,
        message: impl Into<String>,
    ) -> Self {
        Self {
            path: path.to_owned(),
            kind,
            message: message.into(),
        }
    }
}

impl fmt::Display for OutputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "cannot write {}: {}", self.path.display(), self.message)
    }
}

impl std::error::Error for OutputError {}

/// The file that marks a folder as an ava run's outputs: a folder holding it is replaced as a
/// whole by the next run into it.
pub const MARKER: &str = ".ava-output";

/// A unique suffix for temporary names: the process and a counter.
fn unique() -> String {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    format!(
        "{}-{}",
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    )
}

/// Creates `path` new (never through a symbolic link, never over an existing file).
fn create_new(path: &Path) -> Result<File, OutputError> {
    OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(path)
        .map_err(|e| OutputError::io(path, &e))
}

/// Writes `bytes` to `path` through a temporary file beside it, renamed into place: a reader
/// sees the old file or the new one, never half of one; a symbolic link at `path` is replaced,
/// not followed.
///
/// # Errors
/// [`OutputError`] naming the file.
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    let name = path
        .file_name()
        .ok_or_else(|| {
            OutputError::refused(path, std::io::ErrorKind::InvalidInput, "not a file name")
        })?
        .to_string_lossy()
        .into_owned();
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_owned(),
        _ => PathBuf::from("."),
    };
    let tmp = dir.join(format!(".{name}.ava-tmp-{}", unique()));
    let result = create_new(&tmp).and_then(|mut f| {
        f.write_all(bytes)
            .and_then(|()| f.flush())
            .map_err(|e| OutputError::io(&tmp, &e))
    });
    let result =
        result.and_then(|()| std::fs::rename(&tmp, path).map_err(|e| OutputError::io(path, &e)));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// What [`OutputDir::commit`] did with the folder that was there.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Replaced {
    /// There was none: the folder is new.
    Created,
    /// An empty folder, or one holding an earlier run's outputs ([`MARKER`]), replaced as a
    /// whole.
    EarlierRun,
    /// A folder holding other files, replaced as a whole because `force` was given.
    Forced,
}

/// What is at the output path.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Existing {
    Nothing,
    Ours,
    Foreign,
}

fn classify(target: &Path) -> Result<Existing, OutputError> {
    match std::fs::symlink_metadata(target) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(Existing::Nothing),
        Err(e) => Err(OutputError::io(target, &e)),
        Ok(m) if m.file_type().is_symlink() => Err(OutputError::refused(
            target,
            std::io::ErrorKind::InvalidInput,
            "it is a symbolic link, and outputs are never written through one: give the \
             folder itself",
        )),
        Ok(m) if !m.is_dir() => Err(OutputError::refused(
            target,
            std::io::ErrorKind::NotADirectory,
            "it exists and is not a folder",
        )),
        Ok(_) => {
            let marker = std::fs::symlink_metadata(target.join(MARKER));
            if marker.is_ok_and(|m| m.is_file()) {
                return Ok(Existing::Ours);
            }
            let mut entries = std::fs::read_dir(target).map_err(|e| OutputError::io(target, &e))?;
            Ok(if entries.next().is_none() {
                Existing::Ours
            } else {
                Existing::Foreign
            })
        }
    }
}

/// An output folder under the contract of this module: checked and staged by
/// [`OutputDir::prepare`], written through [`OutputDir::create`], put in place by
/// [`OutputDir::commit`]; dropped uncommitted, it removes its staging folder and leaves the
/// target as it was.
#[derive(Debug)]
pub struct OutputDir {
    target: PathBuf,
    staging: PathBuf,
    command: String,
    force: bool,
    existing: Existing,
    committed: bool,
}

impl OutputDir {
    /// Checks `target` and creates its staging folder (`.<name>.ava-tmp-*` beside it, its
    /// parents created if missing), before any work: `target` must not be a symbolic link
    /// or a file, and if it is a folder holding files that no ava run wrote, `force` must be
    /// given. `command` is written into the marker.
    ///
    /// # Errors
    /// [`OutputError`] naming the folder: kind `InvalidInput` (a symbolic link, or a path such
    /// as `..` that names no folder), `NotADirectory`, `AlreadyExists` (a foreign folder
    /// without `force`), or the system's error creating the staging folder.
    pub fn prepare(target: &Path, command: &str, force: bool) -> Result<Self, OutputError> {
        let name = match target.components().next_back() {
            Some(std::path::Component::Normal(n)) => n.to_string_lossy().into_owned(),
            _ => {
                return Err(OutputError::refused(
                    target,
                    std::io::ErrorKind::InvalidInput,
                    "the path names no folder (it ends in `..`, `.` or a root)",
                ));
            }
        };
        let existing = classify(target)?;
        if existing == Existing::Foreign && !force {
            return Err(OutputError::refused(
                target,
                std::io::ErrorKind::AlreadyExists,
                format!(
                    "the folder exists and holds files that no ava run wrote (it has no \
                     `{MARKER}`); it would be replaced as a whole: choose a new or empty \
                     folder, or pass --force to replace it"
                ),
            ));
        }
        let parent = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_owned(),
            _ => PathBuf::from("."),
        };
        std::fs::create_dir_all(&parent).map_err(|e| OutputError::io(&parent, &e))?;
        let staging = parent.join(format!(".{name}.ava-tmp-{}", unique()));
        std::fs::create_dir(&staging).map_err(|e| OutputError::io(&staging, &e))?;
        Ok(Self {
            target: target.to_owned(),
            staging,
            command: command.to_owned(),
            force,
            existing,
            committed: false,
        })
    }

    /// The folder the outputs go to once committed.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// The staging folder the outputs are written into.
    pub fn path(&self) -> &Path {
        &self.staging
    }

    /// Creates the file `name` (a path relative to the folder, its parents inside the folder
    /// created) in the staging folder, new.
    ///
    /// # Errors
    /// [`OutputError`] naming the file.
    pub fn create(&self, name: &str) -> Result<File, OutputError> {
        let path = self.staging.join(name);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).map_err(|e| OutputError::io(parent, &e))?;
        }
        create_new(&path)
    }

    /// Writes the file `name` whole (see [`OutputDir::create`]).
    ///
    /// # Errors
    /// [`OutputError`] naming the file.
    pub fn write(&self, name: &str, bytes: &[u8]) -> Result<(), OutputError> {
        let path = self.staging.join(name);
        let mut f = self.create(name)?;
        f.write_all(bytes)
            .and_then(|()| f.flush())
            .map_err(|e| OutputError::io(&path, &e))
    }

    /// Puts the staging folder in place of the target, replacing what was there as a whole
    /// (checked again: it must still be absent, empty, an earlier run's, or `force` given).
    ///
    /// # Errors
    /// [`OutputError`] naming the folder; the target is then as it was.
    pub fn commit(mut self) -> Result<Replaced, OutputError> {
        self.write(
            MARKER,
            format!(
                "written by ava {} {}\n",
                self.command,
                env!("CARGO_PKG_VERSION")
            )
            .as_bytes(),
        )?;
        let now = classify(&self.target)?;
        if now == Existing::Foreign && !self.force {
            return Err(OutputError::refused(
                &self.target,
                std::io::ErrorKind::AlreadyExists,
                "another process filled the folder during the run; nothing was replaced",
            ));
        }
        let replaced = match (now, self.existing) {
            (Existing::Nothing, _) => {
                std::fs::rename(&self.staging, &self.target)
                    .map_err(|e| OutputError::io(&self.target, &e))?;
                Replaced::Created
            }
            (Existing::Foreign, _) | (_, Existing::Foreign) if self.force => {
                self.swap()?;
                Replaced::Forced
            }
            _ => {
                self.swap()?;
                Replaced::EarlierRun
            }
        };
        self.committed = true;
        Ok(replaced)
    }

    /// Moves the target aside, the staging folder in, and removes the old one.
    fn swap(&self) -> Result<(), OutputError> {
        let old = self.staging.with_extension("old");
        std::fs::rename(&self.target, &old).map_err(|e| OutputError::io(&self.target, &e))?;
        if let Err(e) = std::fs::rename(&self.staging, &self.target) {
            let _ = std::fs::rename(&old, &self.target);
            return Err(OutputError::io(&self.target, &e));
        }
        // `remove_dir_all` does not follow symbolic links inside the old folder.
        std::fs::remove_dir_all(&old).map_err(|e| OutputError::io(&old, &e))
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.staging);
        }
    }
}

/// The CSV header fields for a model's joint names.
pub fn csv_header_fields(names: &[String]) -> Vec<String> {
    let mut h = vec!["t".to_owned()];
    for group in [
        "q", "v", "qd", "sigma", "rho", "e_sigma", "e_rho", "tau_cmd", "tau",
    ] {
        for name in names {
            h.push(format!("{group}_{name}"));
        }
    }
    h.push("U".to_owned());
    h
}

/// The CSV header line for a model's joint names (quoted where a name needs it).
pub fn csv_header(names: &[String]) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    // Writing to memory cannot fail.
    let _ = w.write_record(csv_header_fields(names));
    let bytes = w.into_inner().unwrap_or_default();
    String::from_utf8_lossy(&bytes).trim_end().to_owned()
}

/// Writes `trajectory.csv` sample by sample, as the run goes (a [`SampleSink`]).
///
/// The header goes through the `csv` crate (joint names may need quotes); the numbers never
/// do, so each line is written as it is, each number as the shortest text that reads back to
/// its bits, in the notation of `{:?}` (`app::float_text`).
pub struct CsvSink<W: std::io::Write> {
    out: W,
    line: Vec<u8>,
    digits: ryu::Buffer,
}

impl<W: std::io::Write> CsvSink<W> {
    /// A CSV writer over `out` for a model's joint names; writes the header.
    ///
    /// # Errors
    /// If writing the header fails.
    pub fn new(mut out: W, names: &[String]) -> std::io::Result<Self> {
        let mut header = csv::Writer::from_writer(Vec::new());
        header
            .write_record(csv_header_fields(names))
            .map_err(std::io::Error::other)?;
        let header = header
            .into_inner()
            .map_err(|e| std::io::Error::other(e.error().to_string()))?;
        out.write_all(&header)?;
        Ok(Self {
            out,
            line: Vec::new(),
            digits: ryu::Buffer::new(),
        })
    }

    fn number(&mut self, v: f64) {
        super::float_text::push_shortest(&mut self.line, v, &mut self.digits);
    }

    /// Flushes and returns the writer.
    ///
    /// # Errors
    /// If flushing fails.
    pub fn finish(mut self) -> std::io::Result<W> {
        self.out.flush()?;
        Ok(self.out)
    }
}

impl<W: std::io::Write> SampleSink for CsvSink<W> {
    fn record(&mut self, x: &Sample) -> std::io::Result<()> {
        self.line.clear();
        self.number(x.t);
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
                self.line.push(b',');
                self.number(*v);
            }
        }
        self.line.push(b',');
        self.number(x.storage);
        self.line.push(b'\n');
        self.out.write_all(&self.line)
    }
}

/// The samples as CSV text (header and one line per sample).
pub fn csv(samples: &[Sample], names: &[String]) -> String {
    // Writing to memory cannot fail.
    let bytes = CsvSink::new(Vec::new(), names)
        .and_then(|mut sink| {
            for x in samples {
                sink.record(x)?;
            }
            sink.finish()
        })
        .unwrap_or_default();
    String::from_utf8_lossy(&bytes).into_owned()
}

/// The joint names of a model, for the CSV and the figures.
pub fn joint_names(model: &TreeModel) -> Vec<String> {
    model.joint_names().map(str::to_owned).collect()
}

/// Opens `trajectory.csv` in `dir` for streaming, written on a thread of its own
/// ([`BackgroundSink`]); `finish` it, then the [`CsvSink`] it returns.
///
/// # Errors
/// [`OutputError`] naming the file.
pub fn trajectory_sink(
    dir: &OutputDir,
    names: &[String],
) -> Result<BackgroundSink<CsvSink<BufWriter<File>>>, OutputError> {
    let path = dir.path().join("trajectory.csv");
    let file = dir.create("trajectory.csv")?;
    CsvSink::new(BufWriter::new(file), names)
        .and_then(BackgroundSink::new)
        .map_err(|e| OutputError::io(&path, &e))
}

/// Writes `summary.json` and the figures `positions.svg`, `windows_state.svg` (σ, ρ),
/// `windows.svg` (E_σ, E_ρ), `torques.svg`, `storage.svg` (U) of a run into `dir` (the CSV
/// was streamed during the run; the figures use the kept, possibly thinned, samples).
///
/// # Errors
/// [`OutputError`] naming the file that cannot be written.
pub fn write_summary_and_figures(
    dir: &OutputDir,
    title: &str,
    result: &SimResult,
    names: &[String],
) -> Result<(), OutputError> {
    let path = dir.path().join("summary.json");
    let json =
        serde_json::to_string_pretty(&result.summary).map_err(|e| OutputError::other(&path, e))?;
    dir.write("summary.json", (json + "\n").as_bytes())?;
    let s = &result.samples;
    let per_joint = |label: &str| -> Vec<String> {
        names.iter().map(|name| format!("{label} {name}")).collect()
    };
    let storage: Quantity = |x| std::slice::from_ref(&x.storage);
    // Each figure's quantities (solid, then dashed) and labels: the lines are thinned inside
    // the figure's job, so that the figures' passes over the record run side by side too.
    let figures: [(&str, &str, Vec<QuantityLines>); 5] = [
        (
            "positions.svg",
            "joint positions q (solid) and desired q_d (dashed) [rad]",
            vec![(|x| &x.q, per_joint("q")), (|x| &x.q_d, per_joint("q_d"))],
        ),
        (
            "windows_state.svg",
            "window states sigma [rad] (solid) and rho [rad/s] (dashed)",
            vec![
                (|x| &x.sigma, per_joint("sigma")),
                (|x| &x.rho, per_joint("rho")),
            ],
        ),
        (
            "windows.svg",
            "windows E_sigma (solid) and E_rho (dashed)",
            vec![
                (|x| &x.e_sigma, per_joint("E_sigma")),
                (|x| &x.e_rho, per_joint("E_rho")),
            ],
        ),
        (
            "torques.svg",
            "applied torque (solid) and commanded (dashed) [N m]",
            vec![
                (|x| &x.applied, per_joint("tau")),
                (|x| &x.commanded, per_joint("tau_cmd")),
            ],
        ),
        (
            "storage.svg",
            "U = 1/2 s^T M s",
            vec![(storage, vec!["U".to_owned()])],
        ),
    ];
    // Drawn side by side (independent), written in order: the first failure in that order is
    // the one reported, after the figures before it are written, as one by one.
    let drawn =
        crate::parallel::in_order(figures.len(), crate::parallel::available_threads(), |k| {
            let (_, caption, quantities) = &figures[k];
            let groups: Vec<Lines> = quantities
                .iter()
                .map(|(values, labels)| Line::thinned(labels.clone(), s, *values))
                .collect();
            let mut svg = String::new();
            plot(&mut svg, &format!("{title}: {caption}"), &groups)
                .map(|()| svg)
                .map_err(|e| e.to_string())
        });
    for ((file, _, _), svg) in figures.iter().zip(drawn) {
        let svg = svg.map_err(|e| OutputError::other(&dir.path().join(file), e))?;
        dir.write(file, svg.as_bytes())?;
    }
    Ok(())
}

/// Writes `trajectory.csv` (from the kept samples), `summary.json` and the figures into `dir`
/// under the output contract ([`OutputDir`], no `force`): for a result simulated without a
/// sink. [`Scenario::run`](crate::app::Scenario::run) streams the CSV instead.
///
/// # Errors
/// [`OutputError`] naming the file or folder that cannot be written.
pub fn write_all(
    dir: &Path,
    title: &str,
    result: &SimResult,
    model: &TreeModel,
) -> Result<Replaced, OutputError> {
    let out = OutputDir::prepare(dir, "simulate", false)?;
    let names = joint_names(model);
    out.write("trajectory.csv", csv(&result.samples, &names).as_bytes())?;
    write_summary_and_figures(&out, title, result, &names)?;
    out.commit()
}

/// One figure's group of lines (drawn in one style).
type Lines = Vec<Line>;

/// A sample's values of one quantity, one per line (per joint, or U alone).
type Quantity = fn(&Sample) -> &[f64];

/// A quantity and the labels of its lines: one group of a figure, before it is thinned.
type QuantityLines = (Quantity, Vec<String>);

/// At most this many points per line (the figures thin the record evenly).
const MAX_POINTS: usize = 2000;

/// A named line of (t, value) points as a figure draws it: thinned to every `stride`-th sample
/// and the last (at most [`MAX_POINTS`] + 1), without the non-finite values, and the extent of
/// the whole line (t over every sample, the value over the finite ones), so that the axes
/// span every sample, thinned or not.
struct Line {
    label: String,
    points: Vec<(f64, f64)>,
    extent: Extent,
}

/// (t_min, t_max, value_min, value_max) of a line; ±∞ where there is none.
type Extent = (f64, f64, f64, f64);

impl Line {
    /// One line per label, line j of `values(sample)[j]`, in one pass over the samples (the
    /// record is not copied whole, and each sample's values are read together).
    fn thinned(labels: Vec<String>, samples: &[Sample], values: Quantity) -> Lines {
        let stride = samples.len().div_ceil(MAX_POINTS).max(1);
        // Every line spans the same times: their extent is taken once.
        let (t0, t1) = samples
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(t0, t1), x| {
                (t0.min(x.t), t1.max(x.t))
            });
        let mut lines: Lines = labels
            .into_iter()
            .map(|label| Line {
                label,
                points: Vec::with_capacity(samples.len() / stride + 2),
                extent: (t0, t1, f64::INFINITY, f64::NEG_INFINITY),
            })
            .collect();
        let mut until_kept = 0;
        for sample in samples {
            let kept = until_kept == 0;
            until_kept = if kept { stride - 1 } else { until_kept - 1 };
            for (line, &y) in lines.iter_mut().zip(values(sample)) {
                let (_, _, y0, y1) = &mut line.extent;
                if y.is_finite() {
                    *y0 = y0.min(y);
                    *y1 = y1.max(y);
                    if kept {
                        line.points.push((sample.t, y));
                    }
                }
            }
        }
        // The last sample closes each line, also where the stride already took it.
        if let Some(last) = samples.last() {
            for (line, &y) in lines.iter_mut().zip(values(last)) {
                if y.is_finite() {
                    line.points.push((last.t, y));
                }
            }
        }
        lines
    }
}

/// A figure's ((t_min, t_max), (y_min, y_max)).
type Axes = ((f64, f64), (f64, f64));

/// The axes of a figure, ((t_min, t_max), (y_min, y_max)): the time axis over every sample of
/// every line, also where a quantity is absent (NaN), and one second wide if the run is one
/// instant; the value axis over the finite values, padded by 5 % of their span (at least
/// 1e-9). None where no line has a finite value.
fn axes(groups: &[Lines]) -> Option<Axes> {
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for line in groups.iter().flatten() {
        let (lx0, lx1, ly0, ly1) = line.extent;
        x0 = x0.min(lx0);
        x1 = x1.max(lx1);
        y0 = y0.min(ly0);
        y1 = y1.max(ly1);
    }
    if !(x0.is_finite() && y0.is_finite()) {
        return None;
    }
    if x1 <= x0 {
        x1 = x0 + 1.0;
    }
    let pad = ((y1 - y0) * 0.05).max(1e-9);
    Some(((x0, x1), (y0 - pad, y1 + pad)))
}

/// Draws line groups (first group solid, second dashed, same colour per index) into an SVG.
fn plot(
    svg: &mut String,
    caption: &str,
    groups: &[Lines],
) -> Result<(), Box<dyn std::error::Error>> {
    let root = SVGBackend::with_string(svg, (1000, 600)).into_drawing_area();
    root.fill(&WHITE)?;
    let Some(((x0, x1), (y0, y1))) = axes(groups) else {
        root.titled(&format!("{caption}: no data"), ("sans-serif", 20))?;
        root.present()?;
        return Ok(());
    };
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
        for (i, Line { label, points, .. }) in group.iter().enumerate() {
            let color = Palette99::pick(i).to_rgba();
            if points.is_empty() {
                continue;
            }
            let thinned = points.iter().copied();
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The figures' lines as they were drawn before `Line::thinned` (the whole record copied
    /// per line, then thinned): every `stride`-th point and the last, the non-finite values
    /// left out, the axes over every point.
    fn thinned_by_copy(pts: &[(f64, f64)]) -> (Vec<(f64, f64)>, Extent) {
        let mut extent = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for (x, y) in pts {
            extent.0 = extent.0.min(*x);
            extent.1 = extent.1.max(*x);
            if y.is_finite() {
                extent.2 = extent.2.min(*y);
                extent.3 = extent.3.max(*y);
            }
        }
        let stride = pts.len().div_ceil(MAX_POINTS).max(1);
        let kept = pts
            .iter()
            .step_by(stride)
            .chain(pts.last())
            .filter(|(_, y)| y.is_finite())
            .copied()
            .collect();
        (kept, extent)
    }

    /// `Line::thinned` keeps, per joint, exactly the points and the extent of the copy-then-thin
    /// it replaced, on records below, at and above `MAX_POINTS` (strides 1 to 3), with NaN
    /// and ±∞ values (left out, but their times still on the axis), a last sample the stride
    /// takes too (drawn twice, as before), and a joint with no finite value at all.
    #[test]
    fn thinned_lines_are_the_thinned_copies() {
        let sample = |k: usize| {
            let t = k as f64 * 1e-3;
            Sample::with_offsets(t, t, |o| {
                let special = match k % 97 {
                    5 => f64::NAN,
                    11 => f64::INFINITY,
                    13 => f64::NEG_INFINITY,
                    _ => (t * 3.0 + o).sin(),
                };
                vec![special, f64::NAN, -(t + o)]
            })
        };
        for len in [1, 7, MAX_POINTS, MAX_POINTS + 1, 3 * MAX_POINTS - 2, 4001] {
            let samples: Vec<Sample> = (0..len).map(sample).collect();
            let labels = (0..3).map(|j| format!("q {j}")).collect();
            let lines = Line::thinned(labels, &samples, |x| &x.q);
            assert_eq!(lines.len(), 3);
            for (j, line) in lines.iter().enumerate() {
                let pts: Vec<(f64, f64)> = samples.iter().map(|x| (x.t, x.q[j])).collect();
                let (kept, extent) = thinned_by_copy(&pts);
                assert_eq!(line.label, format!("q {j}"));
                assert_eq!(line.points, kept, "len {len}, joint {j}");
                assert_eq!(line.extent, extent, "len {len}, joint {j}");
            }
            assert!(lines[1].points.is_empty());
            assert_eq!(lines[1].extent.2, f64::INFINITY);
        }
    }

    fn line(label: &str, extent: Extent) -> Line {
        Line {
            label: label.to_owned(),
            points: vec![(extent.0, extent.2), (extent.1, extent.3)],
            extent,
        }
    }

    /// The axes span every line's times and values, the values padded by 5 % of their span;
    /// a run of one instant gets a time axis one second wide and a constant value a pad of
    /// 1e-9; no finite value (or no line) gives no axes, even where the times are finite.
    #[test]
    fn axes_span_every_line_and_pad_the_values() {
        let (inf, ninf) = (f64::INFINITY, f64::NEG_INFINITY);
        let groups = vec![
            vec![line("a", (0.0, 2.0, -1.0, 3.0))],
            vec![
                line("b", (0.5, 2.5, 1.0, 4.0)),
                line("c", (0.0, 2.5, inf, ninf)),
            ],
        ];
        let pad = (4.0 - -1.0) * 0.05;
        assert_eq!(axes(&groups), Some(((0.0, 2.5), (-1.0 - pad, 4.0 + pad))));
        let instant = vec![vec![line("a", (3.0, 3.0, 2.0, 2.0))]];
        assert_eq!(axes(&instant), Some(((3.0, 4.0), (2.0 - 1e-9, 2.0 + 1e-9))));
        assert_eq!(axes(&[vec![line("nan", (0.0, 1.0, inf, ninf))]]), None);
        assert_eq!(axes(&[]), None);
    }

    /// The first group is drawn solid with its labels in the legend, the second dashed without
    /// them; lines with no point are skipped; no finite value at all is a "no data" figure.
    #[test]
    fn the_first_group_is_the_legend() {
        let groups = vec![
            vec![line("solid one", (0.0, 1.0, 0.0, 1.0))],
            vec![
                line("dashed one", (0.0, 1.0, 1.0, 2.0)),
                Line {
                    label: "empty".to_owned(),
                    points: Vec::new(),
                    extent: (0.0, 1.0, f64::INFINITY, f64::NEG_INFINITY),
                },
            ],
        ];
        let mut svg = String::new();
        plot(&mut svg, "a caption", &groups).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.contains("a caption"),
            "{svg}"
        );
        assert!(svg.contains("solid one"));
        assert!(!svg.contains("dashed one") && !svg.contains("empty"));
        let mut none = String::new();
        let nothing = vec![vec![Line {
            label: "x".to_owned(),
            points: Vec::new(),
            extent: (0.0, 1.0, f64::INFINITY, f64::NEG_INFINITY),
        }]];
        plot(&mut none, "a caption", &nothing).unwrap();
        assert!(none.contains("a caption: no data"), "{none}");
    }

    /// A line of `trajectory.csv` is the sample's numbers in the header's order, each as
    /// `{:?}` writes it (the specials, the exponent range, a negative zero), comma-separated,
    /// after a header quoted where a name needs it.
    #[test]
    fn a_csv_line_is_the_samples_numbers_as_debug_writes_them() {
        let names = vec!["a,b".to_owned(), "c".to_owned()];
        let values = [
            0.5,
            -0.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            3.3e-5,
            1e16,
            5e-324,
            -123.456,
            1.0,
        ];
        let pair = |k: usize| vec![values[k % 10], values[(k + 3) % 10]];
        let sample = Sample {
            t: 0.001,
            q: pair(0),
            v: pair(1),
            q_d: pair(2),
            sigma: pair(3),
            rho: pair(4),
            e_sigma: pair(5),
            e_rho: pair(6),
            commanded: pair(7),
            applied: pair(8),
            storage: 7e-7,
        };
        let text = csv(&[sample.clone(), sample.clone()], &names);
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some(csv_header(&names).as_str()));
        assert!(csv_header(&names).starts_with("t,\"q_a,b\",q_c,"));
        let mut expected = vec![format!("{:?}", sample.t)];
        for k in 0..9 {
            expected.extend(pair(k).iter().map(|v| format!("{v:?}")));
        }
        expected.push(format!("{:?}", sample.storage));
        let expected = expected.join(",");
        assert_eq!(lines.next(), Some(expected.as_str()));
        assert_eq!(lines.next(), Some(expected.as_str()));
        assert_eq!(lines.next(), None);
        assert!(text.ends_with('\n'));
    }
}
