//! Text on pictures from an 8 × 8 bitmap font (ASCII), drawn straight into an RGB buffer, so
//! no picture depends on system font libraries.

use font8x8::{BASIC_FONTS, UnicodeFonts};

/// Draws `s` into the RGB buffer `buf` of `size` = (width, height) pixels with its top-left
/// corner at `at`, each font pixel `scale` pixels square; what falls outside is clipped.
pub fn draw_text(
    buf: &mut [u8],
    size: (u32, u32),
    at: (i32, i32),
    s: &str,
    scale: i32,
    color: [u8; 3],
) {
    let (w, h) = (size.0 as i32, size.1 as i32);
    for (k, ch) in s.chars().enumerate() {
        let Some(glyph) = BASIC_FONTS.get(ch) else { continue };
        for (row, bits) in glyph.iter().enumerate() {
            for col in 0..8 {
                if bits >> col & 1 == 1 {
                    for dy in 0..scale {
                        for dx in 0..scale {
                            let px = at.0 + (k as i32 * 8 + col) * scale + dx;
                            let py = at.1 + row as i32 * scale + dy;
                            if (0..w).contains(&px) && (0..h).contains(&py) {
                                let o = ((py * w + px) * 3) as usize;
                                buf[o..o + 3].copy_from_slice(&color);
                            }
                        }
                    }
                }
            }
        }
    }
}

/// Width in pixels of `s` drawn at `scale`.
pub fn text_width(s: &str, scale: i32) -> i32 {
    s.chars().count() as i32 * 8 * scale
}
