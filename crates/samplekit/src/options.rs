//! Pattern options as values: a small typed map that both adapters (CLI strings, Python
//! objects) convert into, validated against each pattern's [`OptionSpec`] list.

use crate::error::{Error, Result};
use std::collections::BTreeMap;

/// The type of an option.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OptionKind {
    /// true or false.
    Bool,
    /// A 64-bit integer.
    Int,
    /// A number (a fraction p/q is accepted).
    Float,
    /// One of a fixed list of names.
    Choice(&'static [&'static str]),
    /// A list of integers (e.g. strata per axis).
    IntList,
    /// A list of numbers (e.g. weights per axis).
    FloatList,
}

impl OptionKind {
    /// A short name of the type, for listings.
    pub fn describe(&self) -> String {
        match self {
            OptionKind::Bool => "bool".into(),
            OptionKind::Int => "int".into(),
            OptionKind::Float => "float".into(),
            OptionKind::Choice(c) => format!("one of {}", c.join("|")),
            OptionKind::IntList => "list of int".into(),
            OptionKind::FloatList => "list of float".into(),
        }
    }
}

/// One option of a pattern: its name, type, default and allowed range, for listings and checks.
#[derive(Debug, Clone, PartialEq)]
pub struct OptionSpec {
    /// The key (`--opt key=value`, a Python keyword).
    pub name: &'static str,
    /// Its type.
    pub kind: OptionKind,
    /// The default, as text ("" when there is none: the option is then absent by default).
    pub default: &'static str,
    /// The allowed values, as text.
    pub range: &'static str,
    /// One line on what it does.
    pub help: &'static str,
}

/// A value of an option.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// For [`OptionKind::Bool`].
    Bool(bool),
    /// For [`OptionKind::Int`].
    Int(i64),
    /// For [`OptionKind::Float`] (an integer is accepted there too).
    Float(f64),
    /// For [`OptionKind::Choice`].
    Str(String),
    /// For [`OptionKind::IntList`].
    IntList(Vec<i64>),
    /// For [`OptionKind::FloatList`].
    FloatList(Vec<f64>),
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Bool(b) => write!(f, "{b}"),
            Value::Int(i) => write!(f, "{i}"),
            Value::Float(x) => write!(f, "{}", crate::error::Num(*x)),
            Value::Str(s) => write!(f, "{s}"),
            Value::IntList(v) => {
                let s: Vec<String> = v.iter().map(|x| x.to_string()).collect();
                write!(f, "{}", s.join(","))
            }
            Value::FloatList(v) => {
                let s: Vec<String> = v
                    .iter()
                    .map(|&x| crate::error::Num(x).to_string())
                    .collect();
                write!(f, "{}", s.join(","))
            }
        }
    }
}

impl Value {
    /// Parses text (from the command line) as a value of `kind`.
    pub fn parse(name: &str, kind: OptionKind, text: &str) -> Result<Value> {
        let t = text.trim();
        let bad = |what: &str| Error::invalid(name, format!("'{text}' is not {what}"));
        Ok(match kind {
            OptionKind::Bool => match t.to_ascii_lowercase().as_str() {
                "true" | "1" | "yes" | "on" => Value::Bool(true),
                "false" | "0" | "no" | "off" => Value::Bool(false),
                _ => return Err(bad("a bool (true or false)")),
            },
            OptionKind::Int => Value::Int(t.parse().map_err(|_| bad("an integer"))?),
            OptionKind::Float => Value::Float(parse_number(t).ok_or_else(|| bad("a number"))?),
            OptionKind::Choice(_) => Value::Str(t.to_string()),
            OptionKind::IntList => {
                let t = t.trim_start_matches('[').trim_end_matches(']');
                let mut v = Vec::new();
                for part in t.split([',', 'x']) {
                    v.push(
                        part.trim()
                            .parse()
                            .map_err(|_| bad("a list of integers such as 4,4"))?,
                    );
                }
                Value::IntList(v)
            }
            OptionKind::FloatList => {
                let t = t.trim_start_matches('[').trim_end_matches(']');
                let mut v = Vec::new();
                for part in t.split(',') {
                    v.push(
                        part.trim()
                            .parse()
                            .map_err(|_| bad("a list of numbers such as 1,0.25"))?,
                    );
                }
                Value::FloatList(v)
            }
        })
    }
}

/// A number, or a fraction `p/q` of two numbers (so a default such as Mitchell's `1/3` is
/// stated exactly once, as text, and read as `1.0 / 3.0`).
fn parse_number(t: &str) -> Option<f64> {
    match t.split_once('/') {
        Some((p, q)) => Some(p.trim().parse::<f64>().ok()? / q.trim().parse::<f64>().ok()?),
        None => t.parse().ok(),
    }
}

