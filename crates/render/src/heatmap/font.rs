//! A 5x7 bitmap font of digits, lower-case letters and a few signs, drawn into RGB pixels at
//! an integer scale: the colour bar's numbers and the figure's labels need text, and neither
//! the machines that render nor CI are sure to have a font file (plotters draws text only
//! from a TrueType font found at run time). The glyphs are fixed bits, so the same text gives
//! the same pixels everywhere.
//!
//! Self-contained (no `crate::` paths): `xtask` includes this file by path for its figure's
//! labels.

/// Glyph width in font pixels.
pub const GLYPH_W: u32 = 5;
/// Glyph height in font pixels.
pub const GLYPH_H: u32 = 7;
/// Advance from one glyph to the next in font pixels (one column of space).
pub const ADVANCE: u32 = GLYPH_W + 1;

/// The rows of a glyph, top first, bit 4 the leftmost column; `None` for a character the font
/// lacks.
fn glyph(c: char) -> Option<[u8; 7]> {
    let rows: [&str; 7] = match c {
        '0' => [
            ".###.", "#...#", "#..##", "#.#.#", "##..#", "#...#", ".###.",
        ],
        '1' => [
            "..#..", ".##..", "..#..", "..#..", "..#..", "..#..", ".###.",
        ],
        '2' => [
            ".###.", "#...#", "....#", "...#.", "..#..", ".#...", "#####",
        ],
        '3' => [
            "####.", "....#", "....#", ".###.", "....#", "....#", "####.",
        ],
        '4' => [
            "...#.", "..##.", ".#.#.", "#..#.", "#####", "...#.", "...#.",
        ],
        '5' => [
            "#####", "#....", "####.", "....#", "....#", "#...#", ".###.",
        ],
        '6' => [
            "..##.", ".#...", "#....", "####.", "#...#", "#...#", ".###.",
        ],
        '7' => [
            "#####", "....#", "...#.", "..#..", ".#...", ".#...", ".#...",
        ],
        '8' => [
            ".###.", "#...#", "#...#", ".###.", "#...#", "#...#", ".###.",
        ],
        '9' => [
            ".###.", "#...#", "#...#", ".####", "....#", "...#.", ".##..",
        ],
        'a' => [
            ".....", ".....", ".###.", "....#", ".####", "#...#", ".####",
        ],
        'b' => [
            "#....", "#....", "####.", "#...#", "#...#", "#...#", "####.",
        ],
        'c' => [
            ".....", ".....", ".###.", "#....", "#....", "#...#", ".###.",
        ],
        'd' => [
            "....#", "....#", ".####", "#...#", "#...#", "#...#", ".####",
        ],
        'e' => [
            ".....", ".....", ".###.", "#...#", "#####", "#....", ".###.",
        ],
        'f' => [
            "..##.", ".#..#", ".#...", "###..", ".#...", ".#...", ".#...",
        ],
        'g' => [
            ".....", ".####", "#...#", "#...#", ".####", "....#", ".###.",
        ],
        'h' => [
            "#....", "#....", "#.##.", "##..#", "#...#", "#...#", "#...#",
        ],
        'i' => [
            "..#..", ".....", ".##..", "..#..", "..#..", "..#..", ".###.",
        ],
        'j' => [
            "...#.", ".....", "..##.", "...#.", "...#.", "#..#.", ".##..",
        ],
        'k' => [
            "#....", "#....", "#..#.", "#.#..", "##...", "#.#..", "#..#.",
        ],
        'l' => [
            ".##..", "..#..", "..#..", "..#..", "..#..", "..#..", ".###.",
        ],
        'm' => [
            ".....", ".....", "##.#.", "#.#.#", "#.#.#", "#...#", "#...#",
        ],
        'n' => [
            ".....", ".....", "#.##.", "##..#", "#...#", "#...#", "#...#",
        ],
        'o' => [
            ".....", ".....", ".###.", "#...#", "#...#", "#...#", ".###.",
        ],
        'p' => [
            ".....", ".....", "####.", "#...#", "####.", "#....", "#....",
        ],
        'q' => [
            ".....", ".....", ".####", "#...#", ".####", "....#", "....#",
        ],
        'r' => [
            ".....", ".....", "#.##.", "##..#", "#....", "#....", "#....",
        ],
        's' => [
            ".....", ".....", ".####", "#....", ".###.", "....#", "####.",
        ],
        't' => [
            ".#...", ".#...", "###..", ".#...", ".#...", ".#..#", "..##.",
        ],
        'u' => [
            ".....", ".....", "#...#", "#...#", "#...#", "#..##", ".##.#",
        ],
        'v' => [
            ".....", ".....", "#...#", "#...#", "#...#", ".#.#.", "..#..",
        ],
        'w' => [
            ".....", ".....", "#...#", "#...#", "#.#.#", "#.#.#", ".#.#.",
        ],
        'x' => [
            ".....", ".....", "#...#", ".#.#.", "..#..", ".#.#.", "#...#",
        ],
        'y' => [
            ".....", ".....", "#...#", "#...#", ".####", "....#", ".###.",
        ],
        'z' => [
            ".....", ".....", "#####", "...#.", "..#..", ".#...", "#####",
        ],
        '.' => [
            ".....", ".....", ".....", ".....", ".....", ".##..", ".##..",
        ],
        ',' => [
            ".....", ".....", ".....", ".....", ".##..", "..#..", ".#...",
        ],
        '-' => [
            ".....", ".....", ".....", "#####", ".....", ".....", ".....",
        ],
        '+' => [
            ".....", "..#..", "..#..", "#####", "..#..", "..#..", ".....",
        ],
        ':' => [
            ".....", ".##..", ".##..", ".....", ".##..", ".##..", ".....",
        ],
        '=' => [
            ".....", ".....", "#####", ".....", "#####", ".....", ".....",
        ],
        '>' => [
            ".#...", "..#..", "...#.", "....#", "...#.", "..#..", ".#...",
        ],
        '(' => [
            "...#.", "..#..", ".#...", ".#...", ".#...", "..#..", "...#.",
        ],
        ')' => [
            ".#...", "..#..", "...#.", "...#.", "...#.", "..#..", ".#...",
        ],
        '/' => [
            ".....", "....#", "...#.", "..#..", ".#...", "#....", ".....",
        ],
        ' ' => [
            ".....", ".....", ".....", ".....", ".....", ".....", ".....",
        ],
        _ => return None,
    };
    let mut bits = [0u8; 7];
    for (b, row) in bits.iter_mut().zip(rows) {
        *b = row
            .bytes()
            .fold(0, |acc, ch| (acc << 1) | u8::from(ch == b'#'));
    }
    Some(bits)
}

