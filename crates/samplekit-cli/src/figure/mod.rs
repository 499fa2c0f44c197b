//! The report's figures as SVG: a chart is a title, two axes (linear, log₂ or log₁₀ scale)
//! with labelled ticks, marks (lines, dots, reference slopes, vertical and horizontal rules) or
//! a raster shown at an integer scale, a legend outside the data and a colour bar for rasters.
//! Plots are vector graphics, drawn at the size they are shown; rasters are PNG files with one
//! pixel per value, enlarged by an integer factor with `image-rendering: pixelated`, so the
//! browser never resamples them.
//!
//! Hovering a line's point shows its values (an SVG `<title>`, no script needed); a chart made
//! with [`Chart::zoomable`] can be zoomed and panned by the report's script.

mod svg;
mod ticks;

use crate::error::CliError;
use std::fmt::Write;
use std::path::Path;
pub(crate) use ticks::nice_step;
use ticks::{extent, room, sup, ticks};

/// How an axis maps values to positions.
#[derive(Clone, Copy, PartialEq, Debug)]
pub enum Scale {
    Linear,
    /// Ticks at powers of two, labelled as integers (sample counts).
    Log2,
    /// Ticks at powers of ten, labelled 10ᵏ.
    Log10,
}

/// An axis: its label (with units), scale and, optionally, a fixed range.
#[derive(Clone, Debug)]
pub struct Axis {
    pub label: String,
    pub scale: Scale,
    pub range: Option<(f64, f64)>,
}

impl Axis {
    pub fn linear(label: &str) -> Axis {
        Axis {
            label: label.into(),
            scale: Scale::Linear,
            range: None,
        }
    }
    pub fn log2(label: &str) -> Axis {
        Axis {
            scale: Scale::Log2,
            ..Axis::linear(label)
        }
    }
    pub fn log10(label: &str) -> Axis {
        Axis {
            scale: Scale::Log10,
            ..Axis::linear(label)
        }
    }
    pub fn range(mut self, lo: f64, hi: f64) -> Axis {
        self.range = Some((lo, hi));
        self
    }
    /// The value in the axis' coordinates (log₂ or log₁₀ of it on log scales).
    pub(crate) fn map(&self, v: f64) -> f64 {
        match self.scale {
            Scale::Linear => v,
            Scale::Log2 => v.log2(),
            Scale::Log10 => v.log10(),
        }
    }
    /// Whether the axis can show v (finite; positive on log scales).
    pub(crate) fn accepts(&self, v: f64) -> bool {
        v.is_finite() && (self.scale == Scale::Linear || v > 0.0)
    }
}

/// What a chart draws in its data area.
#[derive(Clone, Debug)]
pub enum Mark {
    /// A polyline; `hover` puts a point with its values under the pointer at each vertex.
    Line {
        name: String,
        points: Vec<(f64, f64)>,
        dashed: bool,
        hover: bool,
    },
    /// Dots of `radius` px (they keep their size when zoomed).
    Dots {
        name: String,
        points: Vec<(f64, f64)>,
        radius: f64,
    },
    /// A vertical rule at x with a label at its top.
    VRule { x: f64, label: String },
    /// A horizontal rule at y with a label at its right end.
    HRule { y: f64, label: String },
    /// The reference line y = y₀ (x / x₀)^slope (a straight line on log-log axes), labelled at
    /// its right end; it does not widen the axes.
    Slope {
        slope: f64,
        through: (f64, f64),
        label: String,
    },
}

/// A raster in the data area: the PNG at `href` (one pixel per value, written by [`raster`])
/// shown at `scale`× its size, covering the axes' ranges.
#[derive(Clone, Debug)]
pub struct Raster {
    pub href: String,
    pub cols: usize,
    pub rows: usize,
    pub scale: usize,
    pub bar: Option<ColourBar>,
}

/// A colour bar: the ramp's values from `lo` to `hi` (of log₁₀ v when `log`).
#[derive(Clone, Debug)]
pub struct ColourBar {
    pub label: String,
    pub lo: f64,
    pub hi: f64,
    pub log: bool,
    pub ramp: Ramp,
}

/// A raster's colours.
#[derive(Clone, Copy, PartialEq, Debug)]
pub enum Ramp {
    Grey,
    /// Perceptually ordered dark blue → yellow.
    Colour,
}

