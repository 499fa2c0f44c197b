//! The CLI's `--json` output and `summary.json` through serde_json (objects keep their key
//! order, floats print in the shortest form that parses back to the same bits, NaN and
//! infinities as null), with a few constructors for the shapes the CLI builds.

pub use serde_json::Value as Json;

/// A number; NaN and infinities become null (JSON has no such numbers).
pub fn num(x: f64) -> Json {
    serde_json::Number::from_f64(x).map_or(Json::Null, Json::Number)
}

/// An integer.
pub fn int<T: TryInto<i128>>(i: T) -> Json {
    let Ok(i) = i.try_into() else {
        return Json::Null;
    };
    match i64::try_from(i) {
        Ok(v) => Json::from(v),
        Err(_) => u64::try_from(i).map_or_else(|_| num(i as f64), Json::from),
    }
}

/// A string.
pub fn text(s: String) -> Json {
    Json::String(s)
}

/// An array of numbers.
pub fn nums(v: &[f64]) -> Json {
    Json::Array(v.iter().map(|&x| num(x)).collect())
}

/// An object with its keys in this order.
pub fn obj(pairs: Vec<(&str, Json)>) -> Json {
    Json::Object(pairs.into_iter().map(|(k, v)| (k.to_string(), v)).collect())
}

/// An object from owned keys, in this order.
pub fn object(pairs: Vec<(String, Json)>) -> Json {
    Json::Object(pairs.into_iter().collect())
}

/// The one-line text of a value.
pub fn render(v: &Json) -> String {
    v.to_string()
}
