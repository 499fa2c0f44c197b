//! Image files: PNG (8/16-bit grey, grey+alpha, RGB, RGBA; palettes expanded) and OpenEXR
//! (any channels, read as f32). Writes are atomic (temporary file + rename).

use crate::error::CliError;
use samplekit::image::Depth;
use std::path::Path;

/// What an image file held: integer codes (PNG) or linear floats (EXR).
pub enum Pixels {
    Codes(Vec<u16>, Depth),
    Floats(Vec<f32>),
}

pub struct Loaded {
    pub width: u32,
    pub height: u32,
    pub channels: u32,
    pub pixels: Pixels,
}

#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Png,
    Exr,
}

pub fn kind_of(path: &Path) -> Result<Kind, CliError> {
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase())
        .as_deref()
    {
        Some("png") => Ok(Kind::Png),
        Some("exr") => Ok(Kind::Exr),
        _ => Err(format!(
            "{} has an unknown image extension; use .png or .exr",
            path.display()
        )
        .into()),
    }
}

/// The alpha channel's index, for 2 and 4 channels.
pub fn alpha_of(channels: u32) -> Option<u32> {
    matches!(channels, 2 | 4).then(|| channels - 1)
}

pub fn read(path: &Path, max_pixels: u64) -> Result<Loaded, CliError> {
    match kind_of(path)? {
        Kind::Png => read_png(path, max_pixels),
        Kind::Exr => read_exr(path, max_pixels),
    }
}

fn read_png(path: &Path, max_pixels: u64) -> Result<Loaded, CliError> {
    let bad = |e: &dyn std::fmt::Display| format!("cannot read {}: {e}", path.display());
    let file = std::fs::File::open(path).map_err(|e| bad(&e))?;
    let mut dec = png::Decoder::new(std::io::BufReader::new(file));
    dec.set_transformations(png::Transformations::EXPAND);
    let mut reader = dec.read_info().map_err(|e| bad(&e))?;
    let (w, h) = (reader.info().width, reader.info().height);
    if w as u64 * h as u64 > max_pixels {
        return Err(format!(
            "{} is {w}x{h} pixels, more than the limit of {max_pixels} pixels",
            path.display()
        )
        .into());
    }
    let mut buf = vec![0u8; reader.output_buffer_size()];
    let frame = reader.next_frame(&mut buf).map_err(|e| bad(&e))?;
    let channels = frame.color_type.samples() as u32;
    let data = &buf[..frame.buffer_size()];
    let (codes, depth) = match frame.bit_depth {
        png::BitDepth::Sixteen => (
            data.chunks_exact(2)
                .map(|b| u16::from_be_bytes([b[0], b[1]]))
                .collect(),
            Depth::Sixteen,
        ),
        _ => (data.iter().map(|&b| b as u16).collect(), Depth::Eight),
    };
    Ok(Loaded {
        width: w,
        height: h,
        channels,
        pixels: Pixels::Codes(codes, depth),
    })
}

/// Channel order for EXR: R, G, B, A first when present (Y, A for grey), then the rest by name.
fn channel_rank(name: &str) -> (usize, String) {
    let rank = ["R", "G", "B", "Y", "A"]
        .iter()
        .position(|&c| c == name)
        .unwrap_or(5);
    (rank, name.to_string())
}

fn read_exr(path: &Path, max_pixels: u64) -> Result<Loaded, CliError> {
    use exr::prelude::*;
    let bad = |e: &dyn std::fmt::Display| format!("cannot read {}: {e}", path.display());
    let meta = exr::meta::MetaData::read_from_file(path, false).map_err(|e| bad(&e))?;
    let header = meta.headers.first().ok_or_else(|| bad(&"no layers"))?;
    let size = header.layer_size;
    if size.area() as u64 > max_pixels {
        return Err(format!(
            "{} is {}x{} pixels, more than the limit of {max_pixels} pixels",
            path.display(),
            size.width(),
            size.height()
        )
        .into());
    }
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .from_file(path)
        .map_err(|e| bad(&e))?;
    Ok(layer_of(image))
}