/// Validated options of one pattern.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Options {
    map: BTreeMap<String, Value>,
}

impl Options {
    /// An empty set of options (all defaults).
    pub fn new() -> Self {
        Self::default()
    }

    /// Builds options from `(name, value)` pairs, checking names and types against `specs`.
    /// `what` names the owner for messages ("pattern 'sobol'").
    pub fn from_pairs(
        what: &str,
        specs: &[OptionSpec],
        pairs: Vec<(String, Value)>,
    ) -> Result<Self> {
        let names: Vec<&str> = specs.iter().map(|s| s.name).collect();
        let mut map = BTreeMap::new();
        for (key, value) in pairs {
            let spec = specs
                .iter()
                .find(|s| s.name == key)
                .ok_or_else(|| Error::unknown(&format!("option of {what}"), &key, &names))?;
            let value = coerce(spec, value)?;
            map.insert(key, value);
        }
        Ok(Options { map })
    }

    /// Builds options from `name=value` texts (the CLI's `--opt`).
    pub fn from_texts(
        what: &str,
        specs: &[OptionSpec],
        texts: &[(String, String)],
    ) -> Result<Self> {
        let names: Vec<&str> = specs.iter().map(|s| s.name).collect();
        let mut pairs = Vec::new();
        for (k, t) in texts {
            let spec = specs
                .iter()
                .find(|s| s.name == k)
                .ok_or_else(|| Error::unknown(&format!("option of {what}"), k, &names))?;
            pairs.push((k.clone(), Value::parse(k, spec.kind, t)?));
        }
        Self::from_pairs(what, specs, pairs)
    }

    /// Checks that every set option is one of `specs` (`what` names the owner for messages).
    pub fn check_names(&self, what: &str, specs: &[OptionSpec]) -> Result<()> {
        let names: Vec<&str> = specs.iter().map(|s| s.name).collect();
        match self.map.keys().find(|k| !names.contains(&k.as_str())) {
            Some(key) => Err(Error::unknown(&format!("option of {what}"), key, &names)),
            None => Ok(()),
        }
    }

    /// Sets a value without checks (for internal use by generators composing others).
    pub fn set(&mut self, key: &str, value: Value) {
        self.map.insert(key.to_string(), value);
    }

    /// The raw value, if set.
    pub fn get(&self, key: &str) -> Option<&Value> {
        self.map.get(key)
    }

    /// These options read against `specs`: an option that is not set has the default its
    /// [`OptionSpec`] lists, which is the only place a default is stated.
    pub fn with<'a>(&'a self, specs: &'a [OptionSpec]) -> Resolved<'a> {
        Resolved {
            options: self,
            specs,
        }
    }

    /// An integer-list option, if set.
    pub fn int_list(&self, key: &str) -> Option<&[i64]> {
        match self.map.get(key) {
            Some(Value::IntList(v)) => Some(v),
            _ => None,
        }
    }

    /// A float-list option, if set.
    pub fn float_list(&self, key: &str) -> Option<&[f64]> {
        match self.map.get(key) {
            Some(Value::FloatList(v)) => Some(v),
            _ => None,
        }
    }

    /// Iterates over the set options.
    pub fn iter(&self) -> impl Iterator<Item = (&String, &Value)> {
        self.map.iter()
    }
}

/// Options with their specs: every read gives the set value or the listed default.
///
/// Reading a name the specs do not list, or a listed default that does not parse as its
/// kind, is an error of the registry (the registry tests read every default).
#[derive(Debug, Clone, Copy)]
pub struct Resolved<'a> {
    options: &'a Options,
    specs: &'a [OptionSpec],
}

