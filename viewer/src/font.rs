//! A 3 x 5 bitmap font for the labels of rendered images: digits, a few letters and signs.

/// Glyph width, font pixels.
pub const WIDTH: usize = 3;

/// The five rows of a character, the high bit of the low three the leftmost pixel. Unknown
/// characters are blank.
pub fn glyph(c: char) -> [u8; 5] {
    match c {
        '0' => [0b111, 0b101, 0b101, 0b101, 0b111],
        '1' => [0b010, 0b110, 0b010, 0b010, 0b111],
        '2' => [0b111, 0b001, 0b111, 0b100, 0b111],
        '3' => [0b111, 0b001, 0b111, 0b001, 0b111],
        '4' => [0b101, 0b101, 0b111, 0b001, 0b001],
        '5' => [0b111, 0b100, 0b111, 0b001, 0b111],
        '6' => [0b111, 0b100, 0b111, 0b101, 0b111],
        '7' => [0b111, 0b001, 0b001, 0b010, 0b010],
        '8' => [0b111, 0b101, 0b111, 0b101, 0b111],
        '9' => [0b111, 0b101, 0b111, 0b001, 0b111],
        '.' => [0b000, 0b000, 0b000, 0b000, 0b010],
        '-' => [0b000, 0b000, 0b111, 0b000, 0b000],
        '=' => [0b000, 0b111, 0b000, 0b111, 0b000],
        '/' => [0b001, 0b001, 0b010, 0b100, 0b100],
        't' => [0b010, 0b111, 0b010, 0b010, 0b011],
        's' => [0b011, 0b100, 0b010, 0b001, 0b110],
        'c' => [0b000, 0b011, 0b100, 0b100, 0b011],
        'm' => [0b000, 0b110, 0b111, 0b101, 0b101],
        'x' => [0b000, 0b101, 0b010, 0b101, 0b101],
        'v' => [0b000, 0b101, 0b101, 0b101, 0b010],
        _ => [0; 5],
    }
}
