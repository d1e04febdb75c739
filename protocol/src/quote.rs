//! How an error quotes what a user wrote: short, on one line, whatever the input.
//!
//! Every error of the project is one sentence (README, "Robot files"), so the values and names
//! it echoes must not break it: an id with a newline in it is escaped, a long one is cut, a
//! number far from 1 is written in scientific notation (a deadline of `1e-300` is not echoed as a
//! 300-digit decimal), and a TOML syntax error keeps its line and column but not the caret
//! snippet (which would echo a 200 KB line of a deeply nested file).

/// Longest quoted name, in characters, before it is cut.
pub const MAX_NAME: usize = 40;

/// Longest quoted message (a parser's), in characters, before it is cut.
pub const MAX_MESSAGE: usize = 200;

/// `text` escaped (control characters, quotes and backslashes as Rust escapes) and cut to `max`
/// characters, a cut marked with "...".
pub fn cut(text: &str, max: usize) -> String {
    let mut out = String::new();
    for (i, c) in text.chars().enumerate() {
        if i == max {
            out.push_str("...");
            break;
        }
        if c.is_control() || c == '\'' || c == '\\' {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

/// A name (a module id, a robot's name, a field value) as an error quotes it: `'elbow'`,
/// escaped and cut to [`MAX_NAME`] characters.
pub fn name(text: &str) -> String {
    format!("'{}'", cut(text, MAX_NAME))
}

/// A number as an error quotes it: as written within [1e-3, 1e6) (and 0), else in scientific
/// notation (`1e-300`, `1e9`).
pub fn value(v: f64) -> String {
    let magnitude = v.abs();
    if !v.is_finite() || v == 0.0 || (1e-3..1e6).contains(&magnitude) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// A TOML syntax or type error as one sentence: "line 3, column 10, 'faults': invalid type:
/// integer `3`, expected struct FaultsSpec" (the key when the error is in a value, the parser's
/// message on one line, cut to [`MAX_MESSAGE`] characters; no caret snippet).
pub fn toml_error(error: &toml::de::Error, text: &str) -> String {
    let message = cut(
        &error
            .message()
            .split_whitespace()
            .collect::<Vec<_>>()
            .join(" "),
        MAX_MESSAGE,
    );
    let Some(span) = error.span() else {
        return message;
    };
    let (line, column) = line_and_column(text, span.start);
    // The key whose value is wrong, when the error points at a value (`faults = 3`).
    let start = span.start.min(text.len());
    let key = text
        .get(..start)
        .and_then(|before| before.rsplit('\n').next())
        .and_then(|prefix| prefix.trim_end().strip_suffix('='))
        .map(str::trim)
        .filter(|key| !key.is_empty());
    match key {
        Some(key) => format!("line {line}, column {column}, {}: {message}", name(key)),
        None => format!("line {line}, column {column}: {message}"),
    }
}

/// The 1-based line and column (in characters) of byte `offset` of `text`.
fn line_and_column(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_name_with_a_newline_is_escaped_and_a_long_one_cut() {
        assert_eq!(name("elbow"), "'elbow'");
        assert_eq!(name("a\nb"), "'a\\nb'");
        let long = name(&"x".repeat(1000));
        assert!(
            long.len() < MAX_NAME + 8 && long.ends_with("...'"),
            "{long}"
        );
    }

    #[test]
    fn numbers_far_from_one_are_written_in_scientific_notation() {
        assert_eq!(value(2.0), "2");
        assert_eq!(value(0.25), "0.25");
        assert_eq!(value(0.0), "0");
        assert_eq!(value(1e-300), "1e-300");
        assert_eq!(value(1e9), "1e9");
        assert_eq!(value(-3e7), "-3e7");
        assert_eq!(value(f64::NAN), "NaN");
    }

    #[test]
    fn a_toml_error_keeps_its_line_and_column_on_one_line() {
        let text = "name = \"x\"\nenergy = = 3\n";
        let e = text.parse::<toml::Table>().expect_err("malformed");
        let said = toml_error(&e, text);
        assert!(said.starts_with("line 2, column "), "{said}");
        assert!(!said.contains('\n') && !said.contains('^'), "{said}");
        let text = "robot = \"x.toml\"\nfaults = 3\n";
        let e = toml::from_str::<std::collections::BTreeMap<String, String>>(text)
            .expect_err("not a string");
        assert_eq!(
            toml_error(&e, text),
            format!("line 2, column 10, 'faults': {}", e.message())
        );
    }
}
