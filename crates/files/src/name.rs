//! Path components made from user text.

/// `name` as one safe path component for a default output directory: every character other than
/// ASCII letters, digits, `-` and `_` becomes `_` (so `/`, `..`, `\` and drive letters cannot
/// leave the parent directory), and an empty result becomes `unnamed`.
pub fn safe_component(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if s.is_empty() { "unnamed".into() } else { s }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn separators_and_dots_cannot_escape() {
        assert_eq!(safe_component("x/../../y"), "x_______y");
        assert_eq!(safe_component("C:\\a"), "C__a");
        assert_eq!(safe_component(""), "unnamed");
        assert_eq!(safe_component("paper-line_2"), "paper-line_2");
    }
}
