//! The RMSD matrix as a PNG heat map with a colour bar, drawn with
//! plotters' bitmap backend into memory and encoded with `png`.
//!
//! Labels use a small built-in 5 × 7 pixel font drawn as rectangles, so no
//! system font (and no font library) is needed.

use plotters::prelude::*;
use plotters::style::colors::colormaps::ViridisRGB;
use rotgpu::RmsdMatrix;

/// 5 × 7 glyphs, one `u8` a row (bit 4 = left column).
fn glyph(c: char) -> [u8; 7] {
    match c {
        '0' => [0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E],
        '1' => [0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E],
        '2' => [0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F],
        '3' => [0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E],
        '4' => [0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02],
        '5' => [0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E],
        '6' => [0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E],
        '7' => [0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08],
        '8' => [0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E],
        '9' => [0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C],
        '.' => [0, 0, 0, 0, 0, 0x0C, 0x0C],
        '-' => [0, 0, 0, 0x1F, 0, 0, 0],
        '(' => [0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02],
        ')' => [0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08],
        'A' => [0x0E, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11],
        // Å: the ring sits on the A.
        'Å' => [0x04, 0x0A, 0x04, 0x0E, 0x11, 0x1F, 0x11],
        'D' => [0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C],
        'E' => [0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F],
        'L' => [0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F],
        'M' => [0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11],
        'O' => [0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E],
        'R' => [0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11],
        'S' => [0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E],
        _ => [0; 7],
    }
}

/// Pixel size of a font dot.
const DOT: i32 = 2;
/// Advance of one character.
const ADVANCE: i32 = 6 * DOT;

fn text_width(s: &str) -> i32 {
    ADVANCE * i32::try_from(s.chars().count()).unwrap_or(0)
}

/// Draws `s` with its top-left corner at (x, y).
fn text<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    s: &str,
    (x, y): (i32, i32),
) -> Result<(), String> {
    for (k, c) in s.chars().enumerate() {
        let x0 = x + ADVANCE * i32::try_from(k).unwrap_or(0);
        for (row, bits) in glyph(c).iter().enumerate() {
            for col in 0..5 {
                if bits & (0x10 >> col) != 0 {
                    let (px, py) = (x0 + col * DOT, y + i32::try_from(row).unwrap_or(0) * DOT);
                    area.draw(&Rectangle::new(
                        [(px, py), (px + DOT, py + DOT)],
                        BLACK.filled(),
                    ))
                    .map_err(|e| e.to_string())?;
                }
            }
        }
    }
    Ok(())
}

fn label(v: f64) -> String {
    if v >= 100.0 {
        format!("{v:.0}")
    } else if v >= 10.0 {
        format!("{v:.1}")
    } else {
        format!("{v:.2}")
    }
}

/// The heat map of `m` (rows and columns labelled by `models`) as PNG bytes.
///
/// # Errors
/// A message when drawing or encoding fails.
pub fn draw(m: &RmsdMatrix, models: &[i64]) -> Result<Vec<u8>, String> {
    let f = i32::try_from(m.frames()).map_err(|_| "too many models to draw".to_owned())?;
    let cell = (720 / f.max(1)).clamp(1, 32);
    let side = cell * f;
    let (left, top, right, bottom) = (80, 24, 150, 48);
    let (w, h) = (left + side + right, top + side + bottom);
    let (wu, hu) = (
        u32::try_from(w).map_err(|e| e.to_string())?,
        u32::try_from(h).map_err(|e| e.to_string())?,
    );
    let mut buf = vec![255u8; (wu * hu * 3) as usize];
    let max = m.max().max(f64::MIN_POSITIVE);
    {
        let root = BitMapBackend::with_buffer(&mut buf, (wu, hu)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let cells = (0..m.frames()).flat_map(|i| (0..m.frames()).map(move |j| (i, j)));
        for (i, j) in cells {
            let (x, y) = (
                left + cell * i32::try_from(j).unwrap_or(0),
                top + cell * i32::try_from(i).unwrap_or(0),
            );
            let c = ViridisRGB::get_color_normalized(m.get(i, j), 0.0, max);
            root.draw(&Rectangle::new([(x, y), (x + cell, y + cell)], c.filled()))
                .map_err(|e| e.to_string())?;
        }
        root.draw(&Rectangle::new(
            [(left - 1, top - 1), (left + side, top + side)],
            BLACK.stroke_width(1),
        ))
        .map_err(|e| e.to_string())?;
        // Model numbers: first, middle and last, on both axes.
        let picks: Vec<usize> = {
            let mut v = vec![0, m.frames() / 2, m.frames().saturating_sub(1)];
            v.dedup();
            v
        };
        for &k in &picks {
            let s = models.get(k).map_or(String::new(), ToString::to_string);
            let centre = cell * i32::try_from(k).unwrap_or(0) + cell / 2;
            text(&root, &s, (left - 8 - text_width(&s), top + centre - 7))?;
            text(
                &root,
                &s,
                (left + centre - text_width(&s) / 2, top + side + 8),
            )?;
        }
        text(
            &root,
            "MODEL",
            (left + side / 2 - text_width("MODEL") / 2, top + side + 28),
        )?;
        // The colour bar: max at the top, 0 at the bottom.
        let (bx, bw) = (left + side + 24, 22);
        for y in 0..side {
            let v = max * f64::from(side - 1 - y) / f64::from((side - 1).max(1));
            let c = ViridisRGB::get_color_normalized(v, 0.0, max);
            root.draw(&Rectangle::new(
                [(bx, top + y), (bx + bw, top + y + 1)],
                c.filled(),
            ))
            .map_err(|e| e.to_string())?;
        }
        root.draw(&Rectangle::new(
            [(bx - 1, top - 1), (bx + bw, top + side)],
            BLACK.stroke_width(1),
        ))
        .map_err(|e| e.to_string())?;
        for (frac, v) in [(0.0, max), (0.5, max / 2.0), (1.0, 0.0)] {
            #[allow(clippy::cast_possible_truncation)]
            let y = top + (frac * f64::from(side - 1)) as i32;
            root.draw(&Rectangle::new(
                [(bx + bw, y), (bx + bw + 5, y + 1)],
                BLACK.filled(),
            ))
            .map_err(|e| e.to_string())?;
            text(&root, &label(v), (bx + bw + 8, y - 7))?;
        }
        text(&root, "RMSD (Å)", (bx - 8, top + side + 28))?;
        root.present().map_err(|e| e.to_string())?;
    }
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, wu, hu);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header().map_err(|e| e.to_string())?;
        writer.write_image_data(&buf).map_err(|e| e.to_string())?;
    }
    Ok(out)
}
