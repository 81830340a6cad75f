//! Rotate a PDB file from Rust: every ATOM/HETATM coordinate is turned
//! about the centroid, every other byte of the file is kept.
//!
//! ```sh
//! cargo run --example rotate_structure                       # the bundled dipeptide
//! cargo run --example rotate_structure -- in.pdb out.pdb 0,0,1 90
//! ```
//!
//! Arguments: input, output, axis `x,y,z` and angle in degrees (right-hand
//! rule, active: the molecule turns, the axes stay). The `rot transform`
//! command does the same for PDB, mmCIF and XYZ files, gzip included.

use rotcore::{AxisAngle, RigidTransform, Vec3};
use std::error::Error;

/// PDB columns 31–38, 39–46, 47–54 (1-based) hold x, y, z as `%8.3f`.
const XYZ: [std::ops::Range<usize>; 3] = [30..38, 38..46, 46..54];

fn is_atom(line: &str) -> bool {
    (line.starts_with("ATOM  ") || line.starts_with("HETATM")) && line.len() >= 54
}

fn read_xyz(line: &str) -> Result<Vec3<f64>, Box<dyn Error>> {
    let mut v = [0.0; 3];
    for (c, cols) in v.iter_mut().zip(XYZ) {
        *c = line
            .get(cols.clone())
            .ok_or("short ATOM record")?
            .trim()
            .parse()
            .map_err(|e| {
                format!(
                    "bad coordinate in columns {}-{}: {e}",
                    cols.start + 1,
                    cols.end
                )
            })?;
    }
    Ok(Vec3::from_array(v))
}

fn main() -> Result<(), Box<dyn Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let input = args.first().cloned().unwrap_or_else(|| {
        concat!(env!("CARGO_MANIFEST_DIR"), "/examples/data/gly-ala.pdb").into()
    });
    let output = args.get(1).cloned().unwrap_or_else(|| {
        std::env::temp_dir()
            .join("gly-ala-rotated.pdb")
            .display()
            .to_string()
    });
    let axis: Vec<f64> = args
        .get(2)
        .map_or("0,0,1", String::as_str)
        .split(',')
        .map(str::parse)
        .collect::<Result<_, _>>()?;
    let [x, y, z] = axis[..] else {
        return Err("the axis is three numbers x,y,z".into());
    };
    let degrees: f64 = args.get(3).map_or(Ok(90.0), |a| a.parse())?;

    let text = std::fs::read_to_string(&input)?;
    let atoms: Vec<Vec3<f64>> = text
        .lines()
        .filter(|l| is_atom(l))
        .map(read_xyz)
        .collect::<Result<_, _>>()?;
    if atoms.is_empty() {
        return Err(format!("{input}: no ATOM/HETATM records").into());
    }
    let centroid = atoms.iter().fold(Vec3::ZERO, |s, p| s + *p) / atoms.len() as f64;

    // The rotation: checked (a zero axis is an error), normalised axis.
    let rotation = AxisAngle::try_from_degrees(Vec3::new(x, y, z), degrees)?.to_quaternion();
    // p ↦ R (p − c) + c: turn about the centroid, which stays put.
    let t = RigidTransform::rotation_about_point(rotation, centroid);

    // Rewrite only the coordinate columns; keep line endings and all else.
    let mut out = String::with_capacity(text.len());
    for line in text.split_inclusive('\n') {
        if is_atom(line) {
            let p = t.transform_point(read_xyz(line)?);
            let mut edited = line.to_string();
            for (c, cols) in p.to_array().iter().zip(XYZ) {
                let field = format!("{c:8.3}");
                if field.len() != 8 {
                    return Err(format!("coordinate {c} does not fit the PDB field").into());
                }
                edited.replace_range(cols, &field);
            }
            out.push_str(&edited);
        } else {
            out.push_str(line);
        }
    }
    std::fs::write(&output, &out)?;

    // Checks a reader can trust: distances and the centroid are kept.
    let moved: Vec<Vec3<f64>> = out
        .lines()
        .filter(|l| is_atom(l))
        .map(read_xyz)
        .collect::<Result<_, _>>()?;
    let worst = atoms
        .iter()
        .zip(&moved)
        .map(|(a, b)| ((*a - centroid).norm() - (*b - centroid).norm()).abs())
        .fold(0.0, f64::max);
    println!("{input} -> {output}");
    println!(
        "{} atoms turned {degrees}° about ({x}, {y}, {z}) through the centroid {centroid:.3}",
        atoms.len()
    );
    println!("largest change of a distance to the centroid: {worst:.4} Å (PDB keeps 3 decimals)");
    Ok(())
}
