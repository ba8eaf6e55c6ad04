//! `grains plot DIR`: plots of a run's statistics (`DIR/stats.csv`) as PNG and SVG in `DIR/plots/`.
//!
//! - `velocity.png/.svg` (runs of at most [`SMALL_RUN`] particles, or with `--velocity`): the tutorial
//!   program's figure, translational speed (m/s, left axis) and rotational speed (rad/s, right axis)
//!   against time (s), from the `mean_speed` and `mean_angular_speed` columns (for one particle these
//!   are |v| and |ω|).
//! - `energy.png/.svg`: translational, rotational and total kinetic energy (J) against time (s).
//! - `contacts.png/.svg`: particle–particle and particle–wall contact counts against time (s).
//!
//! Text is drawn with DejaVu Sans embedded in the binary (`assets/DejaVuSans.ttf`, Bitstream Vera
//! licence, see `assets/DejaVuSans-LICENSE.txt`), so plots never depend on the system's fonts.
//!
//! Axis ranges (documented because tests predict pixel positions from them): time runs from the
//! first to the last row's time; every linear y axis runs from 0 to 1.1 × the largest value drawn on
//! it (0 to 1 when that is 0).

use crate::PostError;
use grains_core::output::atomic::write_atomic;
use grains_core::sim::Stats;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Options of the command.
#[derive(Debug, Clone, clap::Args)]
pub struct PlotArgs {
    /// The run folder written by `grains run`.
    pub dir: PathBuf,
    /// Width of the plots, pixels (the SVG files use the same size).
    #[arg(long, default_value_t = 960)]
    pub width: u32,
    /// Height of the plots, pixels.
    #[arg(long, default_value_t = 600)]
    pub height: u32,
    /// Also draw velocity.png/.svg (means over all particles) for runs of more than 10 particles.
    #[arg(long)]
    pub velocity: bool,
    /// Logarithmic energy axis (rows where an energy is 0 leave a gap in its curve).
    #[arg(long)]
    pub log_energy: bool,
}

/// Runs with at most this many particles get the tutorial's velocity figure by default.
pub const SMALL_RUN: u64 = 10;

/// The columns of `stats.csv` the plots read (the first 13 the engine writes; pours and outlets add more).
pub static STATS_HEADER: std::sync::LazyLock<Vec<&'static str>> =
    std::sync::LazyLock::new(|| grains_core::output::run_dir::STATS_HEADER.trim_end().split(',').take(13).collect());

/// One row of `stats.csv`: the engine's [`Stats`] at one step.
#[derive(Debug, Clone, PartialEq)]
pub struct StatsRow {
    /// Time step number.
    pub step: u64,
    /// Simulation time, s.
    pub time: f64,
    /// Number of particles.
    pub n_particles: u64,
    /// Energies, speeds and contact counts (units in [`Stats`]).
    pub stats: Stats,
}

impl std::ops::Deref for StatsRow {
    type Target = Stats;
    fn deref(&self) -> &Stats {
        &self.stats
    }
}

/// Read `stats.csv`.
pub fn read_stats(path: &Path) -> Result<Vec<StatsRow>, PostError> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(PostError::Missing {
                path: path.to_path_buf(),
                what: "no statistics file (the scene may have `stats = false` in [output])".into(),
            })
        }
        Err(e) => return Err(PostError::io(format!("reading {}", path.display()), e)),
    };
    parse_stats(&text, path)
}

