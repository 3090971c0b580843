//! PNG figures of `chaoslab experiment`, in the manner of the paper's: visit-ratio bars of the
//! behaviour classes per condition (Figs. 6, 11), sorted exploration times (Fig. 10), sorted
//! hold times (Fig. 15), phase-difference traces of one run from the analytic signal (Figs. 11,
//! 13) and speed traces (Figs. 13, 15). Drawn with plotters into an RGB buffer, text laid out
//! by [`super::figure_backend`] with egui's bundled Ubuntu-Light font (no system fonts needed),
//! written by `png`.

use std::path::Path;
use std::sync::OnceLock;

use anyhow::{Context, Result};
use plotters::prelude::*;

use super::figure_backend::FigureBackend;
use crate::analysis::classify::Behaviour;

/// Figure size in pixels.
pub const FIG_SIZE_PX: (u32, u32) = (960, 540);

/// One colour per condition, in the order the experiment lists them.
pub const CONDITION_COLOURS: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
];

/// Colours of the phase differences 1–2, 1–3, 1–4.
pub const PHASE_COLOURS: [RGBColor; 3] = [
    RGBColor(230, 120, 0),
    RGBColor(0, 140, 200),
    RGBColor(120, 120, 120),
];

const FONT: &str = "sans-serif";

fn font_ready() -> Result<()> {
    static DONE: OnceLock<bool> = OnceLock::new();
    let ok = *DONE.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, epaint_default_fonts::UBUNTU_LIGHT)
            .is_ok()
    });
    anyhow::ensure!(ok, "the bundled figure font could not be loaded");
    Ok(())
}

fn colour(list: &[RGBColor], i: usize) -> RGBColor {
    list[i % list.len()]
}

/// Draws into a fresh white RGB buffer and writes it to `path` as PNG.
fn draw_png(path: &Path, draw: impl FnOnce(&Area<'_>) -> Result<()>) -> Result<()> {
    font_ready()?;
    let (w, h) = FIG_SIZE_PX;
    let mut rgb = vec![255u8; (w * h * 3) as usize];
    {
        let root = FigureBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        draw(&root)?;
        root.present()
            .map_err(|e| anyhow::anyhow!("drawing {}: {e}", path.display()))?;
    }
    let file = std::fs::File::create(path)
        .with_context(|| format!("cannot write `{}`", path.display()))?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.write_header()?.write_image_data(&rgb)?;
    Ok(())
}

fn plot_err<E: std::fmt::Display>(e: E) -> anyhow::Error {
    anyhow::anyhow!("figure: {e}")
}

type Area<'b> = DrawingArea<FigureBackend<'b>, plotters::coord::Shift>;
type Chart<'a, 'b> = ChartContext<
    'a,
    FigureBackend<'b>,
    plotters::coord::cartesian::Cartesian2d<
        plotters::coord::types::RangedCoordf64,
        plotters::coord::types::RangedCoordf64,
    >,
>;

/// A titled chart over `x` × `y` with room for the axis labels.
fn new_chart<'a, 'b>(
    root: &'a Area<'b>,
    title: &str,
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
    y_label_px: u32,
) -> Result<Chart<'a, 'b>> {
    ChartBuilder::on(root)
        .caption(title, (FONT, 22))
        .margin(16)
        .x_label_area_size(40)
        .y_label_area_size(y_label_px)
        .build_cartesian_2d(x, y)
        .map_err(plot_err)
}

/// Draws the grid and axes of a chart over cycles (whole-number x labels).
fn cycle_axes<'a, 'b: 'a>(chart: &mut Chart<'a, 'b>, y_desc: &str) -> Result<()> {
    chart
        .configure_mesh()
        .x_desc("cycle")
        .y_desc(y_desc)
        .x_label_formatter(&|x| format!("{x:.0}"))
        .label_style((FONT, 16))
        .draw()
        .map_err(plot_err)
}

/// Draws the legend of the labelled series at `at`.
fn legend<'a, 'b: 'a>(chart: &mut Chart<'a, 'b>, at: SeriesLabelPosition) -> Result<()> {
    chart
        .configure_series_labels()
        .position(at)
        .label_font((FONT, 16))
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .draw()
        .map_err(plot_err)
}

