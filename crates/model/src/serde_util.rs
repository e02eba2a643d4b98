//! Strict serde helpers shared by every reader (robot, task, settings and trajectory files), and
//! the one formatter of numbers in error messages.
//!
//! * [`array`], [`option_array`] and [`vec_of_arrays`] read a fixed-size array `[T; N]` and refuse
//!   any other length (serde's own `[T; N]` reads the first `N` elements of a longer TOML array and
//!   silently drops the rest). Use them with `#[serde(deserialize_with = "...")]`; the error is
//!   `invalid length 4, expected an array of exactly 3 elements`, which the TOML and JSON parsers
//!   place at the array (line, column), and [`toml_error_message`] names with its key path.
//! * [`toml_error_message`] turns a TOML parse error into a message that names the full key path
//!   (`start.position`, `segment[1].stiffness`) besides the line and column.
//! * [`number`] prints a number for an error message: readable decimals for ordinary magnitudes
//!   (`0.15`, `310000.0`), scientific notation beyond (`2.5e7`, `1e300`, `2.5e-9`), `NaN`, `inf`.

use std::fmt;
use std::marker::PhantomData;

use serde::de::{self, Deserialize, Deserializer, IgnoredAny, SeqAccess, Visitor};

/// A fixed-size array read strictly (exactly `N` elements); the element type of
/// [`vec_of_arrays`] and [`option_array`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Exact<T, const N: usize>(pub [T; N]);

struct ExactVisitor<T, const N: usize>(PhantomData<T>);

impl<'de, T: Deserialize<'de>, const N: usize> Visitor<'de> for ExactVisitor<T, N> {
    type Value = [T; N];

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "an array of exactly {N} elements")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<[T; N], A::Error> {
        let mut out: Vec<T> = Vec::with_capacity(N);
        while out.len() < N {
            match seq.next_element::<T>()? {
                Some(x) => out.push(x),
                None => return Err(de::Error::invalid_length(out.len(), &self)),
            }
        }
        // Count (without keeping) whatever follows: the error reports the length found.
        let mut found = N;
        while seq.next_element::<IgnoredAny>()?.is_some() {
            found += 1;
        }
        if found != N {
            return Err(de::Error::invalid_length(found, &self));
        }
        <[T; N]>::try_from(out).map_err(|v| de::Error::invalid_length(v.len(), &self))
    }
}

impl<'de, T: Deserialize<'de>, const N: usize> Deserialize<'de> for Exact<T, N> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_seq(ExactVisitor::<T, N>(PhantomData))
            .map(Exact)
    }
}

/// `deserialize_with` for a `[T; N]` field: exactly `N` elements.
pub fn array<'de, D, T, const N: usize>(d: D) -> Result<[T; N], D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de>,
{
    Exact::<T, N>::deserialize(d).map(|e| e.0)
}

/// `deserialize_with` for an `Option<[T; N]>` field (pair it with `#[serde(default)]`).
pub fn option_array<'de, D, T, const N: usize>(d: D) -> Result<Option<[T; N]>, D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de>,
{
    Option::<Exact<T, N>>::deserialize(d).map(|o| o.map(|e| e.0))
}

/// `deserialize_with` for a `Vec<[T; N]>` field: every element exactly `N` long.
pub fn vec_of_arrays<'de, D, T, const N: usize>(d: D) -> Result<Vec<[T; N]>, D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de>,
{
    Vec::<Exact<T, N>>::deserialize(d).map(|v| v.into_iter().map(|e| e.0).collect())
}

/// `deserialize_with` for an `Option<Vec<[T; N]>>` field (pair it with `#[serde(default)]`).
pub fn option_vec_of_arrays<'de, D, T, const N: usize>(
    d: D,
) -> Result<Option<Vec<[T; N]>>, D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de>,
{
    Option::<Vec<Exact<T, N>>>::deserialize(d)
        .map(|o| o.map(|v| v.into_iter().map(|e| e.0).collect()))
}

/// The full key path (`start.position`, `segment[1].chamber[0].p_max`) of the innermost key or
/// array element of the TOML document `text` whose key or value contains byte offset `at`; `None`
/// when `text` does not parse or `at` is outside every value.
pub fn toml_key_path(text: &str, at: usize) -> Option<String> {
    let doc = toml::de::DeTable::parse(text).ok()?;
    let mut path = String::new();
    walk_table(doc.get_ref(), at, &mut path);
    (!path.is_empty()).then_some(path)
}

