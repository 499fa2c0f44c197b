//! Scatter plots drawn with plotters into an RGB buffer and encoded as PNG.

use crate::error::CliError;
use crate::figure::{Axis, Chart, Mark, Ramp, Scale};
use plotters::prelude::*;
use plotters::style::register_font;
use samplekit::PointSet;
use std::path::Path;
use std::sync::Once;

static FONT: &[u8] = include_bytes!("../assets/DejaVuSansMono.ttf");
static REGISTER: Once = Once::new();

fn fonts() {
    REGISTER.call_once(|| {
        // The embedded font is valid; if registration failed, text would be skipped.
        let _ = register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// Encodes an RGB8 buffer as PNG, atomically.
pub fn write_png(path: &Path, rgb: &[u8], w: u32, h: u32) -> Result<(), CliError> {
    crate::imageio::encode_png(path, w, h, 3, rgb, samplekit::image::Depth::Eight)
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

fn draw_err(e: &dyn std::fmt::Display) -> String {
    format!("cannot draw the plot: {e}")
}

/// Dots in the unit square of `area`, with a title and axis names.
fn unit_scatter(
    area: &Area,
    title: &str,
    labels: (&str, &str),
    pts: impl Iterator<Item = (f64, f64)>,
    radius: i32,
) -> Result<(), CliError> {
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 17))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(44)
        .build_cartesian_2d(0f64..1f64, 0f64..1f64)
        .map_err(|e| draw_err(&e))?;
    chart
        .configure_mesh()
        .x_desc(labels.0)
        .y_desc(labels.1)
        .disable_mesh()
        .draw()
        .map_err(|e| draw_err(&e))?;
    let color = RGBColor(20, 70, 160);
    chart
        .draw_series(pts.map(|p| Circle::new(p, radius, color.filled())))
        .map_err(|e| draw_err(&e))?;
    Ok(())
}

/// Draws coordinates (cx, cy) of `set` in the unit square with a title.
pub fn scatter(
    path: &Path,
    set: &PointSet,
    cx: usize,
    cy: usize,
    title: &str,
) -> Result<(), CliError> {
    fonts();
    let (w, h) = (640u32, 680u32);
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| draw_err(&e))?;
        let radius = if set.n <= 256 {
            3
        } else if set.n <= 4096 {
            2
        } else {
            1
        };
        let (lx, ly) = (format!("x{cx}"), format!("x{cy}"));
        let pts = (0..set.n).map(|i| (set.row(i)[cx], set.row(i)[cy]));
        unit_scatter(&root, title, (&lx, &ly), pts, radius)?;
        root.present().map_err(|e| draw_err(&e))?;
    }
    write_png(path, &buf, w, h)
}

/// A log-scaled periodogram as an image: log₁₀ P from −1.5 (black) to +1 (white), 1 (white
/// noise) mid-grey; frequency (0, 0) at the centre, fy upwards. Each frequency is drawn as a
/// `scale`×`scale` block.
pub fn periodogram_image(path: &Path, size: usize, values: &[f64]) -> Result<(), CliError> {
    let scale = (512 / size).max(1);
    let side = size * scale;
    let mut rgb = vec![0u8; side * side * 3];
    for fy in 0..size {
        for fx in 0..size {
            let v = values[fy * size + fx].max(1e-300).log10();
            let t = ((v + 1.5) / 2.5).clamp(0.0, 1.0);
            let c = Ramp::Colour.rgb(t);
            for sy in 0..scale {
                // fy grows upwards
                let row = (size - 1 - fy) * scale + sy;
                for sx in 0..scale {
                    let at = (row * side + fx * scale + sx) * 3;
                    rgb[at..at + 3].copy_from_slice(&c);
                }
            }
        }
    }
    write_png(path, &rgb, side as u32, side as u32)
}

/// One square image panel: row-major values (row 0 at the top), mapped from [lo, hi] (of
/// log₁₀ v when `log`) to grey or to the colour ramp.
pub struct Panel<'a> {
    pub values: &'a [f64],
    pub side: usize,
    pub lo: f64,
    pub hi: f64,
    pub log: bool,
    pub colour: bool,
}

/// Panels side by side, each resampled (nearest) to `px` pixels square, 8 px apart, as PNG.
pub fn panels(path: &Path, panels: &[Panel], px: usize) -> Result<(), CliError> {
    let gap = 8;
    let w = panels.len() * px + (panels.len().saturating_sub(1)) * gap;
    let mut rgb = vec![255u8; w * px * 3];
    for (k, p) in panels.iter().enumerate() {
        for y in 0..px {
            let sy = y * p.side / px;
            for x in 0..px {
                let v = p.values[sy * p.side + x * p.side / px];
                let v = if p.log { v.max(1e-300).log10() } else { v };
                let t = ((v - p.lo) / (p.hi - p.lo)).clamp(0.0, 1.0);
                let c = if p.colour { Ramp::Colour } else { Ramp::Grey }.rgb(t);
                let at = (y * w + k * (px + gap) + x) * 3;
                rgb[at..at + 3].copy_from_slice(&c);
            }
        }
    }
    write_png(path, &rgb, w as u32, px as u32)
}

/// One named curve of a line plot.
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
}

const PALETTE: [RGBColor; 12] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(0, 0, 0),
    RGBColor(255, 215, 0),
];

