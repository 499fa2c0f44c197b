//! Image buffers, colour encoding and comparison.
//!
//! An [`Image`] is row-major, channels interleaved, f32, `width × height × channels`. Pixel
//! (i, j) covers [i, i+1) × [j, j+1) with its sample point at the centre (i + ½, j + ½).
//! Encoded images (8/16-bit) are converted at the edges by [`encode`] and [`decode`], through
//! the sRGB transfer function (IEC 61966-2-1) or as stored values.

pub mod resample;

use crate::error::{Error, Result};
use crate::math::hash::{hash3, to_unit};
use std::sync::OnceLock;

/// An f32 image.
#[derive(Debug, Clone, PartialEq)]
pub struct Image {
    /// Pixels per row.
    pub width: u32,
    /// Rows.
    pub height: u32,
    /// Values per pixel.
    pub channels: u32,
    /// Row-major, channels interleaved: pixel (x, y) at `(y·width + x)·channels`.
    pub data: Vec<f32>,
}

/// Largest side accepted for images (2^16 pixels) and most channels (64).
pub const MAX_SIDE: u32 = 1 << 16;
/// Most channels of an image.
pub const MAX_CHANNELS: u32 = 64;

/// Checks an image resolution: 1..=2^16 pixels per axis.
pub fn check_resolution(resolution: [u32; 2]) -> Result<()> {
    for (axis, &r) in ["width", "height"].iter().zip(&resolution) {
        if r == 0 || r > MAX_SIDE {
            return Err(Error::range(axis, r, format!("1..={MAX_SIDE} pixels")));
        }
    }
    Ok(())
}

/// Checks an image shape and that it fits in `memory_limit` bytes as f32 (before allocating).
pub fn check_shape(width: u32, height: u32, channels: u32, memory_limit: u64) -> Result<()> {
    for (name, v) in [("width", width), ("height", height)] {
        if v == 0 || v > MAX_SIDE {
            return Err(Error::range(name, v, format!("1..={MAX_SIDE} pixels")));
        }
    }
    if channels == 0 || channels > MAX_CHANNELS {
        return Err(Error::range(
            "channels",
            channels,
            format!("1..={MAX_CHANNELS}"),
        ));
    }
    crate::memory::check(
        width as u128 * height as u128 * channels as u128 * 4,
        memory_limit,
    )
}

impl Image {
    /// A black image (shape checked against `memory_limit`).
    pub fn new(width: u32, height: u32, channels: u32, memory_limit: u64) -> Result<Image> {
        check_shape(width, height, channels, memory_limit)?;
        Ok(Image {
            width,
            height,
            channels,
            data: crate::memory::try_zeroed(width as usize * height as usize * channels as usize)?,
        })
    }

    /// An image over existing data (its length must match the shape).
    pub fn from_vec(width: u32, height: u32, channels: u32, data: Vec<f32>) -> Result<Image> {
        check_shape(width, height, channels, u64::MAX)?;
        let n = width as usize * height as usize * channels as usize;
        if data.len() != n {
            return Err(Error::invalid(
                "image",
                format!(
                    "{} values for a {width}x{height}x{channels} image (needs {n})",
                    data.len()
                ),
            ));
        }
        Ok(Image {
            width,
            height,
            channels,
            data,
        })
    }

    /// Values per row.
    pub fn row_len(&self) -> usize {
        self.width as usize * self.channels as usize
    }
}

/// How stored integer values relate to light.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Space {
    /// sRGB-encoded: decode to linear light, work, encode.
    Linear,
    /// Work on the stored values as they are.
    Stored,
}

/// sRGB-encoded value in [0, 1] to linear light.
#[inline]
pub fn srgb_to_linear(v: f32) -> f32 {
    let v = v as f64;
    (if v <= 0.04045 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }) as f32
}

/// Linear light in [0, 1] to its sRGB encoding (values outside are clamped).
#[inline]
pub fn linear_to_srgb(v: f32) -> f32 {
    let v = (v as f64).clamp(0.0, 1.0);
    (if v <= 0.003_130_8 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    }) as f32
}

/// Integer bit depths of encoded images.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Depth {
    /// 8 bits per channel (0..=255).
    Eight,
    /// 16 bits per channel (0..=65535).
    Sixteen,
}