/// The pixels of an EXR's first layer, channels in R, G, B, A, Y order, interleaved.
fn layer_of(
    image: exr::image::Image<exr::image::Layer<exr::image::AnyChannels<exr::image::FlatSamples>>>,
) -> Loaded {
    let layer = image.layer_data;
    let (w, h) = (layer.size.width(), layer.size.height());
    let mut list: Vec<_> = layer.channel_data.list.iter().collect();
    list.sort_by_key(|c| channel_rank(&c.name.to_string()));
    let c = list.len();
    let mut data = vec![0f32; w * h * c];
    for (k, ch) in list.iter().enumerate() {
        for (i, v) in ch.sample_data.values_as_f32().enumerate() {
            data[i * c + k] = v;
        }
    }
    Loaded {
        width: w as u32,
        height: h as u32,
        channels: c as u32,
        pixels: Pixels::Floats(data),
    }
}

/// Writes integer codes as PNG (1–4 channels).
pub fn write_png(
    path: &Path,
    w: u32,
    h: u32,
    channels: u32,
    codes: &[u16],
    depth: Depth,
) -> Result<(), CliError> {
    let bytes: Vec<u8> = match depth {
        Depth::Eight => codes.iter().map(|&c| c as u8).collect(),
        Depth::Sixteen => codes.iter().flat_map(|&c| c.to_be_bytes()).collect(),
    };
    encode_png(path, w, h, channels, &bytes, depth)
}

/// The one PNG encoder: `bytes` are the samples as PNG stores them (8-bit, or 16-bit
/// big-endian), `channels` per pixel; written atomically.
pub fn encode_png(
    path: &Path,
    w: u32,
    h: u32,
    channels: u32,
    bytes: &[u8],
    depth: Depth,
) -> Result<(), CliError> {
    let color = match channels {
        1 => png::ColorType::Grayscale,
        2 => png::ColorType::GrayscaleAlpha,
        3 => png::ColorType::Rgb,
        4 => png::ColorType::Rgba,
        c => {
            return Err(format!(
                "a PNG holds 1 to 4 channels, this image has {c}; write .exr instead"
            )
            .into())
        }
    };
    crate::output::atomic_write(path, |out| {
        let mut enc = png::Encoder::new(out, w, h);
        enc.set_color(color);
        enc.set_depth(match depth {
            Depth::Eight => png::BitDepth::Eight,
            Depth::Sixteen => png::BitDepth::Sixteen,
        });
        let mut writer = enc.write_header().map_err(std::io::Error::other)?;
        writer
            .write_image_data(bytes)
            .map_err(std::io::Error::other)?;
        writer.finish().map_err(std::io::Error::other)
    })
}

/// Writes linear f32 channels as OpenEXR (ZIP-compressed, lossless): Y, Y A, R G B, R G B A,
/// or C0, C1, ... for other counts.
pub fn write_exr(path: &Path, w: u32, h: u32, channels: u32, data: &[f32]) -> Result<(), CliError> {
    use exr::prelude::*;
    let c = channels as usize;
    let names: Vec<String> = match c {
        1 => vec!["Y".into()],
        2 => vec!["Y".into(), "A".into()],
        3 => vec!["R".into(), "G".into(), "B".into()],
        4 => vec!["R".into(), "G".into(), "B".into(), "A".into()],
        _ => (0..c).map(|k| format!("C{k}")).collect(),
    };
    let list: Vec<AnyChannel<FlatSamples>> = names
        .iter()
        .enumerate()
        .map(|(k, n)| {
            let v: Vec<f32> = data.iter().skip(k).step_by(c).copied().collect();
            AnyChannel::new(n.as_str(), FlatSamples::F32(v))
        })
        .collect();
    let layer = Layer::new(
        (w as usize, h as usize),
        LayerAttributes::named("samplekit"),
        Encoding::SMALL_LOSSLESS,
        AnyChannels::sort(list.into()),
    );
    let image = Image::from_layer(layer);
    crate::output::atomic_write(path, |out| {
        let mut buf = std::io::Cursor::new(Vec::new());
        image
            .write()
            .to_buffered(&mut buf)
            .map_err(std::io::Error::other)?;
        std::io::Write::write_all(out, buf.get_ref())
    })
}