/// Parse the text of `stats.csv` (`path` is for messages). Columns are found by name, so extra
/// columns are ignored; every column of [`STATS_HEADER`] must be there. Blank lines are skipped.
pub fn parse_stats(text: &str, path: &Path) -> Result<Vec<StatsRow>, PostError> {
    let err = |line: usize, what: String| PostError::Format {
        path: path.to_path_buf(),
        what: format!("line {line}: {what}"),
    };
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.trim())).filter(|(_, l)| !l.is_empty());
    let Some((hline, header)) = lines.next() else {
        return Err(PostError::Format { path: path.to_path_buf(), what: "empty file (expected a header line)".into() });
    };
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let mut col = [0usize; 13];
    for (k, want) in STATS_HEADER.iter().enumerate() {
        col[k] = names.iter().position(|n| n == want).ok_or_else(|| {
            err(hline, format!("the header lacks column `{want}` (expected `{}`)", STATS_HEADER.join(",")))
        })?;
    }
    let mut rows = Vec::new();
    for (ln, line) in lines {
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != names.len() {
            return Err(err(ln, format!("{} fields, but the header has {}", fields.len(), names.len())));
        }
        let num = |k: usize| -> Result<f64, PostError> {
            let s = fields[col[k]];
            match s.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(err(ln, format!("column `{}`: `{s}` is not a finite number", STATS_HEADER[k]))),
            }
        };
        let count = |k: usize| -> Result<u64, PostError> {
            let s = fields[col[k]];
            s.parse::<u64>()
                .map_err(|_| err(ln, format!("column `{}`: `{s}` is not a whole number ≥ 0", STATS_HEADER[k])))
        };
        let row = StatsRow {
            step: count(0)?,
            time: num(1)?,
            n_particles: count(2)?,
            stats: Stats {
                kinetic_translational: num(3)?,
                kinetic_rotational: num(4)?,
                potential_gravity: num(5)?,
                mean_speed: num(6)?,
                max_speed: num(7)?,
                mean_angular_speed: num(8)?,
                max_angular_speed: num(9)?,
                contacts: count(10)?,
                wall_contacts: count(11)?,
                max_overlap: num(12)?,
            },
        };
        if let Some(prev) = rows.last() {
            let prev: &StatsRow = prev;
            if row.time < prev.time {
                return Err(err(ln, format!("time {} is before the previous row's {}", row.time, prev.time)));
            }
        }
        rows.push(row);
    }
    if rows.is_empty() {
        return Err(PostError::Format { path: path.to_path_buf(), what: "no data rows after the header".into() });
    }
    Ok(rows)
}

/// Colour of the first curve of each plot (translational speed, translational energy, particle contacts).
pub const COLOUR_1: RGBColor = RGBColor(31, 119, 180);
/// Colour of the second curve of each plot.
pub const COLOUR_2: RGBColor = RGBColor(214, 39, 40);
/// Colour of the third curve (total kinetic energy).
pub const COLOUR_3: RGBColor = RGBColor(44, 160, 44);
/// Colour of the frame drawn around the plot area.
pub const FRAME: RGBColor = RGBColor(0, 0, 0);
/// Background colour.
pub const BACKGROUND: RGBColor = RGBColor(255, 255, 255);

/// Which plot to draw.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Plot {
    /// Speeds against time, two y axes.
    Velocity,
    /// Kinetic energies against time.
    Energy,
    /// Contact counts against time.
    Contacts,
}

impl Plot {
    /// File stem of the plot in `DIR/plots/`.
    pub fn stem(self) -> &'static str {
        match self {
            Plot::Velocity => "velocity",
            Plot::Energy => "energy",
            Plot::Contacts => "contacts",
        }
    }
}

/// Drawing options shared by all plots.
#[derive(Debug, Clone, Copy)]
pub struct Style {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// Logarithmic energy axis.
    pub log_energy: bool,
}

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
    ONCE.call_once(|| {
        // The embedded font is a valid TrueType file, so this cannot fail at run time; if it ever
        // did, plots would lack text rather than the command failing.
        for style in [FontStyle::Normal, FontStyle::Bold, FontStyle::Italic, FontStyle::Oblique] {
            let _ = plotters::style::register_font("sans-serif", style, FONT);
        }
    });
}

/// Render `plot` as RGB pixels (row-major, 3 bytes a pixel, `style.width × style.height`).
pub fn render_rgb(plot: Plot, rows: &[StatsRow], style: &Style) -> Result<Vec<u8>, PostError> {
    register_font();
    let (w, h) = (style.width, style.height);
    let mut buf = vec![0u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        draw(plot, root, rows, style)?;
    }
    Ok(buf)
}

/// Render `plot` as an SVG document.
pub fn render_svg(plot: Plot, rows: &[StatsRow], style: &Style) -> Result<String, PostError> {
    register_font();
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, (style.width, style.height)).into_drawing_area();
        draw(plot, root, rows, style)?;
    }
    Ok(s)
}

/// Encode RGB pixels as PNG.
pub fn encode_png(rgb: Vec<u8>, width: u32, height: u32) -> Result<Vec<u8>, PostError> {
    let img = image::RgbImage::from_raw(width, height, rgb)
        .ok_or_else(|| PostError::External("plot buffer has the wrong size".into()))?;
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png).map_err(|e| PostError::External(format!("encoding PNG: {e}")))?;
    Ok(out.into_inner())
}