fn contains(span: std::ops::Range<usize>, at: usize) -> bool {
    span.start <= at && at < span.end.max(span.start + 1)
}

fn walk_table(table: &toml::de::DeTable<'_>, at: usize, path: &mut String) {
    for (k, v) in table {
        if contains(k.span(), at) || contains(v.span(), at) {
            if !path.is_empty() {
                path.push('.');
            }
            path.push_str(k.get_ref());
            if !contains(k.span(), at) {
                walk_value(v.get_ref(), at, path);
            }
            return;
        }
    }
    // A header table's span is its header: descend into the table that holds `at` in a child.
    for (k, v) in table {
        let before = path.len();
        let mut sub = path.clone();
        if !sub.is_empty() {
            sub.push('.');
        }
        sub.push_str(k.get_ref());
        let len = sub.len();
        walk_value(v.get_ref(), at, &mut sub);
        if sub.len() > len {
            *path = sub;
            return;
        }
        path.truncate(before);
    }
}

fn walk_value(value: &toml::de::DeValue<'_>, at: usize, path: &mut String) {
    match value {
        toml::de::DeValue::Table(t) => walk_table(t, at, path),
        toml::de::DeValue::Array(a) => {
            for (i, v) in a.iter().enumerate() {
                if contains(v.span(), at) {
                    path.push_str(&format!("[{i}]"));
                    walk_value(v.get_ref(), at, path);
                    return;
                }
            }
            for (i, v) in a.iter().enumerate() {
                let mut sub = path.clone();
                sub.push_str(&format!("[{i}]"));
                let len = sub.len();
                walk_value(v.get_ref(), at, &mut sub);
                if sub.len() > len {
                    *path = sub;
                    return;
                }
            }
        }
        _ => {}
    }
}

/// A TOML parse error of `text` as a message naming the key path where it has one:
/// ``in `start.position`: TOML parse error at line 3, column 12 ... invalid length 4, expected
/// an array of exactly 3 elements``. An error whose message starts with a backquoted key
/// (``"`segment[1]`: ..."``, raised after a table was read, where the parser's position is only
/// the enclosing array) names its own key and gets none added.
pub fn toml_error_message(text: &str, e: &toml::de::Error) -> String {
    if e.message().starts_with('`') {
        return e.to_string();
    }
    match e.span().and_then(|s| toml_key_path(text, s.start)) {
        Some(path) => format!("in `{path}`: {e}"),
        None => e.to_string(),
    }
}

/// The key path (`controller.kp`, `tip[17]`) of the JSON value at 1-based `line`, `column` (the
/// position serde_json reports in an error) of `text`; `None` at the top level. At a closing
/// bracket (a wrong length, a missing field) it is the path of that array or object.
pub fn json_key_path(text: &str, line: usize, column: usize) -> Option<String> {
    enum Frame {
        Obj {
            key: Option<String>,
            expect_key: bool,
        },
        Arr {
            index: usize,
        },
    }
    let offset = text
        .split_inclusive('\n')
        .take(line.saturating_sub(1))
        .map(str::len)
        .sum::<usize>()
        + column.saturating_sub(1);
    let bytes = text.as_bytes();
    let mut stack: Vec<Frame> = Vec::new();
    let mut i = 0;
    while i < offset.min(bytes.len()) {
        match bytes[i] {
            b'"' => {
                let start = i + 1;
                i += 1;
                while i < bytes.len() && bytes[i] != b'"' {
                    i += if bytes[i] == b'\\' { 2 } else { 1 };
                }
                if let Some(Frame::Obj { key, expect_key }) = stack.last_mut()
                    && *expect_key
                {
                    *key = text.get(start..i.min(text.len())).map(str::to_string);
                    *expect_key = false;
                }
            }
            b'{' => stack.push(Frame::Obj {
                key: None,
                expect_key: true,
            }),
            b'[' => stack.push(Frame::Arr { index: 0 }),
            b'}' | b']' => {
                stack.pop();
            }
            b',' => match stack.last_mut() {
                Some(Frame::Arr { index }) => *index += 1,
                Some(Frame::Obj { expect_key, .. }) => *expect_key = true,
                None => {}
            },
            _ => {}
        }
        i += 1;
    }
    if matches!(bytes.get(offset), Some(b']' | b'}')) {
        stack.pop();
    }
    let mut path = String::new();
    for f in &stack {
        match f {
            Frame::Obj { key: Some(k), .. } => {
                if !path.is_empty() {
                    path.push('.');
                }
                path.push_str(k);
            }
            Frame::Obj { key: None, .. } => {}
            Frame::Arr { index } => path.push_str(&format!("[{index}]")),
        }
    }
    (!path.is_empty()).then_some(path)
}

