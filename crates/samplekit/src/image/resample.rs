//! Separable image resampling (pbrt 4th ed., §8.8 and the chapter's "reconstruct, then sample
//! again"): output pixel i of an axis of n → m pixels has its centre at c = (i + ½)·n/m in input
//! coordinates; input pixel j (centre j + ½) gets the weight f₁((j + ½ − c)/s) with
//! s = max(n/m, 1), the filter widened by the scale when downsampling so that it removes what
//! the coarser grid cannot hold (antialiasing); the weights of each output pixel are normalised
//! to sum to one. Taps past the border follow the [`Edge`] rule. Rows first, then columns;
//! each pass parallel over rows, the same result on any number of threads.
//!
//! Alpha (the last channel of 2- and 4-channel images) is premultiplied before filtering and
//! divided out after, so transparent pixels do not bleed their colour.

use super::{Depth, Image, Space};
use crate::error::{Error, Result};
use crate::filter::Filter;
use rayon::prelude::*;

/// What lies beyond the image border.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Edge {
    /// The nearest border pixel repeats.
    Clamp,
    /// The image tiles the plane.
    Wrap,
    /// Zero (the weights still sum to one over all taps, so borders darken).
    Black,
    /// No pixels: taps outside are dropped and the rest renormalized to sum to one
    /// (Pillow's rule).
    Renormalize,
}

impl Edge {
    /// `clamp`, `wrap`, `black` or `renormalize`.
    pub fn parse(name: &str) -> Result<Edge> {
        match name {
            "clamp" => Ok(Edge::Clamp),
            "wrap" => Ok(Edge::Wrap),
            "black" => Ok(Edge::Black),
            "renormalize" => Ok(Edge::Renormalize),
            _ => Err(Error::unknown(
                "edge mode",
                name,
                &["clamp", "wrap", "black", "renormalize"],
            )),
        }
    }
}

/// The taps of one axis: for output i, `index[off[i]..off[i+1]]` and the matching weights.
#[derive(Debug, Clone)]
pub struct Taps {
    off: Vec<usize>,
    index: Vec<u32>,
    weight: Vec<f32>,
}

impl Taps {
    /// The weights of an axis of `n` input pixels resampled to `m`.
    pub fn new(n: u32, m: u32, filter: &Filter, edge: Edge) -> Taps {
        let scale = n as f64 / m as f64;
        let s = scale.max(1.0);
        let support = filter.radius() * s;
        let mut off = Vec::with_capacity(m as usize + 1);
        let mut index = Vec::new();
        let mut weight = Vec::new();
        off.push(0);
        let mut w64 = Vec::new();
        for i in 0..m {
            let c = (i as f64 + 0.5) * scale;
            let lo = (c - support - 0.5).ceil() as i64;
            let hi = (c + support - 0.5).floor() as i64;
            w64.clear();
            let mut sum = 0.0;
            let start = index.len();
            for j in lo..=hi {
                let w = filter.evaluate_1d((j as f64 + 0.5 - c) / s);
                let inside = (0..n as i64).contains(&j);
                if inside || edge != Edge::Renormalize {
                    sum += w;
                }
                let src = match edge {
                    Edge::Clamp => Some(j.clamp(0, n as i64 - 1)),
                    Edge::Wrap => Some(j.rem_euclid(n as i64)),
                    Edge::Black | Edge::Renormalize => inside.then_some(j),
                };
                if let (Some(src), true) = (src, w != 0.0) {
                    // merge repeated indices (clamped or wrapped taps)
                    if let Some(k) = index[start..].iter().position(|&x| x == src as u32) {
                        w64[k] += w;
                    } else {
                        index.push(src as u32);
                        w64.push(w);
                    }
                }
            }
            let norm = if sum != 0.0 { 1.0 / sum } else { 0.0 };
            weight.extend(w64.iter().map(|w| (w * norm) as f32));
            off.push(index.len());
        }
        Taps { off, index, weight }
    }

    fn of(&self, i: usize) -> (&[u32], &[f32]) {
        let (a, b) = (self.off[i], self.off[i + 1]);
        (&self.index[a..b], &self.weight[a..b])
    }
}