fn draw<DB: DrawingBackend>(
    plot: Plot,
    root: DrawingArea<DB, Shift>,
    rows: &[StatsRow],
    style: &Style,
) -> Result<(), PostError> {
    let res = match plot {
        Plot::Velocity => draw_velocity(&root, rows),
        Plot::Energy => draw_energy(&root, rows, style.log_energy),
        Plot::Contacts => draw_contacts(&root, rows),
    };
    res.and_then(|()| root.present()).map_err(|e| PostError::External(format!("drawing {}: {e}", plot.stem())))
}

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// Time axis range, s: first to last row (widened when all rows share one time).
pub fn time_range(rows: &[StatsRow]) -> (f64, f64) {
    let t0 = rows.first().map_or(0.0, |r| r.time);
    let t1 = rows.last().map_or(1.0, |r| r.time);
    if t1 > t0 {
        (t0, t1)
    } else {
        (t0, t0 + 1.0)
    }
}

/// Upper end of a linear y axis that starts at 0: 1.1 × the largest value, or 1 when that is ≤ 0.
pub fn y_top(values: impl Iterator<Item = f64>) -> f64 {
    let m = values.fold(0.0f64, f64::max);
    if m > 0.0 {
        1.1 * m
    } else {
        1.0
    }
}

const FONT: &str = "sans-serif";

fn frame_plot_area<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    xr: std::ops::Range<i32>,
    yr: std::ops::Range<i32>,
) -> DrawResult<DB> {
    // Own frame around the plot area: plotters draws only the axes that carry labels.
    let (ox, oy) = root.get_base_pixel();
    root.draw(&Rectangle::new(
        [(xr.start - ox, yr.start - oy), (xr.end - 1 - ox, yr.end - 1 - oy)],
        FRAME.stroke_width(1),
    ))
}

fn legend<'a, DB: DrawingBackend + 'a, CT: plotters::coord::CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    pos: SeriesLabelPosition,
) -> DrawResult<DB> {
    chart
        .configure_series_labels()
        .position(pos)
        .background_style(BACKGROUND.mix(0.9))
        .border_style(BLACK)
        .label_font((FONT, 16))
        .draw()
}

fn draw_velocity<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, rows: &[StatsRow]) -> DrawResult<DB> {
    root.fill(&BACKGROUND)?;
    let one = rows.iter().all(|r| r.n_particles <= 1);
    let (t0, t1) = time_range(rows);
    let vtop = y_top(rows.iter().map(|r| r.mean_speed));
    let wtop = y_top(rows.iter().map(|r| r.mean_angular_speed));
    let (vname, wname) = if one {
        ("translational velocity |v| (m/s)", "rotational speed |ω| (rad/s)")
    } else {
        ("mean translational speed (m/s)", "mean rotational speed (rad/s)")
    };
    let mut chart = ChartBuilder::on(root)
        .caption("Translational and rotational velocity", (FONT, 24))
        .margin(12)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .right_y_label_area_size(80)
        .build_cartesian_2d(t0..t1, 0.0..vtop)?
        .set_secondary_coord(t0..t1, 0.0..wtop);
    chart
        .configure_mesh()
        .x_desc("time (s)")
        .y_desc(vname)
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 17))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(215, 215, 215))
        .draw()?;
    chart.configure_secondary_axes().y_desc(wname).label_style((FONT, 15)).axis_desc_style((FONT, 17)).draw()?;
    let (xr, yr) = chart.plotting_area().get_pixel_range();
    chart
        .draw_series(LineSeries::new(rows.iter().map(|r| (r.time, r.mean_speed)), COLOUR_1.stroke_width(2)))?
        .label(if one { "|v| (left axis)" } else { "mean |v| (left axis)" })
        .legend(|(x, y)| PathElement::new([(x, y), (x + 24, y)], COLOUR_1.stroke_width(2)));
    chart
        .draw_secondary_series(LineSeries::new(
            rows.iter().map(|r| (r.time, r.mean_angular_speed)),
            COLOUR_2.stroke_width(2),
        ))?
        .label(if one { "|ω| (right axis)" } else { "mean |ω| (right axis)" })
        .legend(|(x, y)| PathElement::new([(x, y), (x + 24, y)], COLOUR_2.stroke_width(2)));
    legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    frame_plot_area(root, xr, yr)
}