/// A JSON parse error (serde_json's message and its line and column) as a message naming the key
/// path where it has one: ``in `tip[3]`: invalid length 4, expected an array of exactly 3
/// elements at line 40 column 7``.
pub fn json_error_message(text: &str, message: &str, line: usize, column: usize) -> String {
    match json_key_path(text, line, column) {
        Some(path) => format!("in `{path}`: {message}"),
        None => message.to_string(),
    }
}

/// A number as error messages print it: decimals for magnitudes in `[1e-4, 1e6)` and zero, in
/// Rust's shortest round-trip form (`0.15`, `-9.81`, `1.0`, `0.0`, `310000.0` Pa), scientific
/// notation otherwise (`1e6`, `2.5e7`, `1e300`, `-2.5e-9`), `NaN`, `inf`, `-inf`. (`Display` of
/// an `f64` never switches to scientific notation: `1e300` would print as 301 digits.)
pub fn number(x: f64) -> String {
    let a = x.abs();
    if a.is_finite() && (a >= 1e6 || (a != 0.0 && a < 1e-4)) {
        format!("{x:e}")
    } else {
        format!("{x:?}")
    }
}

/// Numbers as error messages print them: `[0.15, 1e300, NaN]` (each by [`number`]).
pub fn numbers(xs: &[f64]) -> String {
    let parts: Vec<String> = xs.iter().map(|&x| number(x)).collect();
    format!("[{}]", parts.join(", "))
}

/// A value as error messages print it: numbers by [`number`] (so `1e300`, not 301 digits),
/// lists of numbers by [`numbers`], text as it is. Every `value` field of the error enums of
/// model, planner and sim is made with it.
pub trait ErrorValue {
    /// The text of the value.
    fn error_text(&self) -> String;
}