/// A legend swatch for a line of colour `c`.
fn line_swatch(c: RGBColor) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
}

/// A vertical black line at `cycle` from 0 to `top`, labelled as the damage.
fn mark_damage<'a, 'b: 'a>(chart: &mut Chart<'a, 'b>, cycle: f64, top: f64) -> Result<()> {
    chart
        .draw_series(LineSeries::new(
            vec![(cycle, 0.0), (cycle, top)],
            BLACK.stroke_width(2),
        ))
        .map_err(plot_err)?
        .label(format!("damage (cycle {cycle:.0})"))
        .legend(line_swatch(BLACK));
    Ok(())
}

/// Visit-ratio bars: for each condition (name, runs per behaviour class in
/// [`Behaviour::ALL`] order), the share of its runs in each class.
pub fn behaviour_bars(path: &Path, title: &str, conditions: &[(String, [usize; 7])]) -> Result<()> {
    draw_png(path, |root| {
        // Headroom above the tallest possible bar (a share of 1) for the legend's rows, so it
        // never covers a bar.
        let top = 1.08 + 0.09 * conditions.len().max(1) as f64;
        let mut chart = new_chart(root, title, -0.5f64..6.5f64, 0f64..top, 56)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(7)
            .y_label_formatter(&|y| {
                if *y <= 1.0 + 1e-9 {
                    format!("{y:.1}")
                } else {
                    String::new()
                }
            })
            .x_label_formatter(&|x| {
                let i = x.round();
                if (x - i).abs() < 1e-6 && (0.0..7.0).contains(&i) {
                    Behaviour::ALL[i as usize].label().to_string()
                } else {
                    String::new()
                }
            })
            .y_desc("visit ratio (share of runs)")
            .label_style((FONT, 16))
            .draw()
            .map_err(plot_err)?;
        let k = conditions.len().max(1) as f64;
        let width = 0.8 / k;
        for (ci, (name, counts)) in conditions.iter().enumerate() {
            let n = counts.iter().sum::<usize>().max(1) as f64;
            let c = colour(&CONDITION_COLOURS, ci);
            chart
                .draw_series(counts.iter().enumerate().map(|(b, &count)| {
                    let x0 = b as f64 - 0.4 + ci as f64 * width;
                    Rectangle::new(
                        [(x0, 0.0), (x0 + width * 0.9, count as f64 / n)],
                        c.filled(),
                    )
                }))
                .map_err(plot_err)?
                .label(format!("{name} ({} runs)", n as usize))
                .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 14, y + 6)], c.filled()));
        }
        legend(&mut chart, SeriesLabelPosition::UpperRight)
    })
}

/// One condition's runs for [`sorted_times`]: its name and, per run, the time (`None`: it never
/// happened) and whether the run ended first (censored).
pub type TimesOfRuns = (String, Vec<(Option<f64>, bool)>);