impl Ramp {
    fn id(self) -> &'static str {
        match self {
            Ramp::Grey => "sk-grey",
            Ramp::Colour => "sk-ramp",
        }
    }
    /// The colour of t ∈ [0, 1].
    pub fn rgb(self, t: f64) -> [u8; 3] {
        let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
        match self {
            Ramp::Grey => [(t * 255.0).round() as u8; 3],
            Ramp::Colour => {
                for w in STOPS.windows(2) {
                    let ((a, ca), (b, cb)) = (w[0], w[1]);
                    if t <= b {
                        let u = (t - a) / (b - a);
                        return [0, 1, 2].map(|k| (ca[k] + u * (cb[k] - ca[k])).round() as u8);
                    }
                }
                [255, 250, 200]
            }
        }
    }
}

const STOPS: [(f64, [f64; 3]); 5] = [
    (0.0, [10.0, 10.0, 40.0]),
    (0.35, [40.0, 80.0, 160.0]),
    (0.6, [60.0, 170.0, 150.0]),
    (0.8, [190.0, 210.0, 80.0]),
    (1.0, [255.0, 250.0, 200.0]),
];

/// Series colours (the first ten of the usual categorical palette, then black and gold).
const PALETTE: [&str; 12] = [
    "#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf",
    "#7f7f7f", "#bcbd22", "#000000", "#ffd700",
];

/// A chart; build it with [`Chart::new`] and the builder methods, write it with [`Chart::svg`].
#[derive(Clone, Debug)]
pub struct Chart {
    pub title: String,
    pub x: Axis,
    pub y: Axis,
    pub marks: Vec<Mark>,
    pub raster: Option<Raster>,
    /// The data area in px (a raster sets its own: its size × its scale).
    pub size: (f64, f64),
    pub zoomable: bool,
    /// The legend in rows under the chart instead of a column at its right.
    pub legend_below: bool,
    /// Draw the legend (a chart of one curve can say what it is in its title).
    pub legend: bool,
}

const FONT: f64 = 12.0;
/// Average advance of the 12 px sans-serif font, for sizing legends.
const CHAR: f64 = 6.6;

impl Chart {
    pub fn new(title: &str, x: Axis, y: Axis) -> Chart {
        Chart {
            title: title.into(),
            x,
            y,
            marks: Vec::new(),
            raster: None,
            size: (420.0, 260.0),
            zoomable: false,
            legend_below: false,
            legend: true,
        }
    }
    pub fn size(mut self, w: f64, h: f64) -> Chart {
        self.size = (w, h);
        self
    }
    pub fn mark(mut self, m: Mark) -> Chart {
        self.marks.push(m);
        self
    }
    pub fn line(self, name: &str, points: Vec<(f64, f64)>) -> Chart {
        self.mark(Mark::Line {
            name: name.into(),
            points,
            dashed: false,
            hover: true,
        })
    }
    pub fn raster(mut self, r: Raster) -> Chart {
        self.size = ((r.cols * r.scale) as f64, (r.rows * r.scale) as f64);
        self.raster = Some(r);
        self
    }
    pub fn without_legend(mut self) -> Chart {
        self.legend = false;
        self
    }
    pub fn legend_below(mut self) -> Chart {
        self.legend_below = true;
        self
    }
    pub fn zoomable(mut self) -> Chart {
        self.zoomable = true;
        self
    }

    /// The axes' ranges (transformed by their scales): fixed, or the marks' extent padded.
    pub(crate) fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let mut xs = Vec::new();
        let mut ys = Vec::new();
        for m in &self.marks {
            match m {
                Mark::Line { points, .. } | Mark::Dots { points, .. } => {
                    for &(x, y) in points {
                        if self.x.accepts(x) && self.y.accepts(y) {
                            xs.push(self.x.map(x));
                            ys.push(self.y.map(y));
                        }
                    }
                }
                Mark::VRule { x, .. } if self.x.accepts(*x) => xs.push(self.x.map(*x)),
                Mark::HRule { y, .. } if self.y.accepts(*y) => ys.push(self.y.map(*y)),
                _ => {}
            }
        }
        (extent(&self.x, &xs), extent(&self.y, &ys))
    }
}

/// A power law's slope (d log y / d log x) in the chart's axis coordinates.
pub(crate) fn slope_in_axes(c: &Chart, slope: f64) -> f64 {
    let per = |s: Scale| match s {
        Scale::Linear | Scale::Log10 => 1.0,
        Scale::Log2 => 2f64.log10(),
    };
    slope * per(c.x.scale) / per(c.y.scale)
}

