//! [`Chart::svg`]: a chart's layout (margins from its tick labels and legend), then its title,
//! axes, data area (raster and marks, clipped), frame, colour bar and legend, in that order.

use super::ticks::{room, sig, ticks, Tick};
use super::{colour_bar, esc, page_defs_inner, slope_in_axes, Chart, Mark, CHAR, FONT, PALETTE};
use std::fmt::Write;

/// A legend entry's sample of its mark.
pub(super) enum Swatch {
    Line(&'static str, bool),
    Dot(&'static str),
    Reference,
}

/// The characters of a label that show (its markup removed).
fn visible_len(label: &str) -> usize {
    let mut inside = false;
    label
        .chars()
        .filter(|&c| {
            match c {
                '<' => inside = true,
                '>' => {
                    inside = false;
                    return false;
                }
                _ => {}
            }
            !inside
        })
        .count()
}

/// The label's name without its unit ("RMSE (log)" → "RMSE"), for hover text.
fn short_label(label: &str) -> &str {
    label.split(" (").next().unwrap_or(label).trim()
}

/// Where everything goes: the axes' ranges, the data area (pw × ph at `left`, `top`), the
/// whole size, the y tick labels and the legend entries with their positions.
struct Layout {
    x: (f64, f64),
    y: (f64, f64),
    pw: f64,
    ph: f64,
    left: f64,
    top: f64,
    w: f64,
    h: f64,
    ylabels: Vec<Tick>,
    legend: Vec<(String, Swatch)>,
    placed: Vec<(f64, f64)>,
}

impl Layout {
    /// A value of the x axis' coordinates in data-area pixels.
    fn sx(&self, v: f64) -> f64 {
        (v - self.x.0) / (self.x.1 - self.x.0) * self.pw
    }
    /// The same for y (pixels grow downwards).
    fn sy(&self, v: f64) -> f64 {
        self.ph - (v - self.y.0) / (self.y.1 - self.y.0) * self.ph
    }
}

const DASH: &str = " stroke-dasharray=\"5 3\"";

impl Chart {
    fn legend(&self) -> Vec<(String, Swatch)> {
        let mut out = Vec::new();
        if !self.legend {
            return out;
        }
        let mut k = 0;
        for m in &self.marks {
            match m {
                Mark::Line { name, dashed, .. } => {
                    if !name.is_empty() {
                        out.push((name.clone(), Swatch::Line(PALETTE[k % 12], *dashed)));
                    }
                    k += 1;
                }
                Mark::Dots { name, .. } => {
                    if !name.is_empty() {
                        out.push((name.clone(), Swatch::Dot(PALETTE[k % 12])));
                    }
                    k += 1;
                }
                Mark::Slope { label, .. } => out.push((label.clone(), Swatch::Reference)),
                _ => {}
            }
        }
        out
    }

    /// The margins: left from the widest y label, right from the colour bar and a legend
    /// beside the data, bottom from a legend below it (its entries flow in rows as wide as the
    /// data area and its left margin).
    fn layout(&self) -> Layout {
        let (x, y) = self.ranges();
        let (pw, ph) = self.size;
        let legend = self.legend();
        let entry_w = |name: &str| 34.0 + name.chars().count() as f64 * CHAR;
        let legend_w = if legend.is_empty() || self.legend_below {
            0.0
        } else {
            let longest = legend
                .iter()
                .map(|(s, _)| s.chars().count())
                .max()
                .unwrap_or(0);
            34.0 + longest as f64 * CHAR
        };
        let bar_w = if self.raster.as_ref().is_some_and(|r| r.bar.is_some()) {
            78.0
        } else {
            0.0
        };
        let ylabels = ticks(&self.y, y.0, y.1, room(ph, 32.0));
        let widest = ylabels
            .iter()
            .map(|t| visible_len(&t.label))
            .max()
            .unwrap_or(1);
        // whole pixels, so a raster's pixels fall on the screen's
        let (left, top) = ((32.0 + widest as f64 * CHAR).ceil(), 28.0);
        let mut bottom = if self.zoomable { 54.0 } else { 40.0 };
        let mut placed = Vec::new();
        if self.legend_below {
            let (mut lx, mut ly) = (-left + 8.0, ph + bottom + 6.0);
            for (name, _) in &legend {
                let ew = entry_w(name);
                if lx > -left + 8.0 && lx + ew > pw {
                    lx = -left + 8.0;
                    ly += 17.0;
                }
                placed.push((lx, ly));
                lx += ew + 12.0;
            }
            if let Some((_, ly)) = placed.last() {
                bottom = ly - ph + 12.0;
            }
        } else {
            for i in 0..legend.len() {
                placed.push((pw + 12.0 + bar_w, 8.0 + i as f64 * 17.0));
            }
        }
        let title_w = self.title.chars().count() as f64 * 7.2 + 16.0;
        let w = (left + pw + 12.0 + bar_w + legend_w)
            .max(left + title_w)
            .ceil();
        let column = if self.legend_below { 0 } else { legend.len() };
        let h = (top + ph + bottom)
            .max(top + column as f64 * 17.0 + 8.0)
            .ceil();
        Layout {
            x,
            y,
            pw,
            ph,
            left,
            top,
            w,
            h,
            ylabels,
            legend,
            placed,
        }
    }

    /// The chart as an `<svg>` element (`standalone`: with the XML namespace and its own
    /// gradients, for a file of its own; otherwise the page defines the gradients once, see
    /// [`super::page_defs`]).
    pub fn svg(&self, standalone: bool) -> String {
        let l = self.layout();
        let (w, h, left, top) = (l.w, l.h, l.left, l.top);
        let mut s = String::new();
        let ns = if standalone {
            " xmlns=\"http://www.w3.org/2000/svg\" xmlns:xlink=\"http://www.w3.org/1999/xlink\""
        } else {
            ""
        };
        let class = if self.raster.is_some() {
            "plot raster"
        } else {
            "plot"
        };
        let zoom = if self.zoomable {
            format!(
                " data-zoom=\"{}\"",
                [l.x.0, l.x.1, l.y.0, l.y.1]
                    .map(|v| format!("{v}"))
                    .join(" ")
            )
        } else {
            String::new()
        };
        let _ = write!(
            s,
            "<svg{ns} class=\"{class}\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"sans-serif\" font-size=\"{FONT}\"{zoom}>"
        );
        if standalone {
            s += "<style>.hv circle{opacity:0}.hv circle:hover{opacity:1}</style>";
            s += &page_defs_inner();
            let _ = write!(s, "<rect width=\"{w}\" height=\"{h}\" fill=\"white\"/>");
        }
        let _ = write!(
            s,
            "<text class=\"title\" x=\"{left:.1}\" y=\"17\" font-weight=\"bold\" font-size=\"13\">{}</text>",
            esc(&self.title)
        );
        let _ = write!(s, "<g transform=\"translate({left:.1},{top:.1})\">");
        self.axes(&l, &mut s);
        self.data_area(&l, &mut s);
        let (pw, ph) = (l.pw, l.ph);
        let _ = write!(
            s,
            "<rect width=\"{pw}\" height=\"{ph}\" fill=\"none\" stroke=\"#888\"/>"
        );
        if self.zoomable {
            let _ = write!(
                s,
                "<text class=\"zoom-range\" x=\"{pw}\" y=\"{:.1}\" text-anchor=\"end\" font-size=\"10\" fill=\"#777\">wheel: zoom, drag: pan, double-click: reset</text>",
                ph + 49.0
            );
        }
        if let Some(bar) = self.raster.as_ref().and_then(|r| r.bar.as_ref()) {
            s += &colour_bar(bar, pw + 14.0, ph);
        }
        legend_entries(&l, &mut s);
        s += "</g></svg>";
        s
    }

    /// The grid, the ticks with their labels and the axis labels.
    fn axes(&self, l: &Layout, s: &mut String) {
        let (pw, ph) = (l.pw, l.ph);
        for t in ticks(&self.x, l.x.0, l.x.1, room(pw, 55.0)) {
            let px = l.sx(t.at);
            if t.major && self.raster.is_none() {
                let _ = write!(s, "<path d=\"M{px:.1} 0V{ph:.1}\" stroke=\"#eee\"/>");
            }
            let len = if t.major { 5.0 } else { 3.0 };
            let _ = write!(s, "<path d=\"M{px:.1} {ph:.1}v{len}\" stroke=\"#444\"/>");
            if !t.label.is_empty() {
                let _ = write!(
                    s,
                    "<text x=\"{px:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>",
                    ph + 17.0,
                    t.label
                );
            }
        }
        for t in &l.ylabels {
            let py = l.sy(t.at);
            if t.major && self.raster.is_none() {
                let _ = write!(s, "<path d=\"M0 {py:.1}H{pw:.1}\" stroke=\"#eee\"/>");
            }
            let len = if t.major { 5.0 } else { 3.0 };
            let _ = write!(s, "<path d=\"M0 {py:.1}h-{len}\" stroke=\"#444\"/>");
            if !t.label.is_empty() {
                let _ = write!(
                    s,
                    "<text x=\"-8\" y=\"{:.1}\" text-anchor=\"end\">{}</text>",
                    py + 4.0,
                    t.label
                );
            }
        }
        let _ = write!(
            s,
            "<text class=\"xlabel\" x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>",
            pw / 2.0,
            ph + 34.0,
            esc(&self.x.label)
        );
        let _ = write!(
            s,
            "<text class=\"ylabel\" transform=\"translate({:.1},{:.1}) rotate(-90)\" text-anchor=\"middle\">{}</text>",
            -l.left + 14.0,
            ph / 2.0,
            esc(&self.y.label)
        );
    }

    /// The data area in its own coordinates, clipped: the raster, then each mark, then the
    /// rules' and slopes' labels and the hover points above them.
    fn data_area(&self, l: &Layout, s: &mut String) {
        let (pw, ph) = (l.pw, l.ph);
        let _ = write!(
            s,
            "<svg class=\"data\" width=\"{pw}\" height=\"{ph}\" viewBox=\"0 0 {pw} {ph}\" preserveAspectRatio=\"none\">"
        );
        if let Some(r) = &self.raster {
            let _ = write!(
                s,
                "<a href=\"{0}\"><image href=\"{0}\" width=\"{pw}\" height=\"{ph}\" preserveAspectRatio=\"none\" style=\"image-rendering:pixelated\"/></a>",
                esc(&r.href)
            );
        }
        let mut k = 0;
        let mut hover = String::new();
        let mut labels = String::new();
        for m in &self.marks {
            match m {
                Mark::Line {
                    name,
                    points,
                    dashed,
                    hover: h,
                } => {
                    let colour = PALETTE[k % 12];
                    k += 1;
                    let hover = h.then_some((name.as_str(), &mut hover));
                    let d = self.line_path(l, points, colour, hover);
                    let dash = if *dashed { DASH } else { "" };
                    let _ = write!(
                        s,
                        "<path d=\"{d}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"1.8\"{dash} vector-effect=\"non-scaling-stroke\"/>"
                    );
                }
                Mark::Dots { points, radius, .. } => {
                    let colour = PALETTE[k % 12];
                    k += 1;
                    let mut d = String::new();
                    for &(x, y) in points {
                        if self.x.accepts(x) && self.y.accepts(y) {
                            let _ = write!(
                                d,
                                "M{:.2} {:.2}h0",
                                l.sx(self.x.map(x)),
                                l.sy(self.y.map(y))
                            );
                        }
                    }
                    let _ = write!(
                        s,
                        "<path d=\"{d}\" stroke=\"{colour}\" stroke-width=\"{}\" stroke-linecap=\"round\" vector-effect=\"non-scaling-stroke\"/>",
                        2.0 * radius
                    );
                }
                Mark::VRule { x, label } => {
                    if self.x.accepts(*x) {
                        let px = l.sx(self.x.map(*x));
                        let _ = write!(
                            s,
                            "<path d=\"M{px:.1} 0V{ph:.1}\" stroke=\"#777\" stroke-dasharray=\"3 3\"/>"
                        );
                        let _ = write!(
                            labels,
                            "<text x=\"{:.1}\" y=\"12\" fill=\"#555\" font-size=\"11\">{}</text>",
                            px + 3.0,
                            esc(label)
                        );
                    }
                }
                Mark::HRule { y, label } => {
                    if self.y.accepts(*y) {
                        let py = l.sy(self.y.map(*y));
                        let _ = write!(
                            s,
                            "<path d=\"M0 {py:.1}H{pw:.1}\" stroke=\"#777\" stroke-dasharray=\"3 3\"/>"
                        );
                        let _ = write!(
                            labels,
                            "<text x=\"{:.1}\" y=\"{:.1}\" fill=\"#555\" font-size=\"11\" text-anchor=\"end\">{}</text>",
                            pw - 3.0,
                            py - 3.0,
                            esc(label)
                        );
                    }
                }
                Mark::Slope {
                    slope,
                    through,
                    label,
                } => self.slope_line(l, *slope, *through, label, s, &mut labels),
            }
        }
        *s += &labels;
        if !hover.is_empty() {
            let _ = write!(s, "<g class=\"hv\">{hover}</g>");
        }
        *s += "</svg>";
    }

    /// A line's path through its points on the axes (a point off them, such as y ≤ 0 on a log
    /// axis, breaks it), and with `hover` (the line's name and the markup to add to) a hover
    /// circle per point.
    fn line_path(
        &self,
        l: &Layout,
        points: &[(f64, f64)],
        colour: &str,
        mut hover: Option<(&str, &mut String)>,
    ) -> String {
        let mut d = String::new();
        let mut pen = 'M';
        for &(x, y) in points {
            if !(self.x.accepts(x) && self.y.accepts(y)) {
                pen = 'M';
                continue;
            }
            let (px, py) = (l.sx(self.x.map(x)), l.sy(self.y.map(y)));
            let _ = write!(d, "{pen}{px:.1} {py:.1}");
            pen = 'L';
            if let Some((name, out)) = hover.as_mut() {
                let _ = write!(
                    out,
                    "<circle cx=\"{px:.1}\" cy=\"{py:.1}\" r=\"4\" fill=\"{colour}\"><title>{}: {} = {}, {} = {}</title></circle>",
                    esc(name),
                    esc(short_label(&self.x.label)),
                    sig(x),
                    esc(short_label(&self.y.label)),
                    sig(y)
                );
            }
        }
        d
    }

    /// A reference power law through `through`: the line Y = Y₀ + slope·(X − X₀) in the axes'
    /// coordinates, labelled where it leaves the data area (its right edge, or the bottom or
    /// top edge it crosses first).
    fn slope_line(
        &self,
        l: &Layout,
        slope: f64,
        (xa, ya): (f64, f64),
        label: &str,
        s: &mut String,
        labels: &mut String,
    ) {
        let ((y0, y1), x1, pw, ph) = (l.y, l.x.1, l.pw, l.ph);
        let (ax, ay) = (self.x.map(xa), self.y.map(ya));
        let k = slope_in_axes(self, slope);
        let at = |xv: f64| ay + k * (xv - ax);
        let _ = write!(
            s,
            "<path d=\"M{:.1} {:.1}L{:.1} {:.1}\" stroke=\"#999\" stroke-dasharray=\"6 4\" vector-effect=\"non-scaling-stroke\"/>",
            l.sx(ax),
            l.sy(at(ax)),
            l.sx(x1),
            l.sy(at(x1))
        );
        let end_y = at(x1);
        let (lx, ly) = if k != 0.0 && !(y0..=y1).contains(&end_y) {
            let edge = if end_y < y0 { y0 } else { y1 };
            let xe = ax + (edge - ay) / k;
            (
                l.sx(xe).clamp(60.0, pw) - 3.0,
                if end_y < y0 { ph - 4.0 } else { 13.0 },
            )
        } else {
            (pw - 3.0, l.sy(end_y).clamp(13.0, ph) - 3.0)
        };
        let _ = write!(
            labels,
            "<text x=\"{lx:.1}\" y=\"{ly:.1}\" fill=\"#777\" font-size=\"11\" text-anchor=\"end\">{}</text>",
            esc(label)
        );
    }
}

/// The legend: each entry's swatch and name at its place.
fn legend_entries(l: &Layout, s: &mut String) {
    for ((name, swatch), &(lx, y)) in l.legend.iter().zip(&l.placed) {
        match swatch {
            Swatch::Line(c, dashed) => {
                let dash = if *dashed { DASH } else { "" };
                let _ = write!(
                    s,
                    "<path d=\"M{lx:.1} {y:.1}h22\" stroke=\"{c}\" stroke-width=\"2\"{dash}/>"
                );
            }
            Swatch::Dot(c) => {
                let _ = write!(
                    s,
                    "<circle cx=\"{:.1}\" cy=\"{y:.1}\" r=\"3.5\" fill=\"{c}\"/>",
                    lx + 11.0
                );
            }
            Swatch::Reference => {
                let _ = write!(
                    s,
                    "<path d=\"M{lx:.1} {y:.1}h22\" stroke=\"#999\" stroke-dasharray=\"6 4\"/>"
                );
            }
        }
        let _ = write!(
            s,
            "<text class=\"legend\" x=\"{:.1}\" y=\"{:.1}\">{}</text>",
            lx + 28.0,
            y + 4.0,
            esc(name)
        );
    }
}
