//! Positions in the file's text, and serde's words made plain, for error messages.

/// The key whose value starts at byte `at`, when `at` follows `key =` (or `key = [`) on its
/// line: for naming the key in a value's error.
pub(super) fn key_before(text: &str, at: usize) -> Option<&str> {
    let at = at.min(text.len());
    if !text.is_char_boundary(at) {
        return None;
    }
    let line_start = text[..at].rfind('\n').map_or(0, |i| i + 1);
    let before = &text[line_start..at];
    let eq = before.rfind('=')?;
    let key = before[..eq].trim_end();
    // The key: the trailing run of bare-key characters (all ASCII, so byte offsets are safe).
    let start = key
        .char_indices()
        .rev()
        .find(|(_, c)| !(c.is_ascii_alphanumeric() || *c == '_' || *c == '-'))
        .map_or(0, |(i, c)| i + c.len_utf8());
    let key = &key[start..];
    (!key.is_empty()).then_some(key)
}

/// serde's words for types, as a scene file's author knows them: "expected i64" is "expected a
/// whole number", a "struct CameraFile" is a table, a "sequence" a list.
pub(super) fn plain_words(message: &str) -> String {
    let mut m = message.to_string();
    // "expected struct OrbitFile with 3 elements" / "expected struct CameraFile"
    while let Some(at) = m.find("expected struct ") {
        let rest = &m[at + "expected struct ".len()..];
        let name_end = rest
            .find(|c: char| !c.is_ascii_alphanumeric())
            .unwrap_or(rest.len());
        let mut end = at + "expected struct ".len() + name_end;
        if let Some(tail) = m[end..].strip_prefix(" with ") {
            if let Some(e) = tail.find(" elements") {
                end += " with ".len() + e + " elements".len();
            }
        }
        m.replace_range(
            at..end,
            "expected a table (`{ key = value, … }` or a [section])",
        );
    }
    for (from, to) in [
        ("invalid type: ", "got "),
        ("invalid length ", "got a list of length "),
        ("floating point `", "the number `"),
        ("integer `", "the whole number `"),
        ("string \"", "the text \""),
        ("boolean `", "the boolean `"),
        (", expected i64", ", expected a whole number"),
        (", expected u32", ", expected a whole number"),
        (", expected u64", ", expected a whole number"),
        (", expected f64", ", expected a number"),
        (", expected f32", ", expected a number"),
        ("got map,", "got a table,"),
        ("got sequence,", "got a list,"),
        ("expected a sequence", "expected a list [ … ]"),
        ("expected a map", "expected a table"),
    ] {
        m = m.replace(from, to);
    }
    m
}

/// 1-based (line, column) of byte offset `at` in `text`.
pub(super) fn line_col(text: &str, at: usize) -> (usize, usize) {
    let at = at.min(text.len());
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let column = before.rfind('\n').map_or(at, |nl| at - nl - 1) + 1;
    (line, column)
}
