//! Writing point sets: CSV, whitespace-separated text and NumPy .npy (format 1.0, '<f8',
//! C order). Files are written to a temporary file beside the target and renamed into place,
//! so a failure never leaves a partial file. Floats are printed in the shortest form that
//! parses back to the same bits.

use crate::error::CliError;
use samplekit::PointSet;
use std::io::Write;
use std::path::Path;

/// Output formats by extension.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Csv,
    Txt,
    Npy,
}

pub fn format_of(path: &Path) -> Result<Format, CliError> {
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase())
        .as_deref()
    {
        Some("csv") => Ok(Format::Csv),
        Some("txt") => Ok(Format::Txt),
        Some("npy") => Ok(Format::Npy),
        _ => Err(format!(
            "output {} has an unknown extension; use .csv, .npy or .txt",
            path.display()
        )
        .into()),
    }
}

fn write_text(w: &mut impl Write, set: &PointSet, sep: &str) -> std::io::Result<()> {
    let mut line = String::new();
    for i in 0..set.n {
        line.clear();
        for (j, x) in set.row(i).iter().enumerate() {
            if j > 0 {
                line.push_str(sep);
            }
            line.push_str(&format!("{x:?}"));
        }
        line.push('\n');
        w.write_all(line.as_bytes())?;
    }
    Ok(())
}

/// The .npy bytes of the header for an (n, d) float64 array.
pub fn npy_header(n: usize, d: usize) -> Vec<u8> {
    npy_header_of("<f8", &[n, d])
}

/// The .npy header of a C-order array of dtype `descr` and `shape`.
pub fn npy_header_of(descr: &str, shape: &[usize]) -> Vec<u8> {
    let dims: Vec<String> = shape.iter().map(|v| v.to_string()).collect();
    let shape = if dims.len() == 1 {
        format!("({},)", dims[0])
    } else {
        format!("({})", dims.join(", "))
    };
    let dict = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
    let mut h = dict.into_bytes();
    // magic(6) + version(2) + len(2) + header, padded with spaces to a multiple of 64, ending in \n
    let total = 10 + h.len() + 1;
    let pad = (64 - total % 64) % 64;
    h.extend(std::iter::repeat_n(b' ', pad));
    h.push(b'\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend_from_slice(&(h.len() as u16).to_le_bytes());
    out.extend_from_slice(&h);
    out
}

fn write_npy(w: &mut impl Write, set: &PointSet) -> std::io::Result<()> {
    w.write_all(&npy_header(set.n, set.d))?;
    let mut buf = Vec::with_capacity(1 << 16);
    for chunk in set.data.chunks(8192) {
        buf.clear();
        for x in chunk {
            buf.extend_from_slice(&x.to_le_bytes());
        }
        w.write_all(&buf)?;
    }
    Ok(())
}

/// Writes a float32 array of `shape` as .npy, atomically.
pub fn write_npy_f32(path: &Path, shape: &[usize], data: &[f32]) -> Result<(), CliError> {
    atomic_write(path, |w| {
        w.write_all(&npy_header_of("<f4", shape))?;
        for chunk in data.chunks(16384) {
            let bytes: Vec<u8> = chunk.iter().flat_map(|x| x.to_le_bytes()).collect();
            w.write_all(&bytes)?;
        }
        Ok(())
    })
}

/// Writes `path` atomically via a temporary file in the same directory.
pub fn atomic_write(
    path: &Path,
    f: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> Result<(), CliError> {
    samplekit::files::atomic_write_with(path, f).map_err(|e| match e {
        samplekit::Error::Invalid { message, .. } => CliError::Message(message),
        e => e.into(),
    })
}

pub fn write(path: &Path, set: &PointSet) -> Result<(), CliError> {
    let fmt = format_of(path)?;
    atomic_write(path, |w| match fmt {
        Format::Csv => write_text(w, set, ","),
        Format::Txt => write_text(w, set, " "),
        Format::Npy => write_npy(w, set),
    })
}

pub fn write_stdout(set: &PointSet) -> Result<(), CliError> {
    let stdout = std::io::stdout();
    let mut w = std::io::BufWriter::new(stdout.lock());
    match write_text(&mut w, set, ",").and_then(|_| w.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(format!("cannot write to stdout: {e}").into()),
    }
}