fn energy_series<'a, DB, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<plotters::coord::types::RangedCoordf64, Y>>,
    rows: &[StatsRow],
    log: bool,
) -> DrawResult<DB>
where
    DB: DrawingBackend + 'a,
    Y: plotters::coord::ranged1d::Ranged<ValueType = f64> + plotters::coord::ranged1d::ValueFormatter<f64>,
{
    chart
        .configure_mesh()
        .x_desc("time (s)")
        .y_desc("kinetic energy (J)")
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 17))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(215, 215, 215))
        .y_label_formatter(&|v| format!("{v:.2e}"))
        .draw()?;
    type Curve = (&'static str, RGBColor, fn(&StatsRow) -> f64);
    let curves: [Curve; 3] = [
        ("translational", COLOUR_1, |r| r.kinetic_translational),
        ("rotational", COLOUR_2, |r| r.kinetic_rotational),
        ("total kinetic", COLOUR_3, |r| r.kinetic_translational + r.kinetic_rotational),
    ];
    for (name, colour, f) in curves {
        // On a log axis a zero energy has no place: cut the curve there rather than draw to -∞.
        let mut segments: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
        for r in rows {
            let e = f(r);
            if log && e <= 0.0 {
                if !segments.last().is_some_and(|s| s.is_empty()) {
                    segments.push(Vec::new());
                }
            } else if let Some(s) = segments.last_mut() {
                s.push((r.time, e));
            }
        }
        let style = colour.stroke_width(2);
        let anno =
            chart.draw_series(segments.into_iter().filter(|s| !s.is_empty()).map(|s| PathElement::new(s, style)))?;
        anno.label(name).legend(move |(x, y)| PathElement::new([(x, y), (x + 24, y)], style));
    }
    legend(chart, SeriesLabelPosition::UpperRight)
}

fn draw_energy<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, rows: &[StatsRow], log: bool) -> DrawResult<DB> {
    root.fill(&BACKGROUND)?;
    let (t0, t1) = time_range(rows);
    let totals = || rows.iter().map(|r| r.kinetic_translational + r.kinetic_rotational);
    let mut builder = ChartBuilder::on(root);
    builder.caption("Kinetic energy", (FONT, 24)).margin(12).x_label_area_size(50).y_label_area_size(90);
    let positive = rows.iter().flat_map(|r| [r.kinetic_translational, r.kinetic_rotational]).filter(|e| *e > 0.0);
    let lo = positive.fold(f64::INFINITY, f64::min);
    let (xr, yr) = if log && lo.is_finite() {
        let hi = totals().fold(lo, f64::max) * 2.0;
        let mut chart = builder.build_cartesian_2d(t0..t1, (lo / 2.0..hi).log_scale())?;
        energy_series(&mut chart, rows, true)?;
        chart.plotting_area().get_pixel_range()
    } else {
        let mut chart = builder.build_cartesian_2d(t0..t1, 0.0..y_top(totals()))?;
        energy_series(&mut chart, rows, false)?;
        chart.plotting_area().get_pixel_range()
    };
    frame_plot_area(root, xr, yr)
}

fn draw_contacts<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, rows: &[StatsRow]) -> DrawResult<DB> {
    root.fill(&BACKGROUND)?;
    let (t0, t1) = time_range(rows);
    let top = y_top(rows.iter().flat_map(|r| [r.contacts as f64, r.wall_contacts as f64]));
    let mut chart = ChartBuilder::on(root)
        .caption("Contacts", (FONT, 24))
        .margin(12)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(t0..t1, 0.0..top)?;
    chart
        .configure_mesh()
        .x_desc("time (s)")
        .y_desc("number of contacts")
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 17))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(215, 215, 215))
        .draw()?;
    let (xr, yr) = chart.plotting_area().get_pixel_range();
    chart
        .draw_series(LineSeries::new(rows.iter().map(|r| (r.time, r.contacts as f64)), COLOUR_1.stroke_width(2)))?
        .label("particle–particle")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 24, y)], COLOUR_1.stroke_width(2)));
    chart
        .draw_series(LineSeries::new(rows.iter().map(|r| (r.time, r.wall_contacts as f64)), COLOUR_2.stroke_width(2)))?
        .label("particle–wall")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 24, y)], COLOUR_2.stroke_width(2)));
    legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    frame_plot_area(root, xr, yr)
}

