//! Reading the JSON files the commands take (grasps, hand side files, hand
//! parameters): the whole text, without a leading byte-order mark.

use std::path::Path;

/// The byte-order mark some editors put at the start of a UTF-8 file.
const BOM: char = '\u{feff}';

/// `text` without a leading byte-order mark (U+FEFF), which JSON parsers
/// refuse but some editors write.
pub fn strip_bom(text: &str) -> &str {
    text.strip_prefix(BOM).unwrap_or(text)
}

/// The text of the JSON file at `path`, without a leading byte-order mark.
pub fn read_json_file(path: &Path) -> std::io::Result<String> {
    let text = std::fs::read_to_string(path)?;
    Ok(match text.strip_prefix(BOM) {
        Some(rest) => rest.to_string(),
        None => text,
    })
}
