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

/// A drawing area of the heat map.
type Area<DB> = DrawingArea<DB, plotters::coord::Shift>;

/// Pixel size of a font dot.
const DOT: i32 = 2;
/// Advance of one character.
const ADVANCE: i32 = 6 * DOT;

fn text_width(s: &str) -> i32 {
    ADVANCE * i32::try_from(s.chars().count()).unwrap_or(0)
}

/// Draws `s` with its top-left corner at (x, y).
fn text<DB: DrawingBackend>(area: &Area<DB>, s: &str, (x, y): (i32, i32)) -> Result<(), String> {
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

/// Where the heat map's parts go, in pixels.
struct Layout {
    /// Side of one matrix cell.
    cell: i32,
    /// Side of the matrix.
    side: i32,
    /// Margins left of and above the matrix.
    left: i32,
    top: i32,
    /// The image size.
    width: u32,
    height: u32,
    /// The value at the top of the colour scale.
    max: f64,
}

impl Layout {
    fn new(m: &RmsdMatrix) -> Result<Self, String> {
        let f = i32::try_from(m.frames()).map_err(|_| "too many models to draw".to_owned())?;
        let cell = (720 / f.max(1)).clamp(1, 32);
        let side = cell * f;
        let (left, top, right, bottom) = (80, 24, 150, 48);
        let size = |x: i32| u32::try_from(x).map_err(|e| e.to_string());
        Ok(Self {
            cell,
            side,
            left,
            top,
            width: size(left + side + right)?,
            height: size(top + side + bottom)?,
            max: m.max().max(f64::MIN_POSITIVE),
        })
    }
}

/// The heat map of `m` (rows and columns labelled by `models`) as PNG bytes.
///
/// # Errors
/// A message when drawing or encoding fails.
pub fn draw(m: &RmsdMatrix, models: &[i64]) -> Result<Vec<u8>, String> {
    let l = Layout::new(m)?;
    let mut buf = vec![255u8; (l.width * l.height * 3) as usize];
    {
        let size = (l.width, l.height);
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        cells(&root, &l, m)?;
        axis_labels(&root, &l, m.frames(), models)?;
        colour_bar(&root, &l)?;
        root.present().map_err(|e| e.to_string())?;
    }
    encode(&buf, l.width, l.height)
}

/// The matrix, one coloured square a value, framed.
fn cells<DB: DrawingBackend>(area: &Area<DB>, l: &Layout, m: &RmsdMatrix) -> Result<(), String> {
    let (cell, left, top, side) = (l.cell, l.left, l.top, l.side);
    let at = |k: usize| cell * i32::try_from(k).unwrap_or(0);
    let all = (0..m.frames()).flat_map(|i| (0..m.frames()).map(move |j| (i, j)));
    for (i, j) in all {
        let (x, y) = (left + at(j), top + at(i));
        let c = ViridisRGB::get_color_normalized(m.get(i, j), 0.0, l.max);
        area.draw(&Rectangle::new([(x, y), (x + cell, y + cell)], c.filled()))
            .map_err(|e| e.to_string())?;
    }
    area.draw(&Rectangle::new(
        [(left - 1, top - 1), (left + side, top + side)],
        BLACK.stroke_width(1),
    ))
    .map_err(|e| e.to_string())
}

/// Model numbers: first, middle and last, on both axes, and the axis name.
fn axis_labels<DB: DrawingBackend>(
    area: &Area<DB>,
    l: &Layout,
    frames: usize,
    models: &[i64],
) -> Result<(), String> {
    let (cell, left, top, side) = (l.cell, l.left, l.top, l.side);
    let mut picks = vec![0, frames / 2, frames.saturating_sub(1)];
    picks.dedup();
    for &k in &picks {
        let s = models.get(k).map_or(String::new(), ToString::to_string);
        let centre = cell * i32::try_from(k).unwrap_or(0) + cell / 2;
        text(area, &s, (left - 8 - text_width(&s), top + centre - 7))?;
        let below = (left + centre - text_width(&s) / 2, top + side + 8);
        text(area, &s, below)?;
    }
    let name = (left + side / 2 - text_width("MODEL") / 2, top + side + 28);
    text(area, "MODEL", name)
}

/// The colour bar right of the matrix: max at the top, 0 at the bottom,
/// with three ticks and the unit.
fn colour_bar<DB: DrawingBackend>(area: &Area<DB>, l: &Layout) -> Result<(), String> {
    let (top, side, max) = (l.top, l.side, l.max);
    let (bx, bw) = (l.left + side + 24, 22);
    let rect = |a: (i32, i32), b: (i32, i32), style: ShapeStyle| {
        area.draw(&Rectangle::new([a, b], style))
            .map_err(|e| e.to_string())
    };
    for y in 0..side {
        let v = max * f64::from(side - 1 - y) / f64::from((side - 1).max(1));
        let c = ViridisRGB::get_color_normalized(v, 0.0, max);
        rect((bx, top + y), (bx + bw, top + y + 1), c.filled())?;
    }
    let frame = BLACK.stroke_width(1);
    rect((bx - 1, top - 1), (bx + bw, top + side), frame)?;
    for (frac, v) in [(0.0, max), (0.5, max / 2.0), (1.0, 0.0)] {
        #[allow(clippy::cast_possible_truncation)]
        let y = top + (frac * f64::from(side - 1)) as i32;
        rect((bx + bw, y), (bx + bw + 5, y + 1), BLACK.filled())?;
        text(area, &label(v), (bx + bw + 8, y - 7))?;
    }
    text(area, "RMSD (Å)", (bx - 8, top + side + 28))
}

/// RGB pixels as PNG bytes.
fn encode(rgb: &[u8], width: u32, height: u32) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, width, height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header().map_err(|e| e.to_string())?;
        writer.write_image_data(rgb).map_err(|e| e.to_string())?;
    }
    Ok(out)
}
