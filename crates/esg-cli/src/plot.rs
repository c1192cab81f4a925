//! `--plot`: the velocity sets as closed curves in the task plane (like paper 000, Fig. 3).

use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context, Result};
use esg_core::{Hypothesis, SpeedTable, VelocityAnalysis};
use plotters::prelude::*;

/// The colour of a velocity set in every plot.
pub fn colour(h: Hypothesis) -> RGBColor {
    match h {
        Hypothesis::Tmp => RGBColor(0, 0, 0),
        Hypothesis::H1a => RGBColor(31, 119, 180),
        Hypothesis::H1b => RGBColor(23, 190, 207),
        Hypothesis::H2a => RGBColor(214, 39, 40),
        Hypothesis::H2b => RGBColor(255, 127, 14),
        Hypothesis::H2c => RGBColor(44, 160, 44),
        Hypothesis::H2cSimple => RGBColor(148, 103, 189),
    }
}

/// The `--plot` file, opened before anything is computed so that a path that cannot be written fails
/// up front. An existing file is kept until [`PlotFile::write`]; a file created here is removed again
/// if nothing is written to it.
pub struct PlotFile {
    path: PathBuf,
    file: File,
    created: bool,
    written: bool,
}

impl PlotFile {
    /// Fails if the directory of `path` does not exist or the file cannot be opened for writing
    /// (created if missing).
    pub fn open(path: &Path) -> Result<Self> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            if !dir.is_dir() {
                bail!("--plot {}: directory {} does not exist", path.display(), dir.display());
            }
        }
        let created = std::fs::symlink_metadata(path).is_err();
        let file = OpenOptions::new()
            .write(true)
            .create(true)
            .truncate(false)
            .open(path)
            .with_context(|| format!("--plot {}: cannot create the file", path.display()))?;
        Ok(PlotFile { path: path.to_owned(), file, created, written: false })
    }

    /// The path given to `--plot`.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Replaces the file's content by `svg` (a device such as /dev/null is just written to).
    pub fn write(&mut self, svg: &str) -> Result<()> {
        let file = &mut self.file;
        let result =
            file.metadata().and_then(|m| if m.is_file() { file.set_len(0) } else { Ok(()) }).and_then(|()| file.write_all(svg.as_bytes()));
        result.with_context(|| format!("writing {}", self.path.display()))?;
        self.written = true;
        Ok(())
    }
}

impl Drop for PlotFile {
    fn drop(&mut self) {
        if self.created && !self.written {
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

/// The SVG drawing: one panel per sense; each set a closed curve ρ(u)·u over the directions of
/// `curves`; the rigid TMP drawn thick and black.
pub fn render_sets(analysis: &VelocityAnalysis, curves: &SpeedTable) -> Result<String> {
    let mut svg = String::new();
    draw_sets(&mut svg, analysis, curves)?;
    Ok(svg)
}

fn draw_sets(svg: &mut String, analysis: &VelocityAnalysis, curves: &SpeedTable) -> Result<()> {
    let panels = curves.speeds.len().max(1);
    let root = SVGBackend::with_string(svg, (560 * panels as u32, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| anyhow!("{e}"))?;
    let extent =
        curves.speeds.iter().flat_map(|(_, sets)| sets.iter().flat_map(|(_, v)| v.iter().copied())).fold(0.0_f64, f64::max).max(1e-6) * 1.1;
    let axes: Vec<char> = analysis.axes().to_string().chars().collect();
    for ((sense, sets), area) in curves.speeds.iter().zip(root.split_evenly((1, panels))) {
        let mut chart = ChartBuilder::on(&area)
            .caption(format!("{} — {} sense", analysis.robot().name(), sense), ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(-extent..extent, -extent..extent)
            .map_err(|e| anyhow!("{e}"))?;
        chart
            .configure_mesh()
            .x_desc(format!("v_{} [m/s]", axes[0]))
            .y_desc(format!("v_{} [m/s]", axes[1]))
            .draw()
            .map_err(|e| anyhow!("{e}"))?;
        for (h, speeds) in sets {
            let mut points: Vec<(f64, f64)> = curves.directions.iter().zip(speeds).map(|(u, s)| (s * u[0], s * u[1])).collect();
            points.push(points[0]);
            let width = if *h == Hypothesis::Tmp { 3 } else { 2 };
            let style = ShapeStyle::from(&colour(*h)).stroke_width(width);
            chart
                .draw_series(LineSeries::new(points, style))
                .map_err(|e| anyhow!("{e}"))?
                .label(if *h == Hypothesis::Tmp { "tmp (rigid)".to_owned() } else { h.name().to_owned() })
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(|e| anyhow!("{e}"))?;
    }
    root.present().map_err(|e| anyhow!("{e}"))?;
    Ok(())
}