/// A line plot of several series with a legend; `log` draws both axes in log₁₀ scale.
pub fn lines(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    log: bool,
) -> Result<(), CliError> {
    let axis = |l: &str| if log { Axis::log10(l) } else { Axis::linear(l) };
    let mut chart = Chart::new(title, axis(x_label), axis(y_label));
    for s in series {
        chart = chart.line(&s.name, s.points.clone());
    }
    chart_png(path, &chart)
}

/// A tick label of an axis at `v` (in the axis' coordinates).
fn tick_label(scale: Scale, v: f64) -> String {
    let trim = |s: String| {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    };
    match scale {
        Scale::Linear => trim(format!("{v:.3}")),
        Scale::Log2 => trim(format!("{:.3}", 2f64.powf(v))),
        Scale::Log10 => format!("{:.0e}", 10f64.powf(v)),
    }
}

/// Draws the chart's marks onto `chart` (axes `x` and `y` in mapped units): lines and dots in
/// the palette's colours (with legend entries when the chart has a legend), rules and slopes
/// in grey, marks outside an axis's accepted range left out.
fn draw_marks(
    chart: &mut ChartContext<
        '_,
        BitMapBackend<'_>,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    c: &Chart,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Result<(), CliError> {
    let t = |x: f64, y: f64| -> Option<(f64, f64)> {
        (c.x.accepts(x) && c.y.accepts(y)).then(|| (c.x.map(x), c.y.map(y)))
    };
    let grey = RGBColor(120, 120, 120);
    let mut k = 0;
    for m in &c.marks {
        match m {
            Mark::Line { name, points, .. } => {
                let colour = PALETTE[k % PALETTE.len()];
                k += 1;
                let pts: Vec<(f64, f64)> = points.iter().filter_map(|&(x, y)| t(x, y)).collect();
                let s = chart
                    .draw_series(LineSeries::new(pts, colour.stroke_width(2)))
                    .map_err(|e| draw_err(&e))?;
                if c.legend && !name.is_empty() {
                    s.label(name.clone()).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2))
                    });
                }
            }
            Mark::Dots {
                name,
                points,
                radius,
            } => {
                let colour = PALETTE[k % PALETTE.len()];
                k += 1;
                let r = radius.round() as i32;
                let s = chart
                    .draw_series(
                        points
                            .iter()
                            .filter_map(|&(x, y)| t(x, y))
                            .map(|p| Circle::new(p, r, colour.filled())),
                    )
                    .map_err(|e| draw_err(&e))?;
                if c.legend && !name.is_empty() {
                    s.label(name.clone())
                        .legend(move |(x, y)| Circle::new((x + 9, y), r, colour.filled()));
                }
            }
            Mark::VRule { x, .. } if c.x.accepts(*x) => {
                let x = c.x.map(*x);
                chart
                    .draw_series(LineSeries::new(vec![(x, y0), (x, y1)], grey))
                    .map_err(|e| draw_err(&e))?;
            }
            Mark::HRule { y, .. } if c.y.accepts(*y) => {
                let y = c.y.map(*y);
                chart
                    .draw_series(LineSeries::new(vec![(x0, y), (x1, y)], grey))
                    .map_err(|e| draw_err(&e))?;
            }
            Mark::Slope {
                slope,
                through: (xa, ya),
                ..
            } if c.x.accepts(*xa) && c.y.accepts(*ya) => {
                let (ax, ay) = (c.x.map(*xa), c.y.map(*ya));
                let k = crate::figure::slope_in_axes(c, *slope);
                chart
                    .draw_series(LineSeries::new(
                        vec![(ax, ay), (x1, ay + k * (x1 - ax))],
                        grey,
                    ))
                    .map_err(|e| draw_err(&e))?;
            }
            _ => {}
        }
    }
    Ok(())
}

/// A [`Chart`] as a PNG (plotters): its lines, dots, rules and slopes, the legend in the
/// corner. Rasters are drawn only as SVG (the report's figures).
pub fn chart_png(path: &Path, c: &Chart) -> Result<(), CliError> {
    fonts();
    let ((x0, x1), (y0, y1)) = c.ranges();
    let (w, h) = (760u32, 520u32);
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| draw_err(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(&c.title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| draw_err(&e))?;
        let (xs, ys) = (c.x.scale, c.y.scale);
        chart
            .configure_mesh()
            .x_desc(c.x.label.as_str())
            .y_desc(c.y.label.as_str())
            .x_label_formatter(&|v: &f64| tick_label(xs, *v))
            .y_label_formatter(&|v: &f64| tick_label(ys, *v))
            .draw()
            .map_err(|e| draw_err(&e))?;
        draw_marks(&mut chart, c, (x0, x1), (y0, y1))?;
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(|e| draw_err(&e))?;
        root.present().map_err(|e| draw_err(&e))?;
    }
    write_png(path, &buf, w, h)
}

/// Two scatter plots side by side in the unit square: `left` large dots, `right` small ones.
pub fn two_scatters(
    path: &Path,
    left_title: &str,
    left: &[(f64, f64)],
    right_title: &str,
    right: &[(f64, f64)],
) -> Result<(), CliError> {
    fonts();
    let (w, h) = (1200u32, 640u32);
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| draw_err(&e))?;
        let (a, b) = root.split_horizontally(600);
        unit_scatter(&a, left_title, ("u", "v"), left.iter().copied(), 4)?;
        let r = if right.len() > 20000 { 0 } else { 1 };
        unit_scatter(&b, right_title, ("u", "v"), right.iter().copied(), r)?;
        root.present().map_err(|e| draw_err(&e))?;
    }
    write_png(path, &buf, w, h)
}
