use super::{field, rigid, rmsd_table, wrote, Cell, Column, RmsdRow, Table};
use rotcore::{Quaternion, RigidTransform, Vec3};
use std::path::Path;

/// A cell's text between two character offsets of a line.
fn chars(line: &str, from: usize, to: usize) -> String {
    line.chars().skip(from).take(to - from).collect()
}

/// (sep, width, right-aligned, decimals) of each column of the test table.
type Spec = (&'static str, usize, bool, usize);

const SPEC: [Spec; 4] = [
    ("", 6, true, 0),
    (" ", 11, true, 3),
    ("  ", 8, true, 4),
    (" | ", 9, false, 0),
];

/// A row of the test table: an integer, two reals, a text.
type Row = (i64, f64, f64, &'static str);

/// Each column's span of characters, from the separators and widths alone.
fn spans() -> Vec<(usize, usize)> {
    let mut at = 0;
    SPEC.iter()
        .map(|&(sep, w, ..)| {
            at += sep.chars().count();
            at += w;
            (at - w, at)
        })
        .collect()
}

/// Checks one line: the separators where the spans put them, each cell
/// padded on its alignment's side, the numbers read back to their
/// decimals.
fn check_line(line: &str, row: Option<Row>) {
    let spans = spans();
    assert_eq!(line.chars().count(), spans[3].1 + 2, "{line:?}");
    assert!(line.ends_with(" |"));
    for (k, (&(sep, _, right, d), &(a, b))) in SPEC.iter().zip(&spans).enumerate() {
        assert_eq!(chars(line, a - sep.chars().count(), a), sep);
        let cell = chars(line, a, b);
        let text = cell.trim();
        if right {
            assert!(cell.ends_with(text), "{cell:?}");
        } else {
            assert!(cell.starts_with(text), "{cell:?}");
        }
        let Some(row) = row else { continue };
        match k {
            0 => assert_eq!(text.parse::<i64>().unwrap(), row.0),
            1 | 2 => {
                let want = if k == 1 { row.1 } else { row.2 };
                let got: f64 = text.parse().unwrap();
                assert!((got - want).abs() <= 0.5 * 10f64.powi(-(d as i32)) + 1e-12);
                assert_eq!(text.split('.').nth(1).map(str::len), Some(d));
            }
            _ => assert_eq!(text, row.3),
        }
    }
}

#[test]
fn columns_line_up_at_the_widths_summed_from_the_specification() {
    let columns = SPEC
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
    let rows: [Row; 3] = [
        (0, 0.0, 1.5e-5, "x,y,z"),
        (-12_345, 99_999.999_4, -2.706_281_8, "-y,x-y,z"),
        (7, -0.000_4, 123.456_78, "Å é"),
    ];
    let mut out = String::new();
    table.header(&mut out, &["frame", "time/ps", "RMSD/Å", "op"]);
    for &(k, t, r, op) in &rows {
        table.row(
            &mut out,
            &[Cell::Int(k), Cell::Real(t), Cell::Real(r), Cell::Text(op)],
        );
    }
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 4);
    check_line(lines[0], None);
    assert_eq!(chars(lines[0], spans()[2].0, spans()[2].1), "  RMSD/Å");
    for (line, row) in lines[1..].iter().zip(rows) {
        check_line(line, Some(row));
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
    let r = testkit::quaternion_matrix([x, y, z, w]);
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
    let want = [
        2.0 * half.to_degrees(),
        x / half.sin(),
        y / half.sin(),
        z / half.sin(),
    ];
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

#[test]
fn rmsd_tables_put_numbers_under_their_headers_with_their_decimals() {
    for timed in [false, true] {
        let rows: Vec<RmsdRow> = (0..3_i32)
            .map(|k| RmsdRow {
                number: i64::from(k) * 1000,
                time: timed.then_some(f64::from(k) * 12.5),
                rmsd: 0.5 + f64::from(k) / 3.0,
            })
            .collect();
        let mut out = String::new();
        rmsd_table(&mut out, "frame", &rows);
        let lines: Vec<&str> = out.lines().collect();
        assert_eq!(lines.len(), 1 + rows.len());
        let head: Vec<&str> = lines[0].split_whitespace().collect();
        let want = if timed {
            vec!["frame", "time/ps", "RMSD/Å"]
        } else {
            vec!["frame", "RMSD/Å"]
        };
        assert_eq!(head, want);
        // The frame number's last digit under the header's last letter.
        let end = lines[0].find("frame").unwrap() + 5;
        for (line, r) in lines[1..].iter().zip(&rows) {
            assert_eq!(chars(line, end - 1, end), (r.number % 10).to_string());
            assert_eq!(chars(line, end, end + 1), " ");
            let v: Vec<&str> = line.split_whitespace().collect();
            assert_eq!(v[0].parse::<i64>().unwrap(), r.number);
            let rmsd = v.last().unwrap();
            assert!((rmsd.parse::<f64>().unwrap() - r.rmsd).abs() <= 5e-5);
            assert_eq!(rmsd.split('.').nth(1).map(str::len), Some(4));
            if let Some(t) = r.time {
                assert!((v[1].parse::<f64>().unwrap() - t).abs() <= 5e-4);
                assert_eq!(v[1].split('.').nth(1).map(str::len), Some(3));
                // The time right-aligned under `time/ps`.
                let t_end = lines[0].find("time/ps").unwrap() + 7;
                assert_eq!(line.find(v[1]).unwrap() + v[1].len(), t_end);
            }
        }
    }
}