impl<'a> Resolved<'a> {
    fn spec(&self, key: &str) -> Result<&'a OptionSpec> {
        self.specs.iter().find(|s| s.name == key).ok_or_else(|| {
            Error::invalid(
                key,
                "is read but not listed among the options (a registry bug)",
            )
        })
    }

    /// The set value, else the listed default (`None` when the spec lists none).
    pub fn value(&self, key: &str) -> Result<Option<Value>> {
        let spec = self.spec(key)?;
        if let Some(v) = self.options.get(key) {
            return Ok(Some(v.clone()));
        }
        if spec.default.is_empty() {
            return Ok(None);
        }
        Value::parse(key, spec.kind, spec.default).map(Some)
    }

    /// Whether the caller set the option (rather than leaving it at its default).
    pub fn is_set(&self, key: &str) -> bool {
        self.options.get(key).is_some()
    }

    fn need<T>(&self, key: &str, v: Option<T>) -> Result<T> {
        v.ok_or_else(|| {
            Error::invalid(
                key,
                "holds a value of another kind, or lists no default (a registry bug)",
            )
        })
    }

    /// A bool option.
    pub fn bool(&self, key: &str) -> Result<bool> {
        match self.value(key)? {
            Some(Value::Bool(b)) => Ok(b),
            v => self.need(key, v.and(None)),
        }
    }

    /// An integer option.
    pub fn int(&self, key: &str) -> Result<i64> {
        match self.value(key)? {
            Some(Value::Int(i)) => Ok(i),
            v => self.need(key, v.and(None)),
        }
    }

    /// A number option, or `None` when it is not set and lists no default.
    pub fn float_opt(&self, key: &str) -> Result<Option<f64>> {
        match self.value(key)? {
            Some(Value::Float(x)) => Ok(Some(x)),
            Some(Value::Int(i)) => Ok(Some(i as f64)),
            None => Ok(None),
            Some(_) => self.need(key, None),
        }
    }

    /// A number option.
    pub fn float(&self, key: &str) -> Result<f64> {
        let v = self.float_opt(key)?;
        self.need(key, v)
    }

    /// A choice option.
    pub fn choice(&self, key: &str) -> Result<&'a str> {
        let spec = self.spec(key)?;
        match self.options.get(key) {
            Some(Value::Str(s)) => Ok(s.as_str()),
            Some(_) => self.need(key, None),
            None if spec.default.is_empty() => self.need(key, None),
            None => Ok(spec.default),
        }
    }
}

/// The numeric part of an option's listed range, read from its text, so the range a listing
/// shows is the range the code enforces. The forms: `A..=B`, `(A, B)` / `[A, B]` (and the
/// half-open mixes), `A < name <= B` (`<` or `<=` on either side), `A or B` / `A, B or C`;
/// numbers may be written `2^20` or `2^64-1`. Text after the range (", usually ...", "pixels")
/// is commentary. A range in terms of other values (`1..=n-1`, `0 or 1..=d`) is not read: its
/// owner checks it.
#[derive(Debug, Clone, PartialEq)]
pub enum Bounds {
    /// lo, whether lo is allowed, hi, whether hi is allowed.
    Interval(f64, bool, f64, bool),
    /// Exactly these values.
    OneOf(Vec<f64>),
}

fn bound_number(t: &str) -> Option<f64> {
    let t = t.trim();
    if let Some((base, rest)) = t.split_once('^') {
        let (exp, minus) = match rest.split_once('-') {
            Some((e, m)) => (e, m.trim().parse::<f64>().ok()?),
            None => (rest, 0.0),
        };
        return Some(
            base.trim()
                .parse::<f64>()
                .ok()?
                .powf(exp.trim().parse().ok()?)
                - minus,
        );
    }
    t.parse().ok()
}

impl Bounds {
    /// The bounds `range` states, if it states them in one of the forms above.
    pub fn parse(range: &str) -> Option<Bounds> {
        // the range proper ends at the first comma not inside brackets, or at a word
        let head = |t: &str| -> String {
            let mut depth = 0;
            let mut out = String::new();
            for ch in t.chars() {
                match ch {
                    '(' | '[' => depth += 1,
                    ')' | ']' => depth -= 1,
                    ',' if depth == 0 => break,
                    _ => {}
                }
                out.push(ch);
                if depth == 0 && (ch == ')' || ch == ']') {
                    break;
                }
            }
            out
        };
        let t = range.trim();
        if let Some(open) = t.chars().next().filter(|c| *c == '(' || *c == '[') {
            let h = head(t);
            let close = h.chars().last()?;
            let (a, b) = h[1..h.len() - 1].split_once(',')?;
            return Some(Bounds::Interval(
                bound_number(a)?,
                open == '[',
                bound_number(b)?,
                close == ']',
            ));
        }
        if let Some((a, b)) = t.split_once("..=") {
            let b = b.split([',', ' ']).next()?;
            return Some(Bounds::Interval(
                bound_number(a)?,
                true,
                bound_number(b)?,
                true,
            ));
        }
        let words: Vec<&str> = t.split_whitespace().collect();
        if words.len() >= 2 && (words[0] == ">" || words[0] == ">=") {
            return Some(Bounds::Interval(
                bound_number(words[1])?,
                words[0] == ">=",
                f64::INFINITY,
                false,
            ));
        }
        if words.len() >= 5 && words[1].starts_with('<') && words[3].starts_with('<') {
            return Some(Bounds::Interval(
                bound_number(words[0])?,
                words[1] == "<=",
                bound_number(words[4].trim_end_matches(','))?,
                words[3] == "<=",
            ));
        }
        if t.contains(" or ") {
            let values: Option<Vec<f64>> = t
                .split(" or ")
                .flat_map(|p| p.split(','))
                .map(bound_number)
                .collect();
            return values.map(Bounds::OneOf);
        }
        None
    }