/// `img` resampled to `size` = [w, h] with `filter` (any channel count; alpha premultiplied
/// for 2 and 4 channels when `alpha` is true). The output's shape is checked against
/// `memory_limit`.
///
/// ```
/// use samplekit::filter::Filter;
/// use samplekit::image::resample::{resample, Edge};
/// use samplekit::image::Image;
/// use samplekit::Options;
///
/// // a 4×2 grey ramp halved with a box filter: each output pixel averages two columns
/// let img = Image::from_vec(4, 2, 1, vec![0.0, 0.25, 0.5, 0.75, 0.0, 0.25, 0.5, 0.75])?;
/// let bx = Filter::new("box", &Options::new())?;
/// let half = resample(&img, [2, 1], &bx, Edge::Clamp, false, 1 << 20)?;
/// assert_eq!(half.data, vec![0.125, 0.625]);
/// # Ok::<(), samplekit::Error>(())
/// ```
pub fn resample(
    img: &Image,
    size: [u32; 2],
    filter: &Filter,
    edge: Edge,
    alpha: bool,
    memory_limit: u64,
) -> Result<Image> {
    let c = img.channels as usize;
    let row = img.row_len();
    check_memory(
        filter,
        img.channels,
        [img.width, img.height],
        size,
        4,
        memory_limit,
    )?;
    let mut out = crate::memory::try_zeroed(size[0] as usize * size[1] as usize * c)?;
    run(
        [img.width, img.height, img.channels],
        size,
        filter,
        edge,
        alpha,
        false,
        |y, dst| dst.copy_from_slice(&img.data[y * row..(y + 1) * row]),
        &mut out,
        |src, dst| dst.copy_from_slice(src),
    )?;
    Image::from_vec(size[0], size[1], img.channels, out)
}

/// Resampling of integer codes (`shape` = [w, h, channels], row-major, interleaved): decoded
/// row by row ([`super::decode`], sRGB to linear for [`Space::Linear`]), filtered, encoded row
/// by row ([`super::encode`]); the same depth back. One pass over the input, no full-size
/// float copy. The intermediate (after the row pass) is clamped to the code range [0, 1], as
/// an integer intermediate would be (Pillow's): ringing at an edge does not add up across the
/// two passes.
#[allow(clippy::too_many_arguments)]
pub fn resample_codes<T: Copy + Into<u32> + Sync>(
    codes: &[T],
    depth: Depth,
    shape: [u32; 3],
    size: [u32; 2],
    filter: &Filter,
    edge: Edge,
    space: Space,
    alpha: bool,
    memory_limit: u64,
) -> Result<Vec<u16>> {
    let [w, h, c] = shape;
    super::check_shape(w, h, c, u64::MAX)?;
    let n = w as usize * h as usize * c as usize;
    if codes.len() != n {
        return Err(Error::invalid(
            "image",
            format!("{} values for a {w}x{h}x{c} image (needs {n})", codes.len()),
        ));
    }
    let a = (alpha && matches!(c, 2 | 4)).then(|| c - 1);
    let row = w as usize * c as usize;
    check_memory(filter, c, [w, h], size, 2, memory_limit)?;
    let mut out = crate::memory::try_zeroed(size[0] as usize * size[1] as usize * c as usize)?;
    run(
        shape,
        size,
        filter,
        edge,
        alpha,
        true,
        |y, dst| super::decode_into(&codes[y * row..(y + 1) * row], dst, depth, c, a, space),
        &mut out,
        |src, dst| super::encode_into(src, dst, 0, depth, c, a, space, None),
    )?;
    Ok(out)
}

/// Checks the output's shape, that the filter reaches an input pixel from every output pixel,
/// then that the output (`out_bytes` per value) and the f32
/// intermediate of the row pass (`size[0]` × `h0`) fit in `memory_limit` together.
fn check_memory(
    filter: &Filter,
    channels: u32,
    [w0, h0]: [u32; 2],
    size: [u32; 2],
    out_bytes: u128,
    memory_limit: u64,
) -> Result<()> {
    super::check_shape(size[0], size[1], channels, u64::MAX)?;
    let values = |h: u32| size[0] as u128 * h as u128 * channels as u128;
    // every output pixel needs an input pixel centre within the filter's support (r × the
    // downscaling factor, at least r): r·s >= 1/2 on both axes
    let s = (w0 as f64 / size[0] as f64)
        .min(h0 as f64 / size[1] as f64)
        .max(1.0);
    if filter.radius() * s < 0.5 {
        return Err(Error::range(
            "radius",
            filter.radius(),
            format!(
                "at least {} pixels for this scale, or some output pixels have no input pixel \
                 within the filter",
                0.5 / s
            ),
        ));
    }
    crate::memory::check_for(
        "the resampling's buffers",
        values(size[1]) * out_bytes + values(h0) * 4,
        memory_limit,
        crate::memory::ASK_LESS,
    )
}