/// Sorted times per condition (Fig. 10's exploration times, Fig. 15's hold times): each run's
/// value, ascending, against its rank; `None` (never happened within the run) is drawn at `cap`
/// as a hollow marker, and a censored value (the run ended first) too. The legend counts the
/// runs with a value that is not censored as `done_label`, e.g. "settled".
pub fn sorted_times(
    path: &Path,
    title: &str,
    y_desc: &str,
    series: &[TimesOfRuns],
    cap: f64,
    done_label: &str,
) -> Result<()> {
    draw_png(path, |root| {
        let runs = series.iter().map(|s| s.1.len()).max().unwrap_or(1).max(1);
        let mut chart = new_chart(
            root,
            title,
            0f64..(runs as f64 + 1.0),
            0f64..(cap * 1.05),
            64,
        )?;
        chart
            .configure_mesh()
            .x_desc("run, sorted")
            .y_desc(y_desc)
            .x_label_formatter(&|x| format!("{x:.0}"))
            .y_label_formatter(&|y| format!("{y:.0}"))
            .label_style((FONT, 16))
            .draw()
            .map_err(plot_err)?;
        for (ci, (name, values)) in series.iter().enumerate() {
            let c = colour(&CONDITION_COLOURS, ci);
            let mut v: Vec<(f64, bool)> = values
                .iter()
                .map(|&(t, censored)| match t {
                    Some(t) => (t.min(cap), censored),
                    None => (cap, true),
                })
                .collect();
            v.sort_by(|a, b| a.0.total_cmp(&b.0));
            let pts: Vec<(f64, f64)> = v
                .iter()
                .enumerate()
                .map(|(i, &(t, _))| (i as f64 + 1.0, t))
                .collect();
            let done = v.iter().filter(|p| !p.1).count();
            chart
                .draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))
                .map_err(plot_err)?
                .label(format!("{name}: {done} of {} {done_label}", v.len()))
                .legend(line_swatch(c));
            chart
                .draw_series(pts.iter().zip(v.iter()).map(|(&p, &(_, open))| {
                    if open {
                        Circle::new(p, 5, c.stroke_width(2))
                    } else {
                        Circle::new(p, 4, c.filled())
                    }
                }))
                .map_err(plot_err)?;
        }
        legend(&mut chart, SeriesLabelPosition::UpperLeft)
    })
}

/// One run's recorded joint angles, sampled a fixed number of times per cycle, and its μ and
/// speed per whole cycle.
#[derive(Debug, Clone, Default)]
pub struct RunTrace {
    /// Samples of the joint angles per cycle.
    pub samples_per_cycle: usize,
    /// Joint angles of limbs 1–4 (rad), `samples_per_cycle` per cycle.
    pub theta_rad: Vec<[f64; 4]>,
    /// μ_eff at the end of each whole cycle.
    pub mu_per_cycle: Vec<f64>,
    /// Net COM displacement within each whole cycle, divided by the cycle (m/s).
    pub speed_mps_per_cycle: Vec<f64>,
}

impl RunTrace {
    /// The phase differences of limbs 2, 3, 4 against limb 1 (units of π, 0…2) per whole cycle
    /// ([`crate::analysis::phase::phase_diffs_pi_per_window`]).
    pub fn phase_diffs_pi_per_cycle(&self) -> Vec<[f64; 3]> {
        crate::analysis::phase::phase_diffs_pi_per_window(&self.theta_rad, self.samples_per_cycle)
    }
}

/// Phase-difference trace of one run (the paper's Figs. 11 and 13): the three differences per
/// cycle as dots, cycles with μ = 0 shaded, an optional marked cycle (the damage).
pub fn phase_trace(
    path: &Path,
    title: &str,
    trace: &RunTrace,
    mark_cycle: Option<f64>,
) -> Result<()> {
    let diffs = trace.phase_diffs_pi_per_cycle();
    draw_png(path, |root| {
        let cycles = diffs.len().max(1) as f64;
        let mut chart = new_chart(root, title, 0f64..cycles, 0f64..2f64, 56)?;
        cycle_axes(&mut chart, "phase difference (× π)")?;
        let shade = RGBColor(225, 240, 225);
        chart
            .draw_series(
                trace
                    .mu_per_cycle
                    .iter()
                    .enumerate()
                    .filter(|(_, &mu)| mu == 0.0)
                    .map(|(c, _)| {
                        Rectangle::new([(c as f64, 0.0), (c as f64 + 1.0, 2.0)], shade.filled())
                    }),
            )
            .map_err(plot_err)?
            .label("μ = 0 (no search)")
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 14, y + 6)], shade.filled()));
        for (j, name) in ["1–2", "1–3", "1–4"].iter().enumerate() {
            let c = colour(&PHASE_COLOURS, j);
            chart
                .draw_series(
                    diffs
                        .iter()
                        .enumerate()
                        .map(|(i, d)| Circle::new((i as f64 + 0.5, d[j]), 2, c.filled())),
                )
                .map_err(plot_err)?
                .label(format!("limbs {name}"))
                .legend(move |(x, y)| Circle::new((x + 7, y), 4, c.filled()));
        }
        if let Some(m) = mark_cycle {
            mark_damage(&mut chart, m, 2.0)?;
        }
        legend(&mut chart, SeriesLabelPosition::LowerRight)
    })
}