/// The plots `grains plot` draws for these rows.
pub fn plots_for(rows: &[StatsRow], force_velocity: bool) -> Vec<Plot> {
    let small = rows.iter().map(|r| r.n_particles).max().unwrap_or(0) <= SMALL_RUN;
    let mut v = Vec::new();
    if small || force_velocity {
        v.push(Plot::Velocity);
    }
    v.push(Plot::Energy);
    v.push(Plot::Contacts);
    v
}

/// Write the plots of `rows` into `out` (created if needed); returns the files written.
pub fn write_plots(rows: &[StatsRow], out: &Path, plots: &[Plot], style: &Style) -> Result<Vec<PathBuf>, PostError> {
    if style.width < 200 || style.height < 150 || style.width > 10_000 || style.height > 10_000 {
        return Err(PostError::Usage(format!(
            "plot size {}x{} px: width and height must be between 200x150 and 10000x10000",
            style.width, style.height
        )));
    }
    std::fs::create_dir_all(out).map_err(|e| PostError::io(format!("creating {}", out.display()), e))?;
    let mut written = Vec::new();
    for &p in plots {
        let png = encode_png(render_rgb(p, rows, style)?, style.width, style.height)?;
        let path = out.join(format!("{}.png", p.stem()));
        write_atomic(&path, &png).map_err(|e| PostError::io(format!("writing {}", path.display()), e))?;
        written.push(path);
        let svg = render_svg(p, rows, style)?;
        let path = out.join(format!("{}.svg", p.stem()));
        write_atomic(&path, svg.as_bytes()).map_err(|e| PostError::io(format!("writing {}", path.display()), e))?;
        written.push(path);
    }
    Ok(written)
}

