//! The one error type of the core. Every variant names the offending value and what is allowed.

/// Errors reported by samplekit. Messages are meant for the end user: they name the value and
/// the allowed range, and suggest the closest valid name for unknown names.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// A name (pattern, option, scramble kind, choice) that is not known.
    #[error("unknown {what} '{name}'{hint}; valid: {valid}")]
    UnknownName {
        /// What kind of name ("pattern", "option of pattern 'sobol'").
        what: String,
        /// The name given.
        name: String,
        /// " (did you mean 'x'?)" for a close valid name, else empty.
        hint: String,
        /// The valid names, comma-separated.
        valid: String,
    },
    /// A numeric parameter outside its range.
    #[error("{name} = {value} is out of range: {allowed}")]
    OutOfRange {
        /// The parameter.
        name: String,
        /// The value given, as text.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// A parameter of the wrong type or an impossible combination.
    #[error("invalid {name}: {message}")]
    Invalid {
        /// The parameter.
        name: String,
        /// What is wrong with it.
        message: String,
    },
    /// A parameter of the wrong type.
    #[error("{name} must be {expected}, got '{got}'")]
    Type {
        /// The parameter.
        name: String,
        /// The type it takes.
        expected: String,
        /// What was given.
        got: String,
    },
    /// An operation's buffers would exceed the configured memory limit.
    #[error("{what} needs {needed} bytes, more than the memory limit of {limit} bytes; {hint}")]
    MemoryLimit {
        /// What needs the memory: "the output", "the render's buffers", "metric 'spectrum'"...
        what: String,
        /// What the user can do.
        hint: &'static str,
        /// Bytes the request needs.
        needed: u128,
        /// The limit in force.
        limit: u64,
    },
    /// The system could not give the memory asked (the memory limit allowed it).
    #[error("out of memory: {needed} bytes could not be allocated; lower the size or memory_limit, or free memory")]
    OutOfMemory {
        /// Bytes that could not be allocated.
        needed: u128,
    },
    /// A long computation was stopped through its [`crate::cancel::Cancel`] token.
    #[error("interrupted")]
    Cancelled,
}

/// Result alias used across the crate.
pub type Result<T> = std::result::Result<T, Error>;

/// A number as a user would have typed it: a float whose decimal form is long (1e-9 displays
/// as 0.000000001) in Rust's shortest round-trip form (`1e-9`); integers and anything else as
/// they are. (A float as large as 1e300 displays without a point and stays in full.)
fn shown(text: String) -> String {
    if !text.contains('.') {
        return text;
    }
    match text.parse::<f64>() {
        Ok(x) => Num(x).to_string(),
        _ => text,
    }
}

/// A float displayed as a user would type it: Rust's shortest round-trip form where the
/// decimal form is long (`1e300`, `1e-9`), else the plain decimal (`0.25`, `3`).
#[derive(Debug, Clone, Copy)]
pub struct Num(pub f64);

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let x = self.0;
        if x.is_finite() && x != 0.0 && !(1e-5..1e16).contains(&x.abs()) {
            write!(f, "{x:?}")
        } else {
            write!(f, "{x}")
        }
    }
}

impl Error {
    /// An [`Error::OutOfRange`] from displayable parts.
    pub fn range(name: &str, value: impl std::fmt::Display, allowed: impl Into<String>) -> Self {
        Error::OutOfRange {
            name: name.to_string(),
            value: shown(value.to_string()),
            allowed: allowed.into(),
        }
    }
    /// An [`Error::Invalid`] from displayable parts.
    pub fn invalid(name: &str, message: impl Into<String>) -> Self {
        Error::Invalid {
            name: name.to_string(),
            message: message.into(),
        }
    }
    /// An [`Error::UnknownName`], suggesting the closest of `valid`.
    pub fn unknown(what: &str, name: &str, valid: &[&str]) -> Self {
        let hint = match closest(name, valid) {
            Some(c) => format!(" (did you mean '{c}'?)"),
            None => String::new(),
        };
        Error::UnknownName {
            what: what.to_string(),
            name: name.to_string(),
            hint,
            valid: valid.join(", "),
        }
    }
}

/// The entry of `valid` with the smallest edit distance to `name`, if it is close enough
/// (distance at most max(2, len/3)).
pub fn closest<'a>(name: &str, valid: &[&'a str]) -> Option<&'a str> {
    let lname = name.to_ascii_lowercase();
    let mut best: Option<(usize, &str)> = None;
    for &v in valid {
        let dist = levenshtein(&lname, &v.to_ascii_lowercase());
        if best.is_none_or(|(d, _)| dist < d) {
            best = Some((dist, v));
        }
    }
    let limit = (name.chars().count() / 3).max(2);
    best.filter(|&(d, _)| d <= limit).map(|(_, v)| v)
}

/// Edit distance with adjacent transpositions (optimal string alignment), so "owne" is one
/// edit from "owen".
fn levenshtein(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut d = vec![vec![0usize; b.len() + 1]; a.len() + 1];
    for (i, row) in d.iter_mut().enumerate() {
        row[0] = i;
    }
    for j in 0..=b.len() {
        d[0][j] = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut v = (d[i - 1][j] + 1)
                .min(d[i][j - 1] + 1)
                .min(d[i - 1][j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                v = v.min(d[i - 2][j - 2] + 1);
            }
            d[i][j] = v;
        }
    }
    d[a.len()][b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn closest_names() {
        assert_eq!(closest("sobl", &["sobol", "halton"]), Some("sobol"));
        assert_eq!(closest("xyzzyq", &["sobol", "halton"]), None);
        assert_eq!(levenshtein("kitten", "sitting"), 3);
        assert_eq!(closest("owne", &["none", "owen"]), Some("owen"));
    }
}
