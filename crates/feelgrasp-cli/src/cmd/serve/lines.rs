//! Lines of a byte stream with a maximum length: a longer line is skipped
//! up to its newline without being kept in memory, and reported as such.

use std::io::{self, BufRead, BufReader, Read};

/// One line read.
#[derive(Debug, PartialEq, Eq)]
pub enum Line {
    /// The line's bytes, without its `\n` (nor a `\r` before it).
    Text(Vec<u8>),
    /// A line of this many bytes, over the maximum: its bytes were dropped.
    TooLong(usize),
}

/// Reads lines of at most `max` bytes from `R`.
pub struct LineReader<R> {
    input: BufReader<R>,
    max: usize,
}

impl<R: Read> LineReader<R> {
    /// Lines of at most `max` bytes (the newline not counted).
    pub fn new(input: R, max: usize) -> Self {
        LineReader {
            input: BufReader::with_capacity(64 * 1024, input),
            max,
        }
    }

    /// The next line, or `None` at the end of the stream. A last line
    /// without a newline is a line.
    pub fn next_line(&mut self) -> io::Result<Option<Line>> {
        let mut kept = Vec::new();
        let mut length = 0usize;
        loop {
            let chunk = match self.input.fill_buf() {
                Ok(c) => c,
                Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
                Err(e) => return Err(e),
            };
            if chunk.is_empty() {
                return Ok(match length {
                    0 => None,
                    n if n > self.max => Some(Line::TooLong(n)),
                    _ => Some(Line::Text(trim_cr(kept))),
                });
            }
            let (part, used, ends) = match chunk.iter().position(|&b| b == b'\n') {
                Some(i) => (&chunk[..i], i + 1, true),
                None => (chunk, chunk.len(), false),
            };
            length += part.len();
            if length <= self.max {
                kept.extend_from_slice(part);
            } else if !kept.is_empty() {
                kept = Vec::new(); // over the limit: drop what was kept
            }
            self.input.consume(used);
            if ends {
                return Ok(Some(if length > self.max {
                    Line::TooLong(length)
                } else {
                    Line::Text(trim_cr(kept))
                }));
            }
        }
    }
}

fn trim_cr(mut line: Vec<u8>) -> Vec<u8> {
    if line.last() == Some(&b'\r') {
        line.pop();
    }
    line
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all(input: &[u8], max: usize) -> Vec<Line> {
        let mut r = LineReader::new(input, max);
        std::iter::from_fn(|| r.next_line().unwrap()).collect()
    }

    fn text(s: &str) -> Line {
        Line::Text(s.as_bytes().to_vec())
    }

    #[test]
    fn lines_are_split_at_newlines_with_or_without_a_last_newline() {
        assert_eq!(
            all(b"a\r\nbc\n\nd", 10),
            [text("a"), text("bc"), text(""), text("d")]
        );
        assert_eq!(all(b"", 10), []);
    }

    #[test]
    fn a_line_over_the_limit_is_skipped_and_counted() {
        assert_eq!(
            all(b"12345\n123456\nab", 5),
            [text("12345"), Line::TooLong(6), text("ab")]
        );
        assert_eq!(all(b"1234567", 5), [Line::TooLong(7)]);
    }

    /// A reader that hands out one byte at a time, as a slow socket does.
    struct Trickle<'a>(&'a [u8]);

    impl Read for Trickle<'_> {
        fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
            let Some((&first, rest)) = self.0.split_first() else {
                return Ok(0);
            };
            buf[0] = first;
            self.0 = rest;
            Ok(1)
        }
    }

    #[test]
    fn a_huge_line_in_small_pieces_is_not_kept() {
        let mut input = vec![b'x'; 200_000];
        input.extend_from_slice(b"\nok\n");
        let mut r = LineReader::new(Trickle(&input), 1000);
        assert_eq!(r.next_line().unwrap(), Some(Line::TooLong(200_000)));
        assert_eq!(r.next_line().unwrap(), Some(text("ok")));
        assert_eq!(r.next_line().unwrap(), None);
    }
}
