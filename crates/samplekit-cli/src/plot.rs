//! Scatter plots drawn with plotters into an RGB buffer and encoded as PNG.

use crate::error::CliError;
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
            let c = colormap(t);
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
                let c = if p.colour {
                    colormap(t)
                } else {
                    [(t * 255.0).round() as u8; 3]
                };
                let at = (y * w + k * (px + gap) + x) * 3;
                rgb[at..at + 3].copy_from_slice(&c);
            }
        }
    }
    write_png(path, &rgb, w as u32, px as u32)
}

/// A perceptually ordered dark-blue → yellow ramp.
fn colormap(t: f64) -> [u8; 3] {
    let stops = [
        (0.0, [10.0, 10.0, 40.0]),
        (0.35, [40.0, 80.0, 160.0]),
        (0.6, [60.0, 170.0, 150.0]),
        (0.8, [190.0, 210.0, 80.0]),
        (1.0, [255.0, 250.0, 200.0]),
    ];
    for w in stops.windows(2) {
        let ((a, ca), (b, cb)) = (w[0], w[1]);
        if t <= b {
            let u = (t - a) / (b - a);
            return [0, 1, 2].map(|k| (ca[k] + u * (cb[k] - ca[k])).round() as u8);
        }
    }
    [255, 250, 200]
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

/// A line plot of several series with a legend; `log` draws both axes in log₂/log₁₀ scale.
pub fn lines(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    log: bool,
) -> Result<(), CliError> {
    fonts();
    let finite: Vec<(f64, f64)> = series
        .iter()
        .flat_map(|s| s.points.iter().copied())
        .filter(|(x, y)| x.is_finite() && y.is_finite() && (!log || (*x > 0.0 && *y > 0.0)))
        .collect();
    if finite.is_empty() {
        return Err(format!("nothing to plot in {}", path.display()).into());
    }
    let tf = |v: f64| if log { v.log10() } else { v };
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in &finite {
        x0 = x0.min(tf(x));
        x1 = x1.max(tf(x));
        y0 = y0.min(tf(y));
        y1 = y1.max(tf(y));
    }
    let pad = |a: f64, b: f64| {
        let p = ((b - a) * 0.05).max(1e-9);
        (a - p, b + p)
    };
    let (x0, x1) = pad(x0, x1);
    let (y0, y1) = pad(y0, y1);
    let (w, h) = (760u32, 520u32);
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        let err = |e: &dyn std::fmt::Display| format!("cannot draw the plot: {e}");
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| err(&e))?;
        let fmt = move |v: &f64| {
            if log {
                format!("{:.3}", 10f64.powf(*v))
                    .trim_end_matches('0')
                    .trim_end_matches('.')
                    .to_string()
            } else {
                format!("{v:.3}")
            }
        };
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .x_label_formatter(&fmt)
            .y_label_formatter(&|v: &f64| {
                if log {
                    format!("{:.0e}", 10f64.powf(*v))
                } else {
                    format!("{v:.2}")
                }
            })
            .draw()
            .map_err(|e| err(&e))?;
        for (k, s) in series.iter().enumerate() {
            let color = PALETTE[k % PALETTE.len()];
            let pts: Vec<(f64, f64)> = s
                .points
                .iter()
                .filter(|(x, y)| x.is_finite() && y.is_finite() && (!log || (*x > 0.0 && *y > 0.0)))
                .map(|&(x, y)| (tf(x), tf(y)))
                .collect();
            chart
                .draw_series(LineSeries::new(pts, color.stroke_width(2)))
                .map_err(|e| err(&e))?
                .label(s.name.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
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