fn colour_bar(bar: &ColourBar, x: f64, ph: f64) -> String {
    let mut s = String::new();
    let _ = write!(
        s,
        "<g class=\"colourbar\" transform=\"translate({x:.1},0)\"><rect width=\"14\" height=\"{ph}\" fill=\"url(#{})\" stroke=\"#888\"/>",
        bar.ramp.id()
    );
    let axis = Axis::linear(&bar.label);
    for t in ticks(&axis, bar.lo, bar.hi, room(ph, 32.0)) {
        let py = ph - (t.at - bar.lo) / (bar.hi - bar.lo) * ph;
        let label = if bar.log {
            let e = t.at;
            if (e - e.round()).abs() < 1e-9 {
                match e.round() as i32 {
                    0 => "1".to_string(),
                    1 => "10".to_string(),
                    k => format!("10{}", sup(k)),
                }
            } else {
                continue;
            }
        } else {
            t.label
        };
        let _ = write!(
            s,
            "<path d=\"M14 {py:.1}h4\" stroke=\"#444\"/><text x=\"21\" y=\"{:.1}\">{label}</text>",
            py + 4.0
        );
    }
    let _ = write!(
        s,
        "<text class=\"barlabel\" transform=\"translate(70,{:.1}) rotate(-90)\" text-anchor=\"middle\">{}</text></g>",
        ph / 2.0,
        esc(&bar.label)
    );
    s
}

/// A colour bar on its own, `height` px tall, for images shown without axes.
pub fn colour_bar_svg(bar: &ColourBar, height: f64) -> String {
    format!(
        "<svg class=\"colourbar\" width=\"90\" height=\"{}\" viewBox=\"0 0 90 {}\" font-family=\"sans-serif\" font-size=\"{FONT}\"><g transform=\"translate(2,8)\">{}</g></svg>",
        height + 16.0,
        height + 16.0,
        colour_bar(bar, 0.0, height)
    )
}

fn page_defs_inner() -> String {
    let mut s = String::from("<defs>");
    for ramp in [Ramp::Grey, Ramp::Colour] {
        let _ = write!(
            s,
            "<linearGradient id=\"{}\" x1=\"0\" y1=\"1\" x2=\"0\" y2=\"0\">",
            ramp.id()
        );
        for k in 0..=16 {
            let t = k as f64 / 16.0;
            let [r, g, b] = ramp.rgb(t);
            let _ = write!(s, "<stop offset=\"{t}\" stop-color=\"rgb({r},{g},{b})\"/>");
        }
        s += "</linearGradient>";
    }
    s + "</defs>"
}

/// The colour bars' gradients, once per page.
pub fn page_defs() -> String {
    format!(
        "<svg width=\"0\" height=\"0\" style=\"position:absolute\" aria-hidden=\"true\">{}</svg>",
        page_defs_inner()
    )
}

/// Row-major square values stored bottom row first (y up, as in a plot) reordered top row
/// first, as an image stores them.
pub fn flip_rows(values: &[f64], side: usize) -> Vec<f64> {
    (0..side * side)
        .map(|i| values[(side - 1 - i / side) * side + i % side])
        .collect()
}

/// Writes `values` (row-major, row 0 at the top; `log`: log₁₀ of each) as a `cols`×`rows` PNG,
/// one pixel per value, mapping [lo, hi] onto the ramp.
#[allow(clippy::too_many_arguments)]
pub fn raster<T: Copy + Into<f64>>(
    path: &Path,
    values: &[T],
    cols: usize,
    rows: usize,
    lo: f64,
    hi: f64,
    log: bool,
    ramp: Ramp,
) -> Result<(), CliError> {
    let mut rgb = Vec::with_capacity(cols * rows * 3);
    for &v in &values[..cols * rows] {
        let v: f64 = v.into();
        let v = if log { v.max(1e-300).log10() } else { v };
        rgb.extend_from_slice(&ramp.rgb((v - lo) / (hi - lo)));
    }
    crate::imageio::encode_png(
        path,
        cols as u32,
        rows as u32,
        3,
        &rgb,
        samplekit::image::Depth::Eight,
    )
}

