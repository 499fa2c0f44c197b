//! Reading TOML descriptions (`samplekit report`, `samplekit study`) with errors that name
//! the key, the allowed values and the line: `FILE:LINE: message`.

use crate::error::CliError;
use samplekit::{points, Choice, OptionSpec, Options, Value};
use std::ops::Range;
use toml::Spanned;

pub type S<T> = Spanned<T>;

/// Parses `text` into `T`; a syntax error or an unknown key names its line.
pub fn parse<T: serde::de::DeserializeOwned>(src: &Source, text: &str) -> Result<T, CliError> {
    toml::from_str(text).map_err(|e| match e.span() {
        Some(span) => src.at(span, e.message()),
        None => format!("{}: {}", src.file, e.message()).into(),
    })
}

/// Turns byte spans into `FILE:LINE: ` prefixes.
pub struct Source<'a> {
    pub file: String,
    pub text: &'a str,
}

impl Source<'_> {
    pub fn at(&self, span: Range<usize>, msg: impl std::fmt::Display) -> CliError {
        let line = self.text[..span.start.min(self.text.len())]
            .matches('\n')
            .count()
            + 1;
        CliError::Message(format!("{}:{line}: {msg}", self.file))
    }
}

/// An integer key in `lo..=hi`.
pub fn int_in(
    src: &Source,
    key: &str,
    v: &Option<S<i64>>,
    default: i64,
    lo: i64,
    hi: i64,
) -> Result<i64, CliError> {
    match v {
        None => Ok(default),
        Some(s) if (lo..=hi).contains(s.get_ref()) => Ok(*s.get_ref()),
        Some(s) => Err(src.at(
            s.span(),
            format!("{key} = {} is out of range: {lo}..={hi}", s.get_ref()),
        )),
    }
}

pub fn option_value(
    src: &Source,
    span: Range<usize>,
    key: &str,
    v: &toml::Value,
) -> Result<Value, CliError> {
    Ok(match v {
        toml::Value::Boolean(b) => Value::Bool(*b),
        toml::Value::Integer(i) => Value::Int(*i),
        toml::Value::Float(x) => Value::Float(*x),
        toml::Value::String(s) => Value::Str(s.clone()),
        toml::Value::Array(items) if items.iter().all(|i| i.is_integer()) => {
            Value::IntList(items.iter().filter_map(|i| i.as_integer()).collect())
        }
        toml::Value::Array(items) => Value::FloatList(
            items
                .iter()
                .map(|i| i.as_float().or_else(|| i.as_integer().map(|x| x as f64)))
                .collect::<Option<Vec<f64>>>()
                .ok_or_else(|| {
                    src.at(
                        span.clone(),
                        format!("option {key}: a list must hold numbers"),
                    )
                })?,
        ),
        other => {
            return Err(src.at(
                span,
                format!(
                    "option {key} is a {}: not a bool, number, string or list of numbers",
                    other.type_str()
                ),
            ))
        }
    })
}

/// `"name"` or `{ name = "...", option = value, ... }`, checked against the owner's listing.
pub fn choice(
    src: &Source,
    what: &str,
    entry: &S<toml::Value>,
    lookup: impl Fn(&str) -> Result<(&'static str, &'static [OptionSpec]), samplekit::Error>,
) -> Result<Choice, CliError> {
    let span = entry.span();
    let (name, table) = match entry.get_ref() {
        toml::Value::String(s) => (s.clone(), None),
        toml::Value::Table(t) => match t.get("name") {
            Some(toml::Value::String(s)) => (s.clone(), Some(t)),
            _ => return Err(src.at(span, format!("a {what} table needs name = \"...\""))),
        },
        other => {
            return Err(src.at(
                span,
                format!(
                    "a {what} is a name or a table with a name, not a {}",
                    other.type_str()
                ),
            ))
        }
    };
    let (name, specs) = lookup(&name).map_err(|e| src.at(span.clone(), e))?;
    let mut pairs = Vec::new();
    for (k, v) in table.into_iter().flatten().filter(|(k, _)| *k != "name") {
        pairs.push((k.clone(), option_value(src, span.clone(), k, v)?));
    }
    let options = Options::from_pairs(&format!("{what} '{name}'"), specs, pairs)
        .map_err(|e| src.at(span, e))?;
    Ok(Choice::with_options(name, options))
}

pub fn pattern_choice(src: &Source, e: &S<toml::Value>) -> Result<Choice, CliError> {
    choice(src, "pattern", e, |n| {
        points::pattern(n).map(|i| (i.name, i.options))
    })
}

pub fn no_duplicates(
    src: &Source,
    what: &str,
    entries: &[S<toml::Value>],
    choices: &[Choice],
) -> Result<(), CliError> {
    for (i, c) in choices.iter().enumerate() {
        if choices[..i].iter().any(|d| d.label == c.label) {
            return Err(src.at(
                entries[i].span(),
                format!("{what} {} is listed twice", c.label),
            ));
        }
    }
    Ok(())
}

/// Names from a list, each one of `allowed` (else the error names it, its line and the
/// valid ones).
pub fn names_in(
    src: &Source,
    what: &str,
    list: &[S<String>],
    allowed: &[&str],
) -> Result<Vec<String>, CliError> {
    list.iter()
        .map(|m| {
            if allowed.contains(&m.get_ref().as_str()) {
                Ok(m.get_ref().clone())
            } else {
                Err(src.at(
                    m.span(),
                    samplekit::Error::unknown(what, m.get_ref(), allowed),
                ))
            }
        })
        .collect()
}