/// Speed over cycles of one run per condition (10-cycle means), with an optional marked cycle.
pub fn speed_traces(
    path: &Path,
    title: &str,
    traces: &[(String, RunTrace)],
    mark_cycle: Option<f64>,
) -> Result<()> {
    const WINDOW: usize = 10;
    let lines: Vec<(String, Vec<(f64, f64)>)> = traces
        .iter()
        .map(|(name, t)| {
            let pts = t
                .speed_mps_per_cycle
                .chunks(WINDOW)
                .enumerate()
                .map(|(i, w)| {
                    (
                        (i * WINDOW) as f64 + 0.5 * w.len() as f64,
                        w.iter().sum::<f64>() / w.len() as f64,
                    )
                })
                .collect();
            (name.clone(), pts)
        })
        .collect();
    let cycles = lines
        .iter()
        .flat_map(|l| l.1.last().map(|p| p.0))
        .fold(1.0f64, f64::max);
    let top = lines
        .iter()
        .flat_map(|l| l.1.iter().map(|p| p.1))
        .fold(1e-3f64, f64::max);
    draw_png(path, |root| {
        let mut chart = new_chart(root, title, 0f64..cycles, 0f64..(top * 1.1), 72)?;
        cycle_axes(&mut chart, "speed, 10-cycle mean (m/s)")?;
        for (ci, (name, pts)) in lines.iter().enumerate() {
            let c = colour(&CONDITION_COLOURS, ci);
            chart
                .draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))
                .map_err(plot_err)?
                .label(name.as_str())
                .legend(line_swatch(c));
        }
        if let Some(m) = mark_cycle {
            mark_damage(&mut chart, m, top * 1.1)?;
        }
        legend(&mut chart, SeriesLabelPosition::UpperLeft)
    })
}