/// Writes a chart as a standalone SVG file, atomically.
pub fn write_svg(path: &Path, chart: &Chart) -> Result<(), CliError> {
    let text = chart.svg(true);
    crate::output::atomic_write(path, |w| std::io::Write::write_all(w, text.as_bytes()))
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_are_one_two_or_five_times_a_power_of_ten() {
        assert_eq!(nice_step(0.13), 0.2);
        assert_eq!(nice_step(0.7), 1.0);
        assert_eq!(nice_step(3.0), 5.0);
        assert_eq!(nice_step(40.0), 50.0);
    }

    #[test]
    fn tick_labels_are_readable() {
        let lin = Axis::linear("f");
        let t: Vec<String> = ticks(&lin, 0.0, 32.0, 7.0)
            .into_iter()
            .map(|t| t.label)
            .collect();
        assert_eq!(t, ["0", "5", "10", "15", "20", "25", "30"]);
        let t: Vec<String> = ticks(&lin, -1.0, 1.0, 7.0)
            .into_iter()
            .map(|t| t.label)
            .collect();
        assert_eq!(t[0], "\u{2212}1.0");
        // powers of two as integers
        let n = Axis::log2("n");
        let t: Vec<String> = ticks(&n, 4.0, 12.0, 9.0)
            .into_iter()
            .map(|t| t.label)
            .collect();
        assert_eq!(
            t,
            ["16", "32", "64", "128", "256", "512", "1024", "2048", "4096"]
        );
        // powers of ten with superscripts
        let e = Axis::log10("RMSE");
        let majors: Vec<String> = ticks(&e, -5.3, -1.2, 8.0)
            .into_iter()
            .filter(|t| t.major)
            .map(|t| t.label)
            .collect();
        assert_eq!(majors.len(), 4);
        assert!(majors[0].starts_with("10<tspan") && majors[0].contains("\u{2212}5"));
    }

    #[test]
    fn a_chart_has_its_title_axis_labels_and_legend_outside_the_data() {
        let c = Chart::new("RMSE, gauss", Axis::log2("n"), Axis::log10("RMSE"))
            .line("sobol", vec![(16.0, 1e-2), (256.0, 1e-4)])
            .mark(Mark::Slope {
                slope: -1.0,
                through: (16.0, 1e-2),
                label: "n^−1".into(),
            });
        let s = c.svg(true);
        assert!(s.contains("class=\"title\"") && s.contains(">RMSE, gauss<"));
        assert!(s.contains("class=\"xlabel\"") && s.contains("class=\"ylabel\""));
        // the legend's text is to the right of the data area (420 px wide, after the margin)
        let at = s.find("class=\"legend\" x=\"").unwrap() + 18;
        let x: f64 = s[at..].split('"').next().unwrap().parse().unwrap();
        assert!(x > 420.0, "{x}");
        // hover shows the values
        assert!(
            s.contains("<title>sobol: n = 256, RMSE = 1.000e-4</title>"),
            "{s}"
        );
        // the slope −1 line starts at (16, 10⁻²) (the curve's first point) and falls
        // log₁₀(2) decade per octave: to x₁ = log₂ 256 + 4% of the 4 octaves
        let line = s
            .split("stroke=\"#999\" stroke-dasharray=\"6 4\" vector")
            .next()
            .unwrap();
        let d = line.rsplit("<path d=\"M").next().unwrap();
        let v: Vec<f64> = d
            .trim_end_matches("\" ")
            .split(['L', ' '])
            .map(|t| t.parse().unwrap())
            .collect();
        assert_eq!((v[0], v[1]), (15.6, 9.6)); // the first point's pixel, as the curve's
        let decades = 2f64.log10() * (8.16 - 4.0);
        let per_decade = 260.0 / (2.0 * 1.08); // two decades padded 4% each side
        assert!((v[3] - (9.6 + decades * per_decade)).abs() < 0.1, "{v:?}");
    }

    #[test]
    fn ramps_run_from_dark_to_light() {
        assert_eq!(Ramp::Grey.rgb(0.0), [0, 0, 0]);
        assert_eq!(Ramp::Grey.rgb(1.0), [255, 255, 255]);
        assert_eq!(Ramp::Colour.rgb(0.0), [10, 10, 40]);
        assert_eq!(Ramp::Colour.rgb(1.0), [255, 250, 200]);
        assert_eq!(Ramp::Colour.rgb(f64::NAN), [10, 10, 40]);
    }
}
