//! Reading point sets: CSV or whitespace-separated text (optional header line, `#` comments,
//! blank lines skipped) and NumPy .npy ('<f8' or '<f4', C or Fortran order, 1D or 2D). Every
//! problem is an error that names the file and the line or row: ragged rows, values that are
//! not numbers, NaN/inf, values outside [0, 1], an empty file.

use crate::error::CliError;
use samplekit::PointSet;
use std::path::Path;

pub fn read(path: &Path) -> Result<PointSet, CliError> {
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
            )
            .into())
        }
    };
    check_values(&set).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(set)
}

fn check_values(set: &PointSet) -> Result<(), CliError> {
    if set.n == 0 {
        return Err("contains no points".into());
    }
    for i in 0..set.n {
        for (k, &x) in set.row(i).iter().enumerate() {
            if !x.is_finite() {
                return Err(format!("row {} column {k} is {x}, not a finite number", i + 1).into());
            }
            if !(0.0..=1.0).contains(&x) {
                return Err(format!("row {} column {k} is {x}, outside [0, 1]", i + 1).into());
            }
        }
    }
    Ok(())
}

pub fn read_text(text: &str) -> Result<PointSet, CliError> {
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
            Err(_) if first && fields.iter().all(|f| f.parse::<f64>().is_err()) => {
                // a header line
                first = false;
                continue;
            }
            Err(_) => {
                let bad = fields
                    .iter()
                    .find(|f| f.parse::<f64>().is_err())
                    .unwrap_or(&"");
                return Err(format!("line {}: '{bad}' is not a number", lineno + 1).into());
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
            )
            .into());
        }
        if let Some(k) = values.iter().position(|x| !x.is_finite()) {
            return Err(format!(
                "line {}: column {k} is {}, not a finite number",
                lineno + 1,
                values[k]
            )
            .into());
        }
        if let Some(k) = values.iter().position(|x| !(0.0..=1.0).contains(x)) {
            return Err(format!(
                "line {}: column {k} is {}, outside [0, 1]",
                lineno + 1,
                values[k]
            )
            .into());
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

/// A .npy array of float64 or float32 (either byte order, C or Fortran order), 1D (n points
/// of one coordinate) or 2D (n × d), read by `npyz`; the declared size is checked against the
/// file's length before anything is allocated.
pub fn read_npy(bytes: &[u8]) -> Result<PointSet, CliError> {
    let npy = npyz::NpyFile::new(bytes).map_err(|e| format!("not a readable .npy file: {e}"))?;
    let shape: Vec<u64> = npy.shape().to_vec();
    let (n, d) = match shape[..] {
        [n] => (n, 1),
        [n, d] => (n, d),
        _ => return Err(format!("shape {shape:?}: a 1D or 2D array is needed").into()),
    };
    let dtype = npy.dtype();
    let width = match &dtype {
        npyz::DType::Plain(t) if t.type_char() == npyz::TypeChar::Float => t.size_field(),
        _ => 0,
    };
    if width != 8 && width != 4 {
        return Err(format!(
            "dtype {} is not supported; save float64 ('<f8') or float32",
            dtype.descr()
        )
        .into());
    }
    let count = n
        .checked_mul(d)
        .filter(|c| c.saturating_mul(width) <= bytes.len() as u64)
        .ok_or_else(|| {
            format!(
                "truncated: shape {shape:?} of {width}-byte values needs more than the file's {} bytes",
                bytes.len()
            )
        })?;
    let fortran = npy.order() == npyz::Order::Fortran;
    let truncated = |e: std::io::Error| format!("truncated or unreadable .npy data: {e}");
    let values: Vec<f64> = if width == 8 {
        npy.into_vec::<f64>().map_err(truncated)?
    } else {
        let v: Vec<f32> = npy.into_vec().map_err(truncated)?;
        v.into_iter().map(f64::from).collect()
    };
    let (n, d) = (n as usize, d as usize);
    if values.len() as u64 != count {
        return Err(format!("{} values read, {count} declared", values.len()).into());
    }
    let data = if fortran && d > 1 {
        let mut t = vec![0.0; values.len()];
        for i in 0..n {
            for k in 0..d {
                t[i * d + k] = values[k * n + i];
            }
        }
        t
    } else {
        values
    };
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
        assert!(read_text("0.1,0.2\n0.3\n")
            .unwrap_err()
            .to_string()
            .contains("line 2"));
        assert!(read_text("0.1,0.2\n0.3,abc\n")
            .unwrap_err()
            .to_string()
            .contains("line 2: 'abc'"));
        assert!(read_text("0.1,nan\n")
            .unwrap_err()
            .to_string()
            .contains("not a finite number"));
        assert!(read_text("0.1,1.5\n")
            .unwrap_err()
            .to_string()
            .contains("outside [0, 1]"));
    }

    fn npy(descr: &str, shape: &[usize], fortran: bool, body: &[u8]) -> Vec<u8> {
        let mut h = crate::output::npy_header_of(descr, shape);
        if fortran {
            // the same header length: "True " (the padding absorbs the space)
            let at = h.windows(5).position(|w| w == b"False").unwrap();
            h.splice(at..at + 5, *b"True ");
        }
        h.extend_from_slice(body);
        h
    }

    #[test]
    fn npy_dtypes_orders_and_damage() {
        let v = [0.125f64, 0.25, 0.5, 0.75, 1.0, 0.0];
        let le: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
        let be: Vec<u8> = v.iter().flat_map(|x| x.to_be_bytes()).collect();
        let f4: Vec<u8> = v.iter().flat_map(|&x| (x as f32).to_le_bytes()).collect();
        for (descr, body) in [("<f8", &le), (">f8", &be), ("<f4", &f4)] {
            let s = read_npy(&npy(descr, &[3, 2], false, body)).unwrap();
            assert_eq!((s.n, s.d, s.data.as_slice()), (3, 2, &v[..]), "{descr}");
        }
        // Fortran order: column-major storage, read back as rows
        let s = read_npy(&npy("<f8", &[2, 3], true, &le)).unwrap();
        assert_eq!(s.data, vec![0.125, 0.5, 1.0, 0.25, 0.75, 0.0]);
        let s = read_npy(&npy("<f8", &[6], false, &le)).unwrap();
        assert_eq!((s.n, s.d), (6, 1));
        // truncated bodies, huge declared shapes, other dtypes and shapes, bad magic
        let e = read_npy(&npy("<f8", &[3, 2], false, &le[..40]))
            .unwrap_err()
            .to_string();
        assert!(e.contains("truncated"), "{e}");
        let e = read_npy(&npy("<f8", &[1 << 40, 1 << 30], false, &le))
            .unwrap_err()
            .to_string();
        assert!(e.contains("truncated"), "{e}");
        let e = read_npy(&npy("<i8", &[3, 2], false, &le))
            .unwrap_err()
            .to_string();
        assert!(e.contains("dtype '<i8'") && e.contains("float64"), "{e}");
        let e = read_npy(&npy("<f8", &[1, 3, 2], false, &le))
            .unwrap_err()
            .to_string();
        assert!(e.contains("1D or 2D"), "{e}");
        let e = read_npy(b"not an npy file at all").unwrap_err().to_string();
        assert!(e.contains("not a readable .npy"), "{e}");
    }
}