/// A colour of the viridis map for `t` in [0, 1] (linear between five of its anchors).
fn viridis(t: f64) -> RGBColor {
    const ANCHORS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * (ANCHORS.len() - 1) as f64;
    let i = (x.floor() as usize).min(ANCHORS.len() - 2);
    let f = x - i as f64;
    let (a, b) = (ANCHORS[i], ANCHORS[i + 1]);
    let mix = |p: f64, q: f64| (p + (q - p) * f).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// A heat map of a two-key sweep: `cells[i][j]` is the value at the `i`-th value of `y` and the
/// `j`-th of `x` (None: no runs, drawn grey), coloured on viridis from the smallest to the
/// largest value and written in each cell with `digits` decimals.
pub fn heat_map(
    path: &Path,
    title: &str,
    x: (&str, &[String]),
    y: (&str, &[String]),
    cells: &[Vec<Option<f64>>],
    digits: usize,
) -> Result<()> {
    let (nx, ny) = (x.1.len(), y.1.len());
    let values: Vec<f64> = cells.iter().flatten().flatten().copied().collect();
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let scale = |v: f64| if hi > lo { (v - lo) / (hi - lo) } else { 0.5 };
    draw_png(path, |root| {
        root.fill(&WHITE).map_err(plot_err)?;
        let (root, bar) = root.split_horizontally(FIG_SIZE_PX.0 - COLOUR_BAR_PX);
        let root = &root;
        let mut chart = ChartBuilder::on(root)
            .caption(title, (FONT, 22))
            .margin(16)
            .margin_left(24)
            .x_label_area_size(56)
            .y_label_area_size(110)
            .build_cartesian_2d(0.0..nx as f64, 0.0..ny as f64)
            .map_err(plot_err)?;
        // The axes carry the grid values at the cells' centres, drawn here (a mesh's own
        // labels fall on round numbers, not on cells).
        chart
            .configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .disable_y_axis()
            .draw()
            .map_err(plot_err)?;
        fn centred(ink: &'static RGBColor, size: u32) -> TextStyle<'static> {
            TextStyle::from((FONT, size).into_font()).color(ink).pos(
                plotters::style::text_anchor::Pos::new(
                    plotters::style::text_anchor::HPos::Center,
                    plotters::style::text_anchor::VPos::Center,
                ),
            )
        }
        for (i, row) in cells.iter().enumerate() {
            for (j, v) in row.iter().enumerate() {
                let (i, j) = (i as f64, j as f64);
                let fill = v.map_or(RGBColor(200, 200, 200), |v| viridis(scale(v)));
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(j, i), (j + 1.0, i + 1.0)],
                        fill.filled(),
                    )))
                    .map_err(plot_err)?;
                let text = v.map_or("—".to_string(), |v| format!("{v:.digits$}"));
                let ink: &'static RGBColor = if v.is_some_and(|v| scale(v) < 0.6) {
                    &WHITE
                } else {
                    &BLACK
                };
                chart
                    .draw_series(std::iter::once(Text::new(
                        text,
                        (j + 0.5, i + 0.5),
                        centred(ink, 18),
                    )))
                    .map_err(plot_err)?;
            }
        }
        let (x0, y0) = chart.backend_coord(&(0.0, 0.0));
        let (x1, y1) = chart.backend_coord(&(nx as f64, ny as f64));
        for (j, name) in x.1.iter().enumerate() {
            let (px, _) = chart.backend_coord(&(j as f64 + 0.5, 0.0));
            root.draw(&Text::new(name.clone(), (px, y0 + 14), centred(&BLACK, 16)))
                .map_err(plot_err)?;
        }
        for (i, name) in y.1.iter().enumerate() {
            let (_, py) = chart.backend_coord(&(0.0, i as f64 + 0.5));
            root.draw(&Text::new(name.clone(), (x0 - 40, py), centred(&BLACK, 16)))
                .map_err(plot_err)?;
        }
        root.draw(&Text::new(
            x.0.to_string(),
            ((x0 + x1) / 2, y0 + 40),
            centred(&BLACK, 16),
        ))
        .map_err(plot_err)?;
        root.draw(&Text::new(
            y.0.to_string(),
            (x0 - 40, y1 - 20),
            centred(&BLACK, 16),
        ))
        .map_err(plot_err)?;
        if lo <= hi {
            colour_bar(&bar, (y1, y0), (lo, hi), digits)?;
        }
        Ok(())
    })
}

/// Width of a heat map's colour bar column (bar, ticks and labels), pixels.
const COLOUR_BAR_PX: u32 = 120;

/// A heat map's colour bar in `area` between the pixel rows `top` and `bottom` (those of the
/// map's cells): viridis from `range.0` (bottom) to `range.1` (top), with the two ends and the
/// middle labelled with `digits` decimals; one value (every cell equal) is one swatch.
fn colour_bar(
    area: &Area<'_>,
    (top, bottom): (i32, i32),
    range: (f64, f64),
    digits: usize,
) -> Result<()> {
    let (lo, hi) = range;
    let (x0, x1) = (12, 36);
    let label = |v: f64, y: i32| -> Result<()> {
        area.draw(&PathElement::new(vec![(x1, y), (x1 + 5, y)], BLACK))
            .map_err(plot_err)?;
        area.draw(&Text::new(
            format!("{v:.digits$}"),
            (x1 + 9, y),
            TextStyle::from((FONT, 15).into_font()).pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Left,
                plotters::style::text_anchor::VPos::Center,
            )),
        ))
        .map_err(plot_err)
    };
    if hi > lo {
        let rows = (bottom - top).max(1);
        for r in 0..rows {
            let t = 1.0 - (f64::from(r) + 0.5) / f64::from(rows);
            area.draw(&Rectangle::new(
                [(x0, top + r), (x1, top + r + 1)],
                viridis(t).filled(),
            ))
            .map_err(plot_err)?;
        }
        area.draw(&Rectangle::new([(x0, top), (x1, bottom)], BLACK))
            .map_err(plot_err)?;
        label(hi, top)?;
        label(0.5 * (lo + hi), (top + bottom) / 2)?;
        label(lo, bottom)?;
    } else {
        let mid = (top + bottom) / 2;
        area.draw(&Rectangle::new(
            [(x0, mid - 12), (x1, mid + 12)],
            viridis(0.5).filled(),
        ))
        .map_err(plot_err)?;
        label(lo, mid)?;
    }
    Ok(())
}

