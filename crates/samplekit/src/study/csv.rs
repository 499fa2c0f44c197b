//! The study's CSV text: one row per task, floats in Rust's shortest round-trip form
//! (`{:e}`), so a value read back is the value computed, bit for bit. Fields with a comma,
//! a quote or a line break are quoted (RFC 4180).

use super::{Kind, Row, Spec, SummaryRow};
use crate::error::{Error, Result};

/// The columns of a study's rows.
pub const CSV_HEADER: &str = "task,pattern,d,measure,kind,n,seed,value,exact,error,seconds,failure";

/// The columns of a study's summary.
pub const SUMMARY_HEADER: &str =
    "pattern,d,measure,n,statistic,value,count,slope,slope_se,slope_low,slope_high";

fn field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn num(v: f64) -> String {
    if v.is_nan() {
        String::new()
    } else {
        format!("{v:e}")
    }
}

fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), num)
}

/// The rows as CSV lines (no header), each ending in a newline.
pub fn rows_csv(spec: &Spec, rows: &[Row]) -> String {
    let mut out = String::new();
    for r in rows {
        let t = spec.task(r.task);
        let kind = match t.kind {
            Kind::Integrand => "integrand",
            Kind::Metric => "metric",
            Kind::Scene => "scene",
        };
        out += &format!(
            "{},{},{},{},{kind},{},{},{},{},{},{:.6},{}\n",
            r.task,
            field(&t.pattern.label),
            t.d,
            field(t.measure),
            t.n,
            t.seed,
            num(r.value),
            opt(r.exact),
            opt(r.error),
            r.seconds,
            field(r.failure.as_deref().unwrap_or(""))
        );
    }
    out
}

/// Splits one CSV record into fields (quotes as written by this module).
fn split(line: &str) -> Result<Vec<String>> {
    let mut fields = Vec::new();
    let mut cur = String::new();
    let mut chars = line.chars().peekable();
    let mut quoted = false;
    while let Some(c) = chars.next() {
        match (quoted, c) {
            (true, '"') if chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            (true, '"') => quoted = false,
            (false, '"') if cur.is_empty() => quoted = true,
            (false, ',') => fields.push(std::mem::take(&mut cur)),
            (_, c) => cur.push(c),
        }
    }
    if quoted {
        return Err(Error::invalid("csv", format!("unclosed quote in {line:?}")));
    }
    fields.push(cur);
    Ok(fields)
}

/// Records of CSV text, keeping line breaks inside quotes.
fn records(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    for line in text.split_inclusive('\n') {
        cur += line;
        if cur.matches('"').count().is_multiple_of(2) {
            let rec = cur.trim_end_matches(['\n', '\r']).to_string();
            if !rec.is_empty() {
                out.push(rec);
            }
            cur.clear();
        }
    }
    if !cur.trim().is_empty() {
        out.push(cur);
    }
    out
}

/// Reads rows written by [`super::run_chunk`] (a header line, if present, is skipped) and
/// checks each against the spec: a row of another study is an error.
pub fn parse_rows(spec: &Spec, text: &str) -> Result<Vec<Row>> {
    let bad = |rec: &str, what: &str| Error::invalid("results", format!("{what} in row {rec:?}"));
    let f = |s: &str| -> std::result::Result<Option<f64>, std::num::ParseFloatError> {
        if s.is_empty() {
            Ok(None)
        } else {
            s.parse().map(Some)
        }
    };
    let mut rows = Vec::new();
    for rec in records(text) {
        if rec == CSV_HEADER {
            continue;
        }
        let v = split(&rec)?;
        if v.len() != 12 {
            return Err(bad(&rec, "not 12 fields"));
        }
        let task: u64 = v[0].parse().map_err(|_| bad(&rec, "a bad task index"))?;
        if task >= spec.task_count() {
            return Err(bad(&rec, "a task index beyond this study"));
        }
        let t = spec.task(task);
        if v[1] != t.pattern.label
            || v[2] != t.d.to_string()
            || v[3] != t.measure
            || v[5] != t.n.to_string()
            || v[6] != t.seed.to_string()
        {
            return Err(bad(&rec, "a task of another study"));
        }
        let value = f(&v[7]).map_err(|_| bad(&rec, "a bad value"))?;
        rows.push(Row {
            task,
            value: value.unwrap_or(f64::NAN),
            exact: f(&v[8]).map_err(|_| bad(&rec, "a bad exact value"))?,
            error: f(&v[9]).map_err(|_| bad(&rec, "a bad error"))?,
            seconds: f(&v[10])
                .map_err(|_| bad(&rec, "bad seconds"))?
                .unwrap_or(0.0),
            failure: (!v[11].is_empty()).then(|| v[11].clone()),
        });
    }
    Ok(rows)
}

/// The summary as CSV text with its header.
pub fn summary_csv(rows: &[SummaryRow]) -> String {
    let mut out = format!("{SUMMARY_HEADER}\n");
    for r in rows {
        out += &format!(
            "{},{},{},{},{},{},{},{},{},{},{}\n",
            field(&r.pattern),
            r.d,
            field(&r.measure),
            r.n,
            r.statistic,
            num(r.value),
            r.count,
            num(r.slope),
            num(r.slope_se),
            num(r.slope_low),
            num(r.slope_high)
        );
    }
    out
}