impl ErrorValue for f64 {
    fn error_text(&self) -> String {
        number(*self)
    }
}
impl ErrorValue for f32 {
    fn error_text(&self) -> String {
        number(f64::from(*self))
    }
}
macro_rules! display_value {
    ($($t:ty),*) => {$(
        impl ErrorValue for $t {
            fn error_text(&self) -> String {
                self.to_string()
            }
        }
    )*};
}
display_value!(u8, u16, u32, u64, usize, i32, i64, bool, str, String);
impl ErrorValue for [f64] {
    fn error_text(&self) -> String {
        numbers(self)
    }
}
impl<const N: usize> ErrorValue for [f64; N] {
    fn error_text(&self) -> String {
        numbers(self)
    }
}
impl ErrorValue for Vec<f64> {
    fn error_text(&self) -> String {
        numbers(self)
    }
}
impl<T: ErrorValue + ?Sized> ErrorValue for &T {
    fn error_text(&self) -> String {
        (**self).error_text()
    }
}
impl<T: ErrorValue> ErrorValue for Option<T> {
    fn error_text(&self) -> String {
        match self {
            Some(x) => x.error_text(),
            None => "none".into(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Inner {
        #[serde(deserialize_with = "array")]
        position: [f64; 3],
        #[serde(default, deserialize_with = "option_array")]
        axis: Option<[f64; 3]>,
        #[serde(default, deserialize_with = "vec_of_arrays")]
        points: Vec<[f64; 2]>,
    }
    #[derive(Debug, serde::Deserialize)]
    struct Doc {
        #[serde(rename = "seg")]
        segs: Vec<Inner>,
    }

    fn err(text: &str) -> String {
        let e = toml::from_str::<Doc>(text).unwrap_err();
        toml_error_message(text, &e)
    }

    #[test]
    fn exact_lengths_are_read() {
        let d: Doc =
            toml::from_str("[[seg]]\nposition = [1, 2, 3]\naxis = [0, 0, 1]\npoints = [[1, 2]]\n")
                .unwrap();
        assert_eq!(d.segs[0].position, [1.0, 2.0, 3.0]);
        assert_eq!(d.segs[0].axis, Some([0.0, 0.0, 1.0]));
        assert_eq!(d.segs[0].points, vec![[1.0, 2.0]]);
        let j: Inner = serde_json::from_str(r#"{"position": [1, 2, 3]}"#).unwrap();
        assert_eq!(j.axis, None);
    }

    #[test]
    fn longer_and_shorter_arrays_are_refused_with_the_key_path() {
        let m = err("[[seg]]\nposition = [1, 2, 3]\n[[seg]]\nposition = [1, 2, 3, 4]\n");
        assert!(m.contains("in `seg[1].position`"), "{m}");
        assert!(m.contains("invalid length 4"), "{m}");
        assert!(m.contains("exactly 3"), "{m}");
        assert!(m.contains("line 4"), "{m}");
        let m = err("[[seg]]\nposition = [1, 2]\n");
        assert!(
            m.contains("invalid length 2") && m.contains("seg[0].position"),
            "{m}"
        );
        let m = err("[[seg]]\nposition = [1, 2, 3]\naxis = [1, 2, 3, 4, 5]\n");
        assert!(
            m.contains("invalid length 5") && m.contains("seg[0].axis"),
            "{m}"
        );
        let m = err("[[seg]]\nposition = [1, 2, 3]\npoints = [[1, 2], [1, 2, 3]]\n");
        assert!(
            m.contains("invalid length 3") && m.contains("seg[0].points[1]"),
            "{m}"
        );
        let m = err("[[seg]]\nposition = \"x\"\n");
        assert!(
            m.contains("invalid type") && m.contains("seg[0].position"),
            "{m}"
        );
        // JSON is refused too (serde_json reports the length at the array).
        let e = serde_json::from_str::<Inner>(r#"{"position": [1, 2, 3, 4]}"#).unwrap_err();
        assert!(e.to_string().contains("invalid length 4"), "{e}");
    }

    #[test]
    fn json_errors_name_the_key_path() {
        let text = "{\n  \"a\": {\"b\": [1, 2, 3, 4]},\n  \"tip\": [[1, 2, 3], [1, 2, 3, 4]]\n}";
        let e = serde_json::from_str::<serde_json::Value>(text).map(|_| ());
        assert!(e.is_ok());
        #[derive(Debug, serde::Deserialize)]
        #[allow(dead_code)]
        struct B {
            #[serde(deserialize_with = "array")]
            b: [f64; 3],
        }
        #[derive(Debug, serde::Deserialize)]
        #[allow(dead_code)]
        struct T {
            a: serde_json::Value,
            #[serde(deserialize_with = "vec_of_arrays")]
            tip: Vec<[f64; 3]>,
        }
        let e = serde_json::from_str::<T>(text).unwrap_err();
        let m = json_error_message(text, &e.to_string(), e.line(), e.column());
        assert!(m.starts_with("in `tip[1]`: invalid length 4"), "{m}");
        #[derive(Debug, serde::Deserialize)]
        #[allow(dead_code)]
        struct A {
            a: B,
            tip: serde_json::Value,
        }
        let e = serde_json::from_str::<A>(text).unwrap_err();
        let m = json_error_message(text, &e.to_string(), e.line(), e.column());
        assert!(m.starts_with("in `a.b`: invalid length 4"), "{m}");
        let text = r#"{"a": {"b": "x"}, "tip": 1}"#;
        let e = serde_json::from_str::<A>(text).unwrap_err();
        let m = json_error_message(text, &e.to_string(), e.line(), e.column());
        assert!(m.starts_with("in `a.b`: invalid type"), "{m}");
    }

    #[test]
    fn numbers_are_readable_or_scientific() {
        assert_eq!(number(0.15), "0.15");
        assert_eq!(number(310000.0), "310000.0");
        assert_eq!(number(-9.81), "-9.81");
        assert_eq!(number(0.0), "0.0");
        assert_eq!(number(12345.5), "12345.5");
        assert_eq!(number(1e6), "1e6");
        assert_eq!(number(2.5e7), "2.5e7");
        assert_eq!(number(1e-4), "0.0001");
        assert_eq!(number(1e300), "1e300");
        assert_eq!(number(-2.5e-9), "-2.5e-9");
        assert_eq!(number(f64::NAN), "NaN");
        assert_eq!(number(f64::NEG_INFINITY), "-inf");
        assert_eq!(numbers(&[1.0, 1e20]), "[1.0, 1e20]");
        assert_eq!(f64::INFINITY.error_text(), "inf");
        assert_eq!(1e300.error_text(), "1e300");
        assert_eq!(Some(vec![1e-300]).error_text(), "[1e-300]");
        assert_eq!("text".error_text(), "text");
    }
}