/// Width in image pixels of `text` drawn at `scale` (no trailing space column).
pub fn text_width(text: &str, scale: u32) -> u32 {
    let n = text.chars().count() as u32;
    if n == 0 {
        0
    } else {
        (n * ADVANCE - 1) * scale
    }
}

/// Height in image pixels of a line drawn at `scale`.
pub fn text_height(scale: u32) -> u32 {
    GLYPH_H * scale
}

/// Draws `text` with its top-left corner at (`x`, `y`) in `color` into the row-major RGB
/// buffer `rgb` of `width` x `height` pixels, each font pixel a `scale` x `scale` square;
/// what falls outside the buffer is clipped, and characters the font lacks are drawn as a
/// filled box (so a missing glyph shows instead of vanishing).
#[allow(clippy::too_many_arguments)]
pub fn draw_text(
    rgb: &mut [u8],
    width: u32,
    height: u32,
    x: i64,
    y: i64,
    text: &str,
    scale: u32,
    color: [u8; 3],
) {
    let scale = scale.max(1);
    let mut pen = x;
    for c in text.chars() {
        let bits = glyph(c.to_ascii_lowercase()).unwrap_or([0x1f; 7]);
        for (row, b) in bits.iter().enumerate() {
            for col in 0..GLYPH_W {
                if b & (1 << (GLYPH_W - 1 - col)) == 0 {
                    continue;
                }
                for dy in 0..scale {
                    for dx in 0..scale {
                        let px = pen + i64::from(col * scale + dx);
                        let py = y + (row as i64) * i64::from(scale) + i64::from(dy);
                        if px < 0 || py < 0 || px >= i64::from(width) || py >= i64::from(height) {
                            continue;
                        }
                        let at = (py as usize * width as usize + px as usize) * 3;
                        rgb[at..at + 3].copy_from_slice(&color);
                    }
                }
            }
        }
        pen += i64::from(ADVANCE * scale);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_glyph_is_five_columns_and_digits_differ() {
        let digits: Vec<[u8; 7]> = ('0'..='9').map(|c| glyph(c).unwrap()).collect();
        for (i, a) in digits.iter().enumerate() {
            assert!(a.iter().all(|&r| r < 32));
            for b in &digits[i + 1..] {
                assert_ne!(a, b);
            }
        }
        let label = "steps tests rays bsp kd ships tree balls 0.5";
        assert!(label.chars().all(|c| glyph(c).is_some()));
        assert!(glyph('é').is_none());
    }

    #[test]
    fn text_is_drawn_at_its_place_and_clipped() {
        let (w, h) = (20u32, 10u32);
        let mut rgb = vec![0u8; (w * h * 3) as usize];
        draw_text(&mut rgb, w, h, 1, 1, "1", 1, [255, 0, 0]);
        // "1": the top row has one pixel at column 2 of the glyph.
        let at = |x: u32, y: u32| &rgb[((y * w + x) * 3) as usize..((y * w + x) * 3 + 3) as usize];
        assert_eq!(at(3, 1), [255, 0, 0]);
        assert_eq!(at(2, 1), [0, 0, 0]);
        // The bottom row ".###." spans columns 1..4.
        assert_eq!(at(2, 7), [255, 0, 0]);
        assert_eq!(at(4, 7), [255, 0, 0]);
        assert_eq!(at(5, 7), [0, 0, 0]);
        assert_eq!(text_width("12", 2), 22);
        // Off the buffer: no panic, nothing drawn.
        let mut small = vec![0u8; 3];
        draw_text(&mut small, 1, 1, -3, -3, "88", 3, [1, 2, 3]);
    }
}
