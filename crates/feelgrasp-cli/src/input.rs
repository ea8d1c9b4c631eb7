//! Reading the JSON text the commands take (grasps, one per line with
//! `--jsonl`): without a leading byte-order mark. Hand side and parameter
//! files are read by the library, which skips the mark itself.

/// The byte-order mark some editors put at the start of a UTF-8 file.
const BOM: char = '\u{feff}';

/// `text` without a leading byte-order mark (U+FEFF), which JSON parsers
/// refuse but some editors write.
pub fn strip_bom(text: &str) -> &str {
    text.strip_prefix(BOM).unwrap_or(text)
}