/// A one-key sweep's figure: the median of a quantity at each value of the key with its 95 %
/// interval as whiskers (`None`: no value there, left out). The key's values are placed by
/// their numbers when every one is a number, else evenly in their order.
pub fn line_chart(
    path: &Path,
    title: &str,
    key: &str,
    values: &[String],
    points: &[Option<(f64, f64, f64)>],
    y_desc: &str,
) -> Result<()> {
    let numbers: Option<Vec<f64>> = values
        .iter()
        .map(|v| v.trim().parse::<f64>().ok())
        .collect();
    let numbers = numbers.filter(|n| n.iter().all(|v| v.is_finite()));
    let xs: Vec<f64> = numbers
        .clone()
        .unwrap_or_else(|| (0..values.len()).map(|i| i as f64).collect());
    let (xlo, xhi) = xs
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    let pad = if xhi > xlo { 0.05 * (xhi - xlo) } else { 0.5 };
    let present: Vec<(f64, (f64, f64, f64))> = xs
        .iter()
        .zip(points)
        .filter_map(|(&x, p)| p.map(|p| (x, p)))
        .collect();
    let (ylo, yhi) = present
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (_, p)| {
            (a.min(p.1).min(p.0), b.max(p.2).max(p.0))
        });
    let (ylo, yhi) = if present.is_empty() {
        (0.0, 1.0)
    } else if yhi > ylo {
        (ylo.min(0.0), yhi + 0.1 * (yhi - ylo.min(0.0)))
    } else {
        (ylo.min(0.0), ylo.abs().max(1e-3) * 1.5)
    };
    draw_png(path, |root| {
        root.fill(&WHITE).map_err(plot_err)?;
        let mut chart = new_chart(root, title, (xlo - pad)..(xhi + pad), ylo..yhi, 80)?;
        let categorical = numbers.is_none();
        let formatter = |x: &f64| -> String {
            if categorical {
                let i = x.round();
                if (x - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < values.len() {
                    values[i as usize].clone()
                } else {
                    String::new()
                }
            } else {
                // As many decimals as a tenth of the range needs (no float noise).
                let step = (((xhi - xlo).abs() + 2.0 * pad) / 10.0).max(1e-12);
                let d = (-step.log10()).ceil().clamp(0.0, 12.0) as usize;
                format!("{x:.d$}")
            }
        };
        let mut mesh = chart.configure_mesh();
        mesh.x_desc(key)
            .y_desc(y_desc)
            .x_label_formatter(&formatter)
            .label_style((FONT, 16));
        if categorical {
            mesh.x_labels(values.len().max(2));
        }
        mesh.draw().map_err(plot_err)?;
        let c = colour(&CONDITION_COLOURS, 0);
        chart
            .draw_series(LineSeries::new(
                present.iter().map(|(x, p)| (*x, p.0)),
                c.stroke_width(2),
            ))
            .map_err(plot_err)?;
        chart
            .draw_series(
                present
                    .iter()
                    .map(|(x, p)| ErrorBar::new_vertical(*x, p.1, p.0, p.2, c.filled(), 10)),
            )
            .map_err(plot_err)?
            .label("median, 95 % interval")
            .legend(line_swatch(c));
        legend(&mut chart, SeriesLabelPosition::UpperRight)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read_rgb(path: &Path) -> (u32, u32, Vec<u8>) {
        let dec = png::Decoder::new(std::io::BufReader::new(
            std::fs::File::open(path).expect("figure written"),
        ));
        let mut reader = dec.read_info().expect("a PNG");
        let mut buf = vec![0; reader.output_buffer_size().expect("size")];
        let info = reader.next_frame(&mut buf).expect("one frame");
        assert_eq!(info.color_type, png::ColorType::Rgb);
        (info.width, info.height, buf)
    }

    /// Pixels of exactly colour `c` per image column.
    fn column_counts(img: &(u32, u32, Vec<u8>), c: RGBColor) -> Vec<usize> {
        let (w, h, px) = img;
        (0..*w)
            .map(|x| {
                (0..*h)
                    .filter(|&y| {
                        let i = 3 * (y * w + x) as usize;
                        px[i..i + 3] == [c.0, c.1, c.2]
                    })
                    .count()
            })
            .collect()
    }

    #[test]
    fn visit_ratio_bars_are_as_tall_as_the_shares() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("bars.png");
        // Condition A: 3 ST, 1 BA of 4 runs; B: 4 ST of 4.
        let a = [3, 0, 0, 0, 0, 1, 0];
        let b = [4, 0, 0, 0, 0, 0, 0];
        behaviour_bars(&path, "test", &[("A".into(), a), ("B".into(), b)]).expect("drawn");
        let img = read_rgb(&path);
        assert_eq!((img.0, img.1), FIG_SIZE_PX);
        let ca = column_counts(&img, CONDITION_COLOURS[0]);
        let cb = column_counts(&img, CONDITION_COLOURS[1]);
        // Bar heights: the tallest column of each colour left of the middle (the ST group) and,
        // for A, in the BA group (x > 2/3 of the width).
        let (w, _) = FIG_SIZE_PX;
        let third = (w / 3) as usize;
        let st_a = *ca[..third].iter().max().expect("columns") as f64;
        let st_b = *cb[..third].iter().max().expect("columns") as f64;
        let ba_a = *ca[2 * third..].iter().max().expect("columns") as f64;
        assert!(st_b > 100.0, "B's ST bar is drawn: {st_b} px");
        assert!(
            (st_a / st_b - 0.75).abs() < 0.03,
            "ST bars 3/4 : 4/4, got {st_a}/{st_b}"
        );
        assert!(
            (ba_a / st_b - 0.25).abs() < 0.03,
            "BA bar 1/4, got {ba_a}/{st_b}"
        );
        // B has no BA runs: no B-coloured bar there (the legend box sits top right, so count
        // only columns with a tall run of the colour).
        assert!(cb[2 * third..].iter().all(|&n| n < 20), "no BA bar for B");
        // Text is drawn (dark pixels in the caption strip at the top).
        let (w, _, px) = &img;
        let dark = (0..40u32)
            .flat_map(|y| (0..*w).map(move |x| 3 * (y * w + x) as usize))
            .filter(|&i| px[i] < 100 && px[i + 1] < 100 && px[i + 2] < 100)
            .count();
        assert!(dark > 30, "caption text drawn: {dark} dark pixels");
    }

    #[test]
    fn phase_trace_recovers_prescribed_lags() {
        // Limbs lag limb 1 by 0.5π, π, 1.5π; 16 samples per cycle, 200 cycles.
        let m = 16;
        let lags = [0.0, 0.5, 1.0, 1.5];
        let theta: Vec<[f64; 4]> = (0..200 * m)
            .map(|i| {
                let t = i as f64 / m as f64;
                std::array::from_fn(|k| {
                    (std::f64::consts::TAU * t - lags[k] * std::f64::consts::PI).sin()
                })
            })
            .collect();
        let trace = RunTrace {
            samples_per_cycle: m,
            theta_rad: theta,
            mu_per_cycle: vec![0.0; 200],
            speed_mps_per_cycle: vec![0.01; 200],
        };
        let d = trace.phase_diffs_pi_per_cycle();
        assert_eq!(d.len(), 200);
        for row in &d[10..190] {
            for j in 0..3 {
                assert!((row[j] - lags[j + 1]).abs() < 0.02, "{row:?}");
            }
        }
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("phase.png");
        phase_trace(&path, "test", &trace, Some(100.0)).expect("drawn");
        let img = read_rgb(&path);
        // The three differences are drawn as horizontal bands of their colours.
        for c in PHASE_COLOURS {
            let n: usize = column_counts(&img, c).iter().sum();
            assert!(n > 500, "colour {c:?}: {n} px");
        }
    }
}