impl Depth {
    fn max(self) -> f64 {
        match self {
            Depth::Eight => 255.0,
            Depth::Sixteen => 65535.0,
        }
    }
}

/// The linear value of each 8-bit sRGB code.
fn lut8() -> &'static [f32; 256] {
    static T: OnceLock<[f32; 256]> = OnceLock::new();
    T.get_or_init(|| std::array::from_fn(|k| srgb_to_linear(k as f32 / 255.0)))
}

/// The linear value of each 16-bit sRGB code.
fn lut16() -> &'static [f32] {
    static T: OnceLock<Vec<f32>> = OnceLock::new();
    T.get_or_init(|| {
        (0..65536)
            .map(|k| srgb_to_linear(k as f32 / 65535.0))
            .collect()
    })
}

/// Thresholds in linear light between successive sRGB codes: code k is the number of
/// thresholds at or below v, which is round(max · srgb(v)) without a power per value.
fn thresholds(depth: Depth) -> &'static [f32] {
    static T8: OnceLock<Vec<f32>> = OnceLock::new();
    static T16: OnceLock<Vec<f32>> = OnceLock::new();
    let cell = match depth {
        Depth::Eight => &T8,
        Depth::Sixteen => &T16,
    };
    cell.get_or_init(|| {
        let m = depth.max();
        (1..=m as usize)
            .map(|k| {
                // the smallest f32 whose encoding rounds to k
                let t = srgb_to_linear(((k as f64 - 0.5) / m) as f32);
                let mut x = t;
                while ((linear_to_srgb(x) as f64) * m).round() >= k as f64 && x > 0.0 {
                    x = f32::from_bits(x.to_bits() - 1);
                }
                while ((linear_to_srgb(x) as f64) * m).round() < k as f64 {
                    x = f32::from_bits(x.to_bits() + 1);
                }
                x
            })
            .collect()
    })
}

/// Integer codes (`Depth`) to f32 in [0, 1]: linear light when `space` is `Linear` (except the
/// alpha channel `alpha`, which is never encoded), else code / max.
pub fn decode<T: Copy + Into<u32> + Sync>(
    codes: &[T],
    depth: Depth,
    channels: u32,
    alpha: Option<u32>,
    space: Space,
) -> Vec<f32> {
    use rayon::prelude::*;
    let chunk = channels as usize * 4096; // whole pixels per chunk
    let mut out = vec![0f32; codes.len()];
    out.par_chunks_mut(chunk)
        .zip(codes.par_chunks(chunk))
        .for_each(|(o, v)| decode_into(v, o, depth, channels, alpha, space));
    out
}

/// [`decode`] into `out` (same length, starting on a pixel boundary), on this thread.
pub fn decode_into<T: Copy + Into<u32>>(
    codes: &[T],
    out: &mut [f32],
    depth: Depth,
    channels: u32,
    alpha: Option<u32>,
    space: Space,
) {
    let m = depth.max() as f32;
    let lut: &[f32] = match depth {
        Depth::Eight => lut8(),
        Depth::Sixteen => lut16(),
    };
    let mask = m as u32;
    let c = channels as usize;
    for (k, (o, &v)) in out.iter_mut().zip(codes).enumerate() {
        let v: u32 = v.into();
        let is_alpha = alpha == Some((k % c) as u32);
        *o = if space == Space::Stored || is_alpha {
            v as f32 / m
        } else {
            lut[(v & mask) as usize]
        };
    }
}

/// f32 values to integer codes, rounding to nearest and clamping to [0, max]; `Linear` encodes
/// with sRGB (not the alpha channel). `dither`: a seed for ±½-code uniform noise added before
/// rounding (hashed from the value's position: the same on any thread count).
pub fn encode(
    values: &[f32],
    depth: Depth,
    channels: u32,
    alpha: Option<u32>,
    space: Space,
    dither: Option<u64>,
) -> Vec<u16> {
    use rayon::prelude::*;
    let mut out = vec![0u16; values.len()];
    let chunk_len = channels as usize * 4096; // whole pixels per chunk
    out.par_chunks_mut(chunk_len)
        .zip(values.par_chunks(chunk_len))
        .enumerate()
        .for_each(|(chunk, (o, v))| {
            encode_into(
                v,
                o,
                chunk * chunk_len,
                depth,
                channels,
                alpha,
                space,
                dither,
            )
        });
    out
}