/// Run the command.
pub fn run(args: &PlotArgs) -> Result<(), PostError> {
    if !args.dir.is_dir() {
        return Err(PostError::Missing { path: args.dir.clone(), what: "no such run folder".into() });
    }
    let rows = read_stats(&args.dir.join("stats.csv"))?;
    let style = Style { width: args.width, height: args.height, log_energy: args.log_energy };
    let plots = plots_for(&rows, args.velocity);
    for path in write_plots(&rows, &args.dir.join("plots"), &plots, &style)? {
        println!("wrote {}", path.display());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEADER: &str = "step,time,n_particles,kinetic_translational,kinetic_rotational,potential_gravity,mean_speed,max_speed,mean_angular_speed,max_angular_speed,contacts,wall_contacts,max_overlap";

    /// A hand-made one-particle run: |v| = 0.5 − 2t m/s falls to 0 at t = 0.25 s, |ω| = 100 t rad/s.
    fn synthetic(n: usize) -> String {
        let mut s = format!("{HEADER}\n");
        for k in 0..n {
            let t = k as f64 * 0.3 / (n - 1) as f64;
            let v = (0.5 - 2.0 * t).max(0.0);
            let w = 100.0 * t;
            s += &format!(
                "{},{t},1,{},{},0,{v},{v},{w},{w},0,1,1e-6\n",
                k * 10,
                0.5 * 0.004 * v * v,
                0.5 * 1.6e-7 * w * w
            );
        }
        s
    }

    #[test]
    fn parse_hand_written_file() {
        let text = format!("{HEADER}\n0,0,1,5e-4,0,0.0981,0.5,0.5,0,0,0,1,4.1e-6\n\n10,1e-4,1,4.9e-4,2.5e-7,0.0981,0.49,0.49,1.5,1.5,2,1,4.2e-6\n");
        let rows = parse_stats(&text, Path::new("stats.csv")).unwrap();
        assert_eq!(rows.len(), 2);
        let r = &rows[1];
        assert_eq!((r.step, r.n_particles, r.contacts, r.wall_contacts), (10, 1, 2, 1));
        assert_eq!(r.time, 1e-4);
        assert_eq!(r.kinetic_rotational, 2.5e-7);
        assert_eq!(r.mean_speed, 0.49);
        assert_eq!(r.mean_angular_speed, 1.5);
        assert_eq!(r.max_overlap, 4.2e-6);
        // Columns are found by name: reordering them gives the same rows.
        let swapped = text
            .replacen("step,time", "time,step", 1)
            .lines()
            .enumerate()
            .map(|(i, l)| {
                if i == 0 || l.is_empty() {
                    l.to_string()
                } else {
                    let mut f: Vec<&str> = l.split(',').collect();
                    f.swap(0, 1);
                    f.join(",")
                }
            })
            .collect::<Vec<_>>()
            .join("\n");
        assert_eq!(parse_stats(&swapped, Path::new("s")).unwrap(), rows);
    }

    #[test]
    fn malformed_files_name_the_line() {
        let p = Path::new("run/stats.csv");
        let bad = format!("{HEADER}\n0,0,1,0,0,0,0,0,0,0,0,0,0\n10,0.1,1,x,0,0,0,0,0,0,0,0,0\n");
        let e = parse_stats(&bad, p).unwrap_err().to_string();
        assert!(e.contains("line 3") && e.contains("kinetic_translational") && e.contains("`x`"), "{e}");
        let short = format!("{HEADER}\n0,0,1\n");
        let e = parse_stats(&short, p).unwrap_err().to_string();
        assert!(e.contains("line 2") && e.contains("3 fields") && e.contains("13"), "{e}");
        let e = parse_stats("step,time\n0,0\n", p).unwrap_err().to_string();
        assert!(e.contains("line 1") && e.contains("n_particles"), "{e}");
        let e = parse_stats(&format!("{HEADER}\n"), p).unwrap_err().to_string();
        assert!(e.contains("no data rows"), "{e}");
        let back = format!("{HEADER}\n0,0.2,1,0,0,0,0,0,0,0,0,0,0\n10,0.1,1,0,0,0,0,0,0,0,0,0,0\n");
        assert!(parse_stats(&back, p).unwrap_err().to_string().contains("line 3"));
        let neg = format!("{HEADER}\n0,0,1,0,0,0,0,0,0,0,-1,0,0\n");
        assert!(parse_stats(&neg, p).unwrap_err().to_string().contains("contacts"));
        let dir = std::env::temp_dir().join(format!("grains-plot-missing-{}", std::process::id()));
        let e = run(&PlotArgs { dir: dir.clone(), width: 960, height: 600, velocity: false, log_energy: false })
            .unwrap_err();
        assert!(matches!(e, PostError::Missing { .. }), "{e}");
    }

    /// Rows and columns of the plot-area frame, found in the image alone: the only black lines
    /// longer than half the image.
    fn find_frame(rgb: &[u8], w: usize, h: usize) -> (usize, usize, usize, usize) {
        let black = |x: usize, y: usize| rgb[(y * w + x) * 3..(y * w + x) * 3 + 3] == [0, 0, 0];
        let rows: Vec<usize> = (0..h).filter(|&y| (0..w).filter(|&x| black(x, y)).count() > w / 2).collect();
        let cols: Vec<usize> = (0..w).filter(|&x| (0..h).filter(|&y| black(x, y)).count() > h / 2).collect();
        assert!(rows.len() >= 2 && cols.len() >= 2, "frame not found: rows {rows:?} cols {cols:?}");
        (cols[0], *cols.last().unwrap(), rows[0], *rows.last().unwrap())
    }

    /// Mean row of the pixels of `colour` (within 40 per channel) in column `x`.
    fn curve_y(rgb: &[u8], w: usize, h: usize, x: usize, c: RGBColor) -> Option<f64> {
        let ys: Vec<usize> = (0..h)
            .filter(|&y| {
                let p = &rgb[(y * w + x) * 3..(y * w + x) * 3 + 3];
                (p[0] as i32 - c.0 as i32).abs() < 40
                    && (p[1] as i32 - c.1 as i32).abs() < 40
                    && (p[2] as i32 - c.2 as i32).abs() < 40
            })
            .collect();
        (!ys.is_empty()).then(|| ys.iter().sum::<usize>() as f64 / ys.len() as f64)
    }

    #[test]
    fn velocity_curve_lands_where_the_axes_say() {
        let rows = parse_stats(&synthetic(301), Path::new("s")).unwrap();
        let style = Style { width: 800, height: 500, log_energy: false };
        let rgb = render_rgb(Plot::Velocity, &rows, &style).unwrap();
        let (w, h) = (800usize, 500usize);
        assert_eq!(rgb.len(), w * h * 3);
        let png = encode_png(rgb.clone(), 800, 500).unwrap();
        // PNG spec: 8-byte signature, then IHDR with big-endian width and height.
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        assert_eq!(u32::from_be_bytes(png[16..20].try_into().unwrap()), 800);
        assert_eq!(u32::from_be_bytes(png[20..24].try_into().unwrap()), 500);

        let (x0, x1, y0, y1) = find_frame(&rgb, w, h);
        // A sensible layout: the plot area takes most of the image, inside its borders.
        assert!(x0 > 40 && x1 < w - 40 && y0 > 20 && y1 < h - 30 && x1 - x0 > w / 2 && y1 - y0 > h / 2);
        // Something is drawn inside (curves, grid), and text outside (labels use the embedded font).
        let nonbg_outside = (0..h)
            .flat_map(|y| (0..x0.saturating_sub(2)).map(move |x| (x, y)))
            .filter(|&(x, y)| rgb[(y * w + x) * 3..(y * w + x) * 3 + 3] != [255, 255, 255])
            .count();
        assert!(nonbg_outside > 200, "no axis text left of the plot area ({nonbg_outside} px)");

        // Axis mapping predicted by hand: x from 0 to 0.3 s; left axis 0 to 1.1 × 0.5 m/s; right
        // axis 0 to 1.1 × 30 rad/s. Check |v| at t = 0.1 s (0.3 m/s) and |ω| at t = 0.2 s (20 rad/s).
        let px = |t: f64| x0 as f64 + t / 0.3 * (x1 - x0) as f64;
        let py = |frac: f64| y1 as f64 - frac * (y1 - y0) as f64;
        let x = px(0.1).round() as usize;
        let got = curve_y(&rgb, w, h, x, COLOUR_1).expect("translational curve in column");
        let want = py(0.3 / 0.55);
        assert!((got - want).abs() <= 2.5, "|v| at t=0.1 s: pixel row {got}, expected {want}");
        let x = px(0.2).round() as usize;
        let got = curve_y(&rgb, w, h, x, COLOUR_2).expect("rotational curve in column");
        let want = py(20.0 / 33.0);
        assert!((got - want).abs() <= 2.5, "|ω| at t=0.2 s: pixel row {got}, expected {want}");
        // |v| = 0 after 0.25 s: the curve lies on the bottom of the plot area.
        let got = curve_y(&rgb, w, h, px(0.28).round() as usize, COLOUR_1).unwrap();
        assert!((got - y1 as f64).abs() <= 2.5, "|v| at rest at row {got}, bottom {y1}");
    }

    #[test]
    fn all_plots_written_as_png_and_svg() {
        let dir = std::env::temp_dir().join(format!("grains-plot-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("stats.csv"), synthetic(31)).unwrap();
        run(&PlotArgs { dir: dir.clone(), width: 640, height: 400, velocity: false, log_energy: true }).unwrap();
        for stem in ["velocity", "energy", "contacts"] {
            let img = image::open(dir.join("plots").join(format!("{stem}.png"))).unwrap().to_rgb8();
            assert_eq!(img.dimensions(), (640, 400));
            let svg = std::fs::read_to_string(dir.join("plots").join(format!("{stem}.svg"))).unwrap();
            assert!(svg.starts_with("<svg") && svg.contains("width=\"640\"") && svg.contains("time (s)"), "{stem}.svg");
            // Plot area: its centre region holds curve or grid pixels.
            let coloured = img.pixels().filter(|p| p.0 != [255, 255, 255]).count();
            assert!(coloured > 1000, "{stem}.png nearly blank ({coloured} px)");
        }
        // Contacts: the wall-contact curve (1 throughout, axis 0..1.1) runs at 1/1.1 of the height.
        let img = image::open(dir.join("plots/contacts.png")).unwrap().to_rgb8();
        let (w, h) = (640usize, 400usize);
        let rgb = img.into_raw();
        let (x0, x1, y0, y1) = find_frame(&rgb, w, h);
        let got = curve_y(&rgb, w, h, (x0 + x1) / 2, COLOUR_2).unwrap();
        let want = y1 as f64 - (1.0 / 1.1) * (y1 - y0) as f64;
        assert!((got - want).abs() <= 2.5, "wall contacts at row {got}, expected {want}");
        // Many particles: no velocity plot unless asked.
        let many = synthetic(5).replace(",1,", ",50,");
        let rows = parse_stats(&many, Path::new("s")).unwrap();
        assert_eq!(plots_for(&rows, false), vec![Plot::Energy, Plot::Contacts]);
        assert_eq!(plots_for(&rows, true).len(), 3);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