/// The two passes: `load(y, row)` fills input row y as f32; `store(row, out)` converts each
/// finished output row (alpha divided out) into the output type; `clamp_mid` clamps the
/// intermediate to [0, 1].
#[allow(clippy::too_many_arguments)]
fn run<O: Send + Default + Copy>(
    shape: [u32; 3],
    size: [u32; 2],
    filter: &Filter,
    edge: Edge,
    alpha: bool,
    clamp_mid: bool,
    load: impl Fn(usize, &mut [f32]) + Sync,
    out: &mut [O],
    store: impl Fn(&[f32], &mut [O]) + Sync,
) -> Result<()> {
    let [w0, h0, channels] = shape;
    let c = channels as usize;
    super::check_shape(size[0], size[1], channels, u64::MAX)?;
    let (w1, h1) = (size[0] as usize, size[1] as usize);
    let premultiply = alpha && (c == 2 || c == 4);
    // Rows: h0 rows of w0 → w1, each input row loaded (and premultiplied) on the fly.
    let tx = Taps::new(w0, size[0], filter, edge);
    let mut mid: Vec<f32> = crate::memory::try_zeroed(w1 * h0 as usize * c)?;
    mid.par_chunks_mut(w1 * c).enumerate().for_each_init(
        || vec![0f32; w0 as usize * c],
        |row, (y, dst)| {
            load(y, row);
            if premultiply {
                for p in row.chunks_exact_mut(c) {
                    let a = p[c - 1];
                    for v in &mut p[..c - 1] {
                        *v *= a;
                    }
                }
            }
            match c {
                1 => row_pass::<1>(&tx, row, dst),
                3 => row_pass::<3>(&tx, row, dst),
                4 => row_pass::<4>(&tx, row, dst),
                _ => row_pass_any(&tx, row, dst, c),
            }
            if clamp_mid {
                for v in dst.iter_mut() {
                    *v = v.clamp(0.0, 1.0);
                }
            }
        },
    );
    // Columns: each output row is a weighted sum of whole intermediate rows.
    let ty = Taps::new(h0, size[1], filter, edge);
    let stride = w1 * c;
    debug_assert_eq!(out.len(), stride * h1);
    out.par_chunks_mut(stride).enumerate().for_each_init(
        || vec![0f32; stride],
        |orow, (y, dst)| {
            orow.fill(0.0);
            let (idx, wts) = ty.of(y);
            for (&j, &w) in idx.iter().zip(wts) {
                let r = &mid[j as usize * stride..(j as usize + 1) * stride];
                for (o, v) in orow.iter_mut().zip(r) {
                    *o += w * v;
                }
            }
            if premultiply {
                for p in orow.chunks_mut(c) {
                    let a = p[c - 1];
                    let inv = if a > 0.0 { 1.0 / a } else { 0.0 };
                    for v in &mut p[..c - 1] {
                        *v *= inv;
                    }
                }
            }
            store(orow, dst);
        },
    );
    Ok(())
}

fn row_pass<const C: usize>(t: &Taps, row: &[f32], out: &mut [f32]) {
    for (i, o) in out.chunks_exact_mut(C).enumerate() {
        let (idx, wts) = t.of(i);
        let mut acc = [0f32; C];
        for (&j, &w) in idx.iter().zip(wts) {
            let p = &row[j as usize * C..j as usize * C + C];
            for k in 0..C {
                acc[k] += w * p[k];
            }
        }
        o.copy_from_slice(&acc);
    }
}

fn row_pass_any(t: &Taps, row: &[f32], out: &mut [f32], c: usize) {
    for (i, o) in out.chunks_exact_mut(c).enumerate() {
        let (idx, wts) = t.of(i);
        for (&j, &w) in idx.iter().zip(wts) {
            for (k, v) in o.iter_mut().enumerate() {
                *v += w * row[j as usize * c + k];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::options::Options;

    fn filter(name: &str) -> Filter {
        Filter::new(name, &Options::new()).unwrap()
    }

    #[test]
    fn weights_sum_to_one_and_stay_in_range() {
        for (n, m) in [(100, 37), (37, 100), (64, 64), (5, 1)] {
            for edge in [Edge::Clamp, Edge::Wrap, Edge::Renormalize] {
                let t = Taps::new(n, m, &filter("lanczos"), edge);
                for i in 0..m as usize {
                    let (idx, w) = t.of(i);
                    let s: f64 = w.iter().map(|&x| x as f64).sum();
                    assert!((s - 1.0).abs() < 1e-6, "{n}->{m} {i}: {s}");
                    assert!(idx.iter().all(|&j| j < n));
                }
            }
        }
    }

    #[test]
    fn constant_and_identity() {
        let img = Image::from_vec(
            13,
            7,
            3,
            (0..13 * 7 * 3).map(|k| (k % 17) as f32 / 16.0).collect(),
        )
        .unwrap();
        let same = resample(
            &img,
            [13, 7],
            &filter("lanczos"),
            Edge::Clamp,
            true,
            u64::MAX,
        )
        .unwrap();
        for (a, b) in img.data.iter().zip(&same.data) {
            assert!((a - b).abs() < 1e-6);
        }
        let flat = Image::from_vec(20, 10, 1, vec![0.25; 200]).unwrap();
        for f in ["box", "triangle", "gaussian", "mitchell", "lanczos", "sinc"] {
            for size in [[7, 3], [55, 31]] {
                let r = resample(&flat, size, &filter(f), Edge::Clamp, false, u64::MAX).unwrap();
                assert!(r.data.iter().all(|&v| (v - 0.25).abs() < 1e-6), "{f}");
            }
        }
    }
}
