//! Reading point sets: CSV or whitespace-separated text (optional header line, `#` comments,
//! blank lines skipped) and NumPy .npy ('<f8' or '<f4', C or Fortran order, 1D or 2D). Every
//! problem is an error that names the file and the line or row: ragged rows, values that are
//! not numbers, NaN/inf, values outside [0, 1], an empty file.

use samplekit::PointSet;
use std::path::Path;

pub fn read(path: &Path) -> Result<PointSet, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase());
    let set = match ext.as_deref() {
        Some("npy") => read_npy(&bytes).map_err(|e| format!("{}: {e}", path.display()))?,
        Some("csv") | Some("txt") | Some("dat") | None => {
            let text = std::str::from_utf8(&bytes)
                .map_err(|_| format!("{} is not UTF-8 text", path.display()))?;
            read_text(text).map_err(|e| format!("{}: {e}", path.display()))?
        }
        Some(other) => {
            return Err(format!(
                "input {} has an unknown extension .{other}; use .csv, .txt or .npy",
                path.display()
            ))
        }
    };
    check_values(&set).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(set)
}

fn check_values(set: &PointSet) -> Result<(), String> {
    if set.n == 0 {
        return Err("contains no points".into());
    }
    for i in 0..set.n {
        for (k, &x) in set.row(i).iter().enumerate() {
            if !x.is_finite() {
                return Err(format!(
                    "row {} column {k} is {x}, not a finite number",
                    i + 1
                ));
            }
            if !(0.0..=1.0).contains(&x) {
                return Err(format!("row {} column {k} is {x}, outside [0, 1]", i + 1));
            }
        }
    }
    Ok(())
}

pub fn read_text(text: &str) -> Result<PointSet, String> {
    let mut data = Vec::new();
    let mut d = 0usize;
    let mut n = 0usize;
    let mut first = true;
    for (lineno, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = line
            .split(|c: char| c == ',' || c.is_whitespace())
            .filter(|f| !f.is_empty())
            .collect();
        let parsed: Result<Vec<f64>, _> = fields.iter().map(|f| f.parse::<f64>()).collect();
        let values = match parsed {
            Ok(v) => v,
            Err(_) if first && fields.iter().any(|f| f.parse::<f64>().is_err()) => {
                // a header line
                first = false;
                continue;
            }
            Err(_) => {
                let bad = fields
                    .iter()
                    .find(|f| f.parse::<f64>().is_err())
                    .unwrap_or(&"");
                return Err(format!("line {}: '{bad}' is not a number", lineno + 1));
            }
        };
        first = false;
        if d == 0 {
            d = values.len();
        } else if values.len() != d {
            return Err(format!(
                "line {}: {} values, but the first row has {d}",
                lineno + 1,
                values.len()
            ));
        }
        if let Some(k) = values.iter().position(|x| !x.is_finite()) {
            return Err(format!(
                "line {}: column {k} is {}, not a finite number",
                lineno + 1,
                values[k]
            ));
        }
        if let Some(k) = values.iter().position(|x| !(0.0..=1.0).contains(x)) {
            return Err(format!(
                "line {}: column {k} is {}, outside [0, 1]",
                lineno + 1,
                values[k]
            ));
        }
        data.extend(values);
        n += 1;
    }
    Ok(PointSet {
        n,
        d: d.max(1),
        data,
    })
}

pub fn read_npy(bytes: &[u8]) -> Result<PointSet, String> {
    if bytes.len() < 10 || &bytes[..6] != b"\x93NUMPY" {
        return Err("not a .npy file (bad magic)".into());
    }
    let (hlen, start) = match bytes[6] {
        1 => (u16::from_le_bytes([bytes[8], bytes[9]]) as usize, 10),
        2 | 3 if bytes.len() >= 12 => (
            u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize,
            12,
        ),
        v => return Err(format!("unsupported .npy version {v}")),
    };
    let header = bytes
        .get(start..start + hlen)
        .and_then(|h| std::str::from_utf8(h).ok())
        .ok_or("truncated .npy header")?;
    let field = |key: &str| -> Option<&str> {
        let at = header.find(&format!("'{key}'"))?;
        let rest = header[at + key.len() + 2..]
            .trim_start()
            .strip_prefix(':')?
            .trim_start();
        Some(rest)
    };
    let descr = field("descr").ok_or("no 'descr' in the .npy header")?;
    let width = if descr.starts_with("'<f8'") || descr.starts_with("'float64'") {
        8
    } else if descr.starts_with("'<f4'") {
        4
    } else {
        return Err(format!(
            "dtype {} is not supported; save float64 ('<f8') or float32",
            descr.split(',').next().unwrap_or(descr)
        ));
    };
    let fortran = field("fortran_order")
        .map(|v| v.starts_with("True"))
        .unwrap_or(false);
    let shape_text = field("shape").ok_or("no 'shape' in the .npy header")?;
    let inner = shape_text
        .strip_prefix('(')
        .and_then(|s| s.split(')').next())
        .ok_or("bad 'shape' in the .npy header")?;
    let dims: Vec<usize> = inner
        .split(',')
        .map(|t| t.trim())
        .filter(|t| !t.is_empty())
        .map(|t| t.parse::<usize>())
        .collect::<Result<_, _>>()
        .map_err(|_| "bad 'shape' in the .npy header")?;
    let (n, d) = match dims.as_slice() {
        [n] => (*n, 1),
        [n, d] => (*n, *d),
        _ => return Err(format!("shape {dims:?}: a 1D or 2D array is needed")),
    };
    let count = n.checked_mul(d).ok_or("shape too large")?;
    let body = &bytes[start + hlen..];
    if body.len() < count.saturating_mul(width) {
        return Err(format!(
            "truncated: {count} values of {width} bytes declared, {} bytes present",
            body.len()
        ));
    }
    let value = |k: usize| -> f64 {
        let b = &body[k * width..(k + 1) * width];
        if width == 8 {
            f64::from_le_bytes(b.try_into().unwrap_or([0; 8]))
        } else {
            f32::from_le_bytes(b.try_into().unwrap_or([0; 4])) as f64
        }
    };
    let mut data = vec![0.0; count];
    for i in 0..n {
        for k in 0..d {
            data[i * d + k] = if fortran {
                value(k * n + i)
            } else {
                value(i * d + k)
            };
        }
    }
    Ok(PointSet { n, d, data })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_formats() {
        let s = read_text("x,y\n0.1,0.2\n\n# c\n0.3, 0.4\n").unwrap();
        assert_eq!((s.n, s.d), (2, 2));
        assert_eq!(s.data, vec![0.1, 0.2, 0.3, 0.4]);
        let s = read_text("0.5 0.25\t0.125\n").unwrap();
        assert_eq!((s.n, s.d), (1, 3));
        assert!(read_text("0.1,0.2\n0.3\n").unwrap_err().contains("line 2"));
        assert!(read_text("0.1,0.2\n0.3,abc\n")
            .unwrap_err()
            .contains("line 2: 'abc'"));
        assert!(read_text("0.1,nan\n")
            .unwrap_err()
            .contains("not a finite number"));
        assert!(read_text("0.1,1.5\n")
            .unwrap_err()
            .contains("outside [0, 1]"));
    }
}
