//! Test support shared by the loaders' no-panic property tests.

/// Mutates `base` for a fuzz case: splits it into tokens after each of `separators`, applies
/// `ops` (`(op, at, with)`: remove, replace or insert `replacements[with]` at token `at`), joins
/// the tokens with `join` and truncates the text at `cut` (on a char boundary).
pub(crate) fn mutate(
    base: &str,
    separators: &[char],
    replacements: &[&'static str],
    join: &str,
    ops: &[(u8, usize, usize)],
    cut: Option<usize>,
) -> String {
    let mut tokens: Vec<&str> = base.split_inclusive(separators).collect();
    for &(op, at, with) in ops {
        if tokens.is_empty() {
            break;
        }
        let i = at % tokens.len();
        let r = replacements[with % replacements.len()];
        match op % 3 {
            0 => {
                tokens.remove(i);
            }
            1 => tokens[i] = r,
            _ => tokens.insert(i, r),
        }
    }
    let mut text = tokens.join(join);
    if let Some(cut) = cut {
        let mut cut = cut % (text.len() + 1);
        while !text.is_char_boundary(cut) {
            cut -= 1;
        }
        text.truncate(cut);
    }
    text
}
