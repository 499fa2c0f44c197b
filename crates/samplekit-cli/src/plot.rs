//! Scatter plots drawn with plotters into an RGB buffer and encoded as PNG.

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
pub fn write_png(path: &Path, rgb: &[u8], w: u32, h: u32) -> Result<(), String> {
    crate::output::atomic_write(path, |out| {
        let mut enc = png::Encoder::new(out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header().map_err(std::io::Error::other)?;
        writer
            .write_image_data(rgb)
            .map_err(std::io::Error::other)?;
        writer.finish().map_err(std::io::Error::other)
    })
}

/// Draws coordinates (cx, cy) of `set` in the unit square with a title.
pub fn scatter(
    path: &Path,
    set: &PointSet,
    cx: usize,
    cy: usize,
    title: &str,
) -> Result<(), String> {
    fonts();
    let (w, h) = (640u32, 680u32);
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        let err = |e: &dyn std::fmt::Display| format!("cannot draw the plot: {e}");
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(44)
            .build_cartesian_2d(0f64..1f64, 0f64..1f64)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc(format!("x{cx}"))
            .y_desc(format!("x{cy}"))
            .disable_mesh()
            .draw()
            .map_err(|e| err(&e))?;
        let radius = if set.n <= 256 {
            3
        } else if set.n <= 4096 {
            2
        } else {
            1
        };
        let color = RGBColor(20, 70, 160);
        chart
            .draw_series((0..set.n).map(|i| {
                let r = set.row(i);
                Circle::new((r[cx], r[cy]), radius, color.filled())
            }))
            .map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
    }
    write_png(path, &buf, w, h)
}