    /// Whether `x` is allowed.
    pub fn contains(&self, x: f64) -> bool {
        match self {
            Bounds::Interval(lo, lo_in, hi, hi_in) => {
                (x > *lo || *lo_in && x == *lo) && (x < *hi || *hi_in && x == *hi)
            }
            Bounds::OneOf(v) => v.contains(&x),
        }
    }
}

/// A set value of a number option outside the bounds its listed range states.
fn check_bounds(spec: &OptionSpec, value: &Value) -> Result<()> {
    let x = match value {
        Value::Int(i) => *i as f64,
        Value::Float(x) => *x,
        _ => return Ok(()),
    };
    match Bounds::parse(spec.range) {
        Some(b) if !b.contains(x) => Err(Error::range(spec.name, value, spec.range)),
        _ => Ok(()),
    }
}

fn coerce(spec: &OptionSpec, value: Value) -> Result<Value> {
    let v = coerce_kind(spec, value)?;
    check_bounds(spec, &v)?;
    Ok(v)
}

fn coerce_kind(spec: &OptionSpec, value: Value) -> Result<Value> {
    let wrong = |v: &Value| Error::Type {
        name: spec.name.to_string(),
        expected: spec.kind.describe(),
        got: v.to_string(),
    };
    Ok(match (spec.kind, value) {
        (OptionKind::Bool, Value::Bool(b)) => Value::Bool(b),
        (OptionKind::Int, Value::Int(i)) => Value::Int(i),
        (OptionKind::Int, Value::Float(x)) if x.fract() == 0.0 && x.abs() < 9.0e15 => {
            Value::Int(x as i64)
        }
        (OptionKind::Float, Value::Float(x)) => Value::Float(x),
        (OptionKind::Float, Value::Int(i)) => Value::Float(i as f64),
        (OptionKind::Choice(choices), Value::Str(s)) => {
            if choices.contains(&s.as_str()) {
                Value::Str(s)
            } else {
                return Err(Error::unknown(&format!("{} value", spec.name), &s, choices));
            }
        }
        (OptionKind::IntList, Value::IntList(v)) => Value::IntList(v),
        (OptionKind::IntList, Value::Int(i)) => Value::IntList(vec![i]),
        (OptionKind::FloatList, Value::FloatList(v)) => Value::FloatList(v),
        (OptionKind::FloatList, Value::IntList(v)) => {
            Value::FloatList(v.into_iter().map(|i| i as f64).collect())
        }
        (OptionKind::FloatList, Value::Float(x)) => Value::FloatList(vec![x]),
        (OptionKind::FloatList, Value::Int(i)) => Value::FloatList(vec![i as f64]),
        (_, v) => return Err(wrong(&v)),
    })
}

/// An [`OptionSpec`] literal: `opt!(name, kind, default, range, help)`.
macro_rules! opt {
    ($name:expr, $kind:expr, $default:expr, $range:expr, $help:expr) => {
        $crate::options::OptionSpec {
            name: $name,
            kind: $kind,
            default: $default,
            range: $range,
            help: $help,
        }
    };
}
pub(crate) use opt;

/// A named pattern, sampler, filter or scene with its options, and the label a report or a
/// study shows for it: `name` alone, or `name(k=v, ...)` when options are set.
#[derive(Debug, Clone, PartialEq)]
pub struct Choice {
    /// The registry name.
    pub name: String,
    /// Its options.
    pub options: Options,
    /// `name`, or `name(k=v, ...)` when options are set.
    pub label: String,
}

impl Choice {
    /// `name` with no options.
    pub fn plain(name: &str) -> Self {
        Self::with_options(name, Options::new())
    }
    /// `name` with `options` (already checked by the caller).
    pub fn with_options(name: &str, options: Options) -> Self {
        let set: Vec<String> = options.iter().map(|(k, v)| format!("{k}={v}")).collect();
        let label = if set.is_empty() {
            name.to_string()
        } else {
            format!("{name}({})", set.join(", "))
        };
        Choice {
            name: name.into(),
            options,
            label,
        }
    }
}
