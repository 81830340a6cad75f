use super::{field, rigid, wrote, Cell, Column, Table};
use rotcore::{Quaternion, RigidTransform, Vec3};
use std::path::Path;

/// A cell's text between two character offsets of a line.
fn chars(line: &str, from: usize, to: usize) -> String {
    line.chars().skip(from).take(to - from).collect()
}

#[test]
fn columns_line_up_at_the_widths_summed_from_the_specification() {
    // (sep, width, right-aligned, decimals) of each column.
    let spec = [("", 6, true, 0), (" ", 11, true, 3), ("  ", 8, true, 4), (" | ", 9, false, 0)];
    let columns = spec
        .iter()
        .map(|&(sep, w, right, d)| {
            if right {
                Column::right(sep, w, d)
            } else {
                Column::left(sep, w)
            }
        })
        .collect();
    let table = Table::new(columns).ending(" |");
    let rows: [(i64, f64, f64, &str); 3] = [
        (0, 0.0, 1.5e-5, "x,y,z"),
        (-12_345, 99_999.999_4, -2.718_281_8, "-y,x-y,z"),
        (7, -0.000_4, 123.456_78, "Å é"),
    ];
    let mut out = String::new();
    table.header(&mut out, &["frame", "time/ps", "RMSD/Å", "op"]);
    for &(k, t, r, op) in &rows {
        table.row(&mut out, &[Cell::Int(k), Cell::Real(t), Cell::Real(r), Cell::Text(op)]);
    }
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 4);
    // Each column's span, from the separators and widths alone.
    let mut spans = Vec::new();
    let mut at = 0;
    for &(sep, w, ..) in &spec {
        at += sep.chars().count();
        spans.push((at, at + w));
        at += w;
    }
    for (n, line) in lines.iter().enumerate() {
        assert_eq!(line.chars().count(), at + 2, "{line:?}");
        assert!(line.ends_with(" |"));
        let mut prev = 0;
        for (&(sep, _, right, d), &(a, b)) in spec.iter().zip(&spans) {
            assert_eq!(chars(line, a - sep.chars().count(), a), sep);
            assert_eq!(prev + sep.chars().count(), a);
            prev = b;
            let cell = chars(line, a, b);
            let text = cell.trim();
            // The padding is on the side the alignment says.
            if right {
                assert!(cell.ends_with(text), "{cell:?}");
            } else {
                assert!(cell.starts_with(text), "{cell:?}");
            }
            if n > 0 && right && d > 0 {
                let (_, t, r, _) = rows[n - 1];
                let want = if a == spans[1].0 { t } else { r };
                let got: f64 = text.parse().unwrap();
                assert!((got - want).abs() <= 0.5 * 10f64.powi(-(d as i32)) + 1e-12);
                assert_eq!(text.split('.').nth(1).map(str::len), Some(d));
            }
        }
        if n > 0 {
            let got: i64 = chars(line, spans[0].0, spans[0].1).trim().parse().unwrap();
            assert_eq!(got, rows[n - 1].0);
        }
    }
}

#[test]
fn a_cell_wider_than_its_column_is_written_whole() {
    let table = Table::new(vec![Column::right("", 3, 0), Column::right(" ", 4, 1)]);
    let mut out = String::new();
    table.row(&mut out, &[Cell::Int(123_456), Cell::Real(2.25)]);
    // The integer keeps every digit; the next column follows it.
    assert_eq!(out, format!("123456 {}\n", " 2.2"));
}

#[test]
fn fields_start_their_values_in_one_column() {
    let mut out = String::new();
    for label in ["(R|t)", "intrinsic", "location", "symbol", "abcdefghijklm"] {
        field(&mut out, label, "VALUE");
    }
    for line in out.lines() {
        assert_eq!(line.find("VALUE"), Some(2 + 13), "{line:?}");
        assert!(line.starts_with("  "));
    }
}

#[test]
fn a_rigid_transform_reads_back_as_its_matrix_translation_quaternion_and_angle() {
    let (x, y, z, w) = (0.1_f64, -0.7, 0.3, 0.5);
    let n = (x * x + y * y + z * z + w * w).sqrt();
    let (x, y, z, w) = (x / n, y / n, z / n, w / n);
    let q = Quaternion::try_new(x, y, z, w).unwrap();
    let t = RigidTransform::new(q, Vec3::new(12.5, -0.25, 1e3));
    let mut out = String::new();
    rigid(&mut out, &t);
    let lines: Vec<&str> = out.lines().collect();
    let nums = |l: &str, skip: usize| -> Vec<f64> {
        l.split([' ', '(', ')', ',', '°'])
            .filter_map(|s| s.parse().ok())
            .skip(skip)
            .collect()
    };
    // R from the quaternion (scalar last), written out independently.
    let r = [
        [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - z * w), 2.0 * (x * z + y * w)],
        [2.0 * (x * y + z * w), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - x * w)],
        [2.0 * (x * z - y * w), 2.0 * (y * z + x * w), 1.0 - 2.0 * (x * x + y * y)],
    ];
    for (i, row) in r.iter().enumerate() {
        assert!(lines[i].starts_with("  R  "));
        let got = nums(lines[i], 0);
        assert_eq!(got.len(), 3);
        for (g, want) in got.iter().zip(row) {
            assert!((g - want).abs() <= 5e-9, "{g} {want}");
        }
    }
    assert!(lines[3].starts_with("  t  ") && lines[3].ends_with(" Å"));
    assert_eq!(nums(lines[3], 0), vec![12.5, -0.25, 1000.0]);
    let quat = nums(lines[4], 0);
    for (g, want) in quat.iter().zip([x, y, z, w]) {
        assert!((g - want).abs() <= 5e-11);
    }
    let aa = nums(lines[5], 0);
    let half = w.acos();
    let want = [2.0 * half.to_degrees(), x / half.sin(), y / half.sin(), z / half.sin()];
    for (g, w) in aa.iter().zip(want) {
        assert!((g - w).abs() <= 5e-7, "{g} {w}");
    }
    assert_eq!(lines.len(), 6);
}

#[test]
fn the_wrote_line_names_the_output_as_given() {
    let mut out = String::new();
    wrote(&mut out, Path::new("dir/x y.pdb"), "moved onto b.pdb");
    assert_eq!(out, "wrote dir/x y.pdb moved onto b.pdb\n");
}