/// [`encode`] of the values at positions `first..` into `out`, on this thread.
#[allow(clippy::too_many_arguments)]
pub fn encode_into(
    values: &[f32],
    out: &mut [u16],
    first: usize,
    depth: Depth,
    channels: u32,
    alpha: Option<u32>,
    space: Space,
    dither: Option<u64>,
) {
    let m = depth.max();
    let th = thresholds(depth);
    for (k, (o, &v)) in out.iter_mut().zip(values).enumerate() {
        let at = first + k;
        let is_alpha = alpha == Some((at % channels as usize) as u32);
        let linear = space == Space::Linear && !is_alpha;
        *o = match dither {
            None if linear => {
                if v.is_nan() {
                    0
                } else {
                    th.partition_point(|&t| t <= v) as u16
                }
            }
            _ => {
                let e = if linear {
                    linear_to_srgb(v) as f64
                } else {
                    v as f64
                };
                let noise = dither.map_or(0.0, |s| to_unit(hash3(s, at as u64, 0x6469)) - 0.5);
                let q = (e * m + noise).round();
                if q.is_nan() {
                    0
                } else {
                    q.clamp(0.0, m) as u16
                }
            }
        };
    }
}

/// Mean squared error between two images of the same shape.
pub fn mse(a: &Image, b: &Image) -> Result<f64> {
    same_shape(a, b)?;
    let sum: f64 = a
        .data
        .iter()
        .zip(&b.data)
        .map(|(x, y)| {
            let d = *x as f64 - *y as f64;
            d * d
        })
        .sum();
    Ok(sum / a.data.len() as f64)
}

/// Peak signal-to-noise ratio in dB for values of peak 1: 10 log₁₀(1 / MSE) (∞ when equal).
pub fn psnr(mse: f64) -> f64 {
    -10.0 * mse.log10()
}

/// |a − b| per value.
pub fn error_map(a: &Image, b: &Image) -> Result<Image> {
    same_shape(a, b)?;
    let data = a
        .data
        .iter()
        .zip(&b.data)
        .map(|(x, y)| (x - y).abs())
        .collect();
    Image::from_vec(a.width, a.height, a.channels, data)
}

fn same_shape(a: &Image, b: &Image) -> Result<()> {
    if (a.width, a.height, a.channels) != (b.width, b.height, b.channels) {
        return Err(Error::invalid(
            "images",
            format!(
                "shapes differ: {}x{}x{} and {}x{}x{}",
                a.width, a.height, a.channels, b.width, b.height, b.channels
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_round_trip_and_thresholds() {
        for k in 0..=255u16 {
            let lin = decode(&[k], Depth::Eight, 1, None, Space::Linear);
            let back = encode(&lin, Depth::Eight, 1, None, Space::Linear, None);
            assert_eq!(back[0], k);
        }
        // thresholds give exactly round(255 · srgb(v))
        for i in 0..10_000 {
            let v = i as f32 / 9999.0;
            let direct = ((linear_to_srgb(v) as f64) * 255.0).round() as u16;
            assert_eq!(
                encode(&[v], Depth::Eight, 1, None, Space::Linear, None)[0],
                direct,
                "v={v}"
            );
        }
        assert_eq!(
            encode(
                &[-1.0, 2.0, f32::NAN],
                Depth::Sixteen,
                1,
                None,
                Space::Stored,
                None
            ),
            vec![0, 65535, 0]
        );
        // the alpha channel stays linear
        let d = decode(&[128u16, 128], Depth::Eight, 2, Some(1), Space::Linear);
        assert!((d[1] - 128.0 / 255.0).abs() < 1e-7 && d[0] < 0.25);
    }

    #[test]
    fn dither_is_unbiased() {
        let v = vec![0.3f32 / 255.0; 100_000];
        let q = encode(&v, Depth::Eight, 1, None, Space::Stored, Some(1));
        let mean = q.iter().map(|&x| x as f64).sum::<f64>() / q.len() as f64;
        // P(code 1) = 0.3; standard error sqrt(0.21/1e5) = 0.0015
        assert!((mean - 0.3).abs() < 0.006, "{mean}");
    }
}
