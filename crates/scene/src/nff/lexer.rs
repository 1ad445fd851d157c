//! The NFF tokenizer: whitespace-separated words of the text as slices with their 1-based
//! line, `#` comments skipped to the end of the line. A leaf of the reader.

/// A whitespace-separated word of the file, with its 1-based line.
#[derive(Clone, Copy, Debug)]
pub(super) struct Token<'a> {
    pub(super) text: &'a str,
    pub(super) line: usize,
}

/// Splits the text into tokens, skipping whitespace and `#` comments.
#[derive(Clone, Debug)]
pub(super) struct Lexer<'a> {
    pub(super) text: &'a str,
    pub(super) pos: usize,
    pub(super) line: usize,
}

pub(super) fn is_space(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\r' | b'\n' | 0x0b | 0x0c)
}

impl<'a> Lexer<'a> {
    pub(super) fn next_token(&mut self) -> Option<Token<'a>> {
        let bytes = self.text.as_bytes();
        loop {
            let &b = bytes.get(self.pos)?;
            match b {
                b'\n' => {
                    self.line += 1;
                    self.pos += 1;
                }
                b'#' => {
                    self.pos += bytes[self.pos..]
                        .iter()
                        .position(|&c| c == b'\n')
                        .unwrap_or(bytes.len() - self.pos);
                }
                _ if is_space(b) => self.pos += 1,
                _ => break,
            }
        }
        let start = self.pos;
        self.pos += bytes[start..]
            .iter()
            .position(|&c| is_space(c) || c == b'#')
            .unwrap_or(bytes.len() - start);
        // Token boundaries are ASCII bytes or the end, hence char boundaries.
        Some(Token {
            text: &self.text[start..self.pos],
            line: self.line,
        })
    }

    pub(super) fn peek(&self) -> Option<Token<'a>> {
        self.clone().next_token()
    }

    /// Bytes not yet read: an upper bound for anything the rest of the file can hold.
    pub(super) fn remaining(&self) -> usize {
        self.text.len() - self.pos
    }
}

/// Could this token be meant as a number? (Keywords start with a letter; `nan` and `inf` are
/// numbers here, so that they are reported as such.)
pub(super) fn looks_numeric(t: &str) -> bool {
    matches!(t.as_bytes().first(), Some(b'0'..=b'9' | b'+' | b'-' | b'.'))
        || t.parse::<f32>().is_ok()
}

/// A token quoted for a message, cut short if long.
pub(super) fn show(t: &str) -> String {
    const MAX_CHARS: usize = 40;
    match t.char_indices().nth(MAX_CHARS) {
        Some((cut, _)) => format!("{:?}...", &t[..cut]),
        None => format!("{t:?}"),
    }
}
