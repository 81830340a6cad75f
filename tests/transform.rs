//! `rot transform` end to end on small PDB, mmCIF and XYZ files written
//! here: coordinates match rotcore, every other line is unchanged, tensors
//! rotate, fractional coordinates are kept, failures leave nothing behind.

use rotcore::{Matrix3, Quaternion, RigidTransform, Vec3};
use std::path::Path;

mod common;
use common::tmpdir;

fn rot(args: &[&str]) -> (i32, String) {
    let (code, _, err) = common::rot_vulkan(args);
    (code, err)
}

/// The arguments of `rot transform IN -o OUT EXTRA… ARGS…`.
fn job(input: &Path, output: &Path, extra: &[&str]) -> Vec<String> {
    let mut v = vec![
        "transform".to_owned(),
        input.display().to_string(),
        "-o".to_owned(),
        output.display().to_string(),
    ];
    v.extend(extra.iter().chain(&ARGS).map(|s| (*s).to_owned()));
    v
}

fn strs(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

const PDB: &str = "\
HEADER    TEST STRUCTURE                          14-DEC-26   XXXX              
REMARK   1 THIS LINE STAYS EXACTLY AS IT IS   
CRYST1   50.000   60.000   70.000  90.00  90.00  90.00 P 1           1          
ORIGX1      1.000000  0.000000  0.000000        0.00000                         
ORIGX2      0.000000  1.000000  0.000000        0.00000                         
ORIGX3      0.000000  0.000000  1.000000        0.00000                         
SCALE1      0.020000  0.000000  0.000000        0.00000                         
SCALE2      0.000000  0.016667  0.000000        0.00000                         
SCALE3      0.000000  0.000000  0.014286        0.00000                         
SEQRES   1 A    2  ALA GLY                                                      
MODEL        1                                                                  
ATOM      1  N   ALA A   1      11.104   6.134  -6.504  1.00  0.00           N  
ANISOU    1  N   ALA A   1     2406   1892   1614    198    519   -328       N  
ATOM      2  CA AALA A   1      11.639   6.071  -5.147  0.50  0.00           C  
ATOM      3  CA BALA A   1      11.700   6.000  -5.100  0.50  0.00           C  
ATOM      4  N   GLY A   1A     12.000  -7.500   3.250  1.00  0.00           N  
TER       5      GLY A   1A                                                     
HETATM    6  O   HOH A 101      -1.234  22.222 -13.131  1.00 20.00           O  
ANISOU    6  O   HOH A 101     1000   2000   3000      0      0      0       O  
ENDMDL                                                                          
MODEL        2                                                                  
ATOM      1  N   ALA A   1      10.000   6.000  -6.000  1.00  0.00           N  
ENDMDL                                                                          
CONECT    1    2                                                                
END                                                                             
";

fn transform() -> RigidTransform<f64> {
    // --rotation axis-angle:0.6,0,0.8,40 --degrees --about 1,2,3 --translate 5,-6,7
    let axis = Vec3::new(0.6, 0.0, 0.8);
    let q = Quaternion::from_axis_angle_unchecked(axis, 40f64.to_radians());
    let about = RigidTransform::rotation_about_point(q, Vec3::new(1.0, 2.0, 3.0));
    RigidTransform::new(
        about.rotation,
        about.translation + Vec3::new(5.0, -6.0, 7.0),
    )
}

const ARGS: [&str; 8] = [
    "--rotation",
    "axis-angle:0.6,0,0.8,40",
    "--degrees",
    "--about",
    "1,2,3",
    "--translate",
    "5,-6,7",
    "--device=cpu",
];

fn coords(line: &str) -> [f64; 3] {
    [30, 38, 46].map(|a| line[a..a + 8].trim().parse().unwrap())
}

fn frame(text: &str, rec: &str) -> (Matrix3<f64>, Vec3<f64>) {
    let rows: Vec<&str> = (1..=3)
        .map(|i| {
            text.lines()
                .find(|l| l.starts_with(&format!("{rec}{i}")))
                .unwrap()
        })
        .collect();
    let m = Matrix3::from_rows(core::array::from_fn(|i| {
        core::array::from_fn(|j| rows[i][10 + 10 * j..20 + 10 * j].trim().parse().unwrap())
    }));
    let u = Vec3::new(
        rows[0][45..55].trim().parse().unwrap(),
        rows[1][45..55].trim().parse().unwrap(),
        rows[2][45..55].trim().parse().unwrap(),
    );
    (m, u)
}

fn check_pdb(input: &str, output: &str, t: &RigidTransform<f64>) {
    let r = t.rotation.to_matrix();
    let (s_in, u_in) = frame(input, "SCALE");
    let (s_out, u_out) = frame(output, "SCALE");
    assert_eq!(input.lines().count(), output.lines().count());
    for (a, b) in input.lines().zip(output.lines()) {
        assert_eq!(a.len(), b.len(), "line width changed:\n{a}\n{b}");
        let rec = &a[..6];
        if rec == "ATOM  " || rec == "HETATM" {
            // Everything but columns 31-54 is unchanged.
            assert_eq!(a[..30], b[..30]);
            assert_eq!(a[54..], b[54..]);
            let (p, q) = (coords(a), coords(b));
            let want = t.transform_point(Vec3::from_array(p));
            for i in 0..3 {
                assert!((q[i] - want[i]).abs() <= 0.0005 + 1e-9, "{a}\n{b}");
            }
            // Fractional coordinates kept (to the precision of the fields).
            let f_in = s_in.mul_vec(Vec3::from_array(p)) + u_in;
            let f_out = s_out.mul_vec(Vec3::from_array(q)) + u_out;
            assert!((f_in - f_out).max_abs() < 2e-4, "{f_in:?} vs {f_out:?}");
        } else if rec == "ANISOU" {
            assert_eq!(a[..28], b[..28]);
            assert_eq!(a[70..], b[70..]);
            let read = |l: &str| -> [f64; 6] {
                core::array::from_fn(|k| {
                    l[28 + 7 * k..35 + 7 * k].trim().parse::<f64>().unwrap() * 1e-4
                })
            };
            let (u, u2) = (read(a), read(b));
            let m =
                Matrix3::from_rows([[u[0], u[3], u[4]], [u[3], u[1], u[5]], [u[4], u[5], u[2]]]);
            let w = r.mul_mat(&m).mul_mat(&r.transpose());
            let want = [
                w.m[0][0], w.m[1][1], w.m[2][2], w.m[0][1], w.m[0][2], w.m[1][2],
            ];
            for k in 0..6 {
                assert!(
                    (u2[k] - want[k]).abs() <= 0.5e-4 + 1e-9,
                    "U{k}: {} vs {}",
                    u2[k],
                    want[k]
                );
            }
            // The trace (isotropic part) is invariant.
            assert!(((u2[0] + u2[1] + u2[2]) - (u[0] + u[1] + u[2])).abs() < 2e-4);
        } else if rec.starts_with("SCALE") || rec.starts_with("ORIGX") {
            assert_eq!(a[..10], b[..10]);
            assert_eq!(a[55..], b[55..]);
        } else {
            assert_eq!(a, b, "non-coordinate line changed");
        }
    }
}

#[test]
fn pdb_coordinates_tensors_and_crystal_frame() {
    let d = tmpdir("pdb");
    let (inp, out) = (d.join("in.pdb"), d.join("out.pdb"));
    std::fs::write(&inp, PDB).unwrap();
    let args = job(&inp, &out, &[]);
    let (code, err) = rot(&strs(&args));
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("6 atoms transformed on cpu"), "{err}");
    let output = std::fs::read_to_string(&out).unwrap();
    check_pdb(PDB, &output, &transform());
    // The inverse brings the coordinates back (to the 3-decimal rounding).
    let back = d.join("back.pdb");
    let args = job(&out, &back, &["--inverse"]);
    assert_eq!(rot(&strs(&args)).0, 0);
    let back = std::fs::read_to_string(&back).unwrap();
    for (a, b) in PDB.lines().zip(back.lines()) {
        if a.starts_with("ATOM") || a.starts_with("HETATM") {
            let (p, q) = (coords(a), coords(b));
            assert!((0..3).all(|i| (p[i] - q[i]).abs() <= 0.0015), "{a}\n{b}");
        }
    }
}

#[test]
fn gzip_in_and_out() {
    use std::io::{Read, Write};
    let d = tmpdir("gz");
    let (inp, out) = (d.join("in.pdb.gz"), d.join("out.pdb.gz"));
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    gz.write_all(PDB.as_bytes()).unwrap();
    std::fs::write(&inp, gz.finish().unwrap()).unwrap();
    let args = job(&inp, &out, &[]);
    let (code, err) = rot(&strs(&args));
    assert_eq!(code, 0, "{err}");
    let mut text = String::new();
    flate2::read::GzDecoder::new(std::fs::File::open(&out).unwrap())
        .read_to_string(&mut text)
        .unwrap();
    check_pdb(PDB, &text, &transform());
}

#[test]
fn refuses_to_overwrite_input_and_leaves_nothing_after_a_failure() {
    let d = tmpdir("refuse");
    let inp = d.join("in.pdb");
    std::fs::write(&inp, PDB).unwrap();
    let args = job(&inp, &inp, &[]);
    let (code, err) = rot(&strs(&args));
    assert_eq!(code, 2);
    assert!(err.contains("refusing to overwrite"), "{err}");
    assert_eq!(std::fs::read_to_string(&inp).unwrap(), PDB);
    // A broken coordinate: an error naming the line, and no output file.
    let bad = PDB.replace("  11.639", "  11.6x9");
    let (binp, bout) = (d.join("bad.pdb"), d.join("bad-out.pdb"));
    std::fs::write(&binp, bad).unwrap();
    let args = job(&binp, &bout, &[]);
    let (code, err) = rot(&strs(&args));
    assert_eq!(code, 2);
    assert!(err.contains("line 14"), "{err}");
    assert!(!bout.exists());
    // A coordinate that no longer fits %8.3f: error, and an existing output
    // file is left as it was.
    std::fs::write(&bout, "previous\n").unwrap();
    let args = vec![
        "transform",
        inp.to_str().unwrap(),
        "-o",
        bout.to_str().unwrap(),
        "--rotation",
        "quat:0,0,0,1",
        "--translate",
        "99999,0,0",
        "--device=cpu",
    ];
    let (code, err) = rot(&args);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("does not fit"), "{err}");
    assert_eq!(std::fs::read_to_string(&bout).unwrap(), "previous\n");
    let leftovers: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .filter_map(Result::ok)
        .filter(|e| e.file_name().to_string_lossy().contains("rot-tmp"))
        .collect();
    assert!(leftovers.is_empty());
}

const CIF: &str = "data_TEST
#
_cell.length_a 50.000
_atom_sites.entry_id TEST
_atom_sites.fract_transf_matrix[1][1] 0.020000
_atom_sites.fract_transf_matrix[1][2] 0.000000
_atom_sites.fract_transf_matrix[1][3] 0.000000
_atom_sites.fract_transf_matrix[2][1] 0.000000
_atom_sites.fract_transf_matrix[2][2] 0.016667
_atom_sites.fract_transf_matrix[2][3] 0.000000
_atom_sites.fract_transf_matrix[3][1] 0.000000
_atom_sites.fract_transf_matrix[3][2] 0.000000
_atom_sites.fract_transf_matrix[3][3] 0.014286
_atom_sites.fract_transf_vector[1] 0.00000
_atom_sites.fract_transf_vector[2] 0.00000
_atom_sites.fract_transf_vector[3] 0.00000
#
loop_
_atom_site.group_PDB
_atom_site.id
_atom_site.label_atom_id
_atom_site.label_alt_id
_atom_site.label_comp_id
_atom_site.Cartn_x
_atom_site.Cartn_y
_atom_site.Cartn_z
_atom_site.pdbx_PDB_ins_code
_atom_site.pdbx_PDB_model_num
ATOM   1 N   . ALA 11.104  6.134   -6.504  ? 1
ATOM   2 CA  A ALA 11.639  6.071   -5.147  ? 1
ATOM   3 CA  B ALA 11.700  6.000   -5.100  ? 1
ATOM   4 \"O5'\" . GLY 12.000  -7.500  3.250   A 1
HETATM 5 O   . HOH -1.234  22.222  -13.131 ? 2
#
loop_
_atom_site_anisotrop.id
_atom_site_anisotrop.U[1][1]
_atom_site_anisotrop.U[2][2]
_atom_site_anisotrop.U[3][3]
_atom_site_anisotrop.U[1][2]
_atom_site_anisotrop.U[1][3]
_atom_site_anisotrop.U[2][3]
1 0.2406 0.1892 0.1614 0.0198 0.0519 -0.0328
#
_struct.title 'a title; with ; semicolons'
;
a text field with numbers 1.000 2.000 3.000
;
";

#[test]
fn mmcif_coordinates_tensors_and_fractional_frame() {
    let d = tmpdir("cif");
    let (inp, out) = (d.join("in.cif"), d.join("out.cif"));
    std::fs::write(&inp, CIF).unwrap();
    let args = job(&inp, &out, &[]);
    let (code, err) = rot(&strs(&args));
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("5 atoms"), "{err}");
    let output = std::fs::read_to_string(&out).unwrap();
    let t = transform();
    let r = t.rotation.to_matrix();
    assert_eq!(CIF.lines().count(), output.lines().count());
    let num = |l: &str, k: usize| -> f64 { l.split_whitespace().nth(k).unwrap().parse().unwrap() };
    let read_frame = |text: &str| {
        let get = |tag: &str| -> f64 {
            text.lines()
                .find(|l| l.starts_with(tag))
                .unwrap()
                .split_whitespace()
                .nth(1)
                .unwrap()
                .parse()
                .unwrap()
        };
        let s = Matrix3::from_rows(core::array::from_fn(|i| {
            core::array::from_fn(|j| {
                get(&format!(
                    "_atom_sites.fract_transf_matrix[{}][{}]",
                    i + 1,
                    j + 1
                ))
            })
        }));
        let u = Vec3::new(
            get("_atom_sites.fract_transf_vector[1]"),
            get("_atom_sites.fract_transf_vector[2]"),
            get("_atom_sites.fract_transf_vector[3]"),
        );
        (s, u)
    };
    let (s_in, u_in) = read_frame(CIF);
    let (s_out, u_out) = read_frame(&output);
    for (a, b) in CIF.lines().zip(output.lines()) {
        if a.starts_with("ATOM") || a.starts_with("HETATM") {
            let p = Vec3::new(num(a, 5), num(a, 6), num(a, 7));
            let q = Vec3::new(num(b, 5), num(b, 6), num(b, 7));
            assert!(
                (q - t.transform_point(p)).max_abs() <= 0.0005 + 1e-9,
                "{a}\n{b}"
            );
            // Other columns unchanged, columns stay aligned where the new value fits.
            for k in [0, 1, 2, 3, 4, 8, 9] {
                assert_eq!(a.split_whitespace().nth(k), b.split_whitespace().nth(k));
            }
            let f_in = s_in.mul_vec(p) + u_in;
            let f_out = s_out.mul_vec(q) + u_out;
            assert!((f_in - f_out).max_abs() < 2e-5, "{f_in:?} vs {f_out:?}");
        } else if a.starts_with("1 0.2406") {
            let u: [f64; 6] = core::array::from_fn(|k| num(a, k + 1));
            let u2: [f64; 6] = core::array::from_fn(|k| num(b, k + 1));
            let m =
                Matrix3::from_rows([[u[0], u[3], u[4]], [u[3], u[1], u[5]], [u[4], u[5], u[2]]]);
            let w = r.mul_mat(&m).mul_mat(&r.transpose());
            let want = [
                w.m[0][0], w.m[1][1], w.m[2][2], w.m[0][1], w.m[0][2], w.m[1][2],
            ];
            assert!(
                (0..6).all(|k| (u2[k] - want[k]).abs() <= 0.5e-4 + 1e-12),
                "{b}"
            );
        } else if a.starts_with("_atom_sites.fract_transf") {
            assert_eq!(a.split_whitespace().next(), b.split_whitespace().next());
        } else {
            assert_eq!(a, b, "non-coordinate line changed");
        }
    }
}

#[test]
fn xyz_frames() {
    let d = tmpdir("xyz");
    let xyz = "3\nwater\nO 0.000 0.000 0.117\nH 0.000 0.757 -0.467\nH 0.000 -0.757 -0.467\n2\nsecond frame\nC 1.0000 2.0000 3.0000\nC -1.0000 -2.0000 -3.0000\n";
    let (inp, out) = (d.join("w.xyz"), d.join("o.xyz"));
    std::fs::write(&inp, xyz).unwrap();
    let args = job(&inp, &out, &[]);
    let (code, err) = rot(&strs(&args));
    assert_eq!(code, 0, "{err}");
    let output = std::fs::read_to_string(&out).unwrap();
    let t = transform();
    for (a, b) in xyz.lines().zip(output.lines()) {
        let fa: Vec<&str> = a.split_whitespace().collect();
        let fb: Vec<&str> = b.split_whitespace().collect();
        if fa.len() == 4 {
            assert_eq!(fa[0], fb[0]);
            let p = Vec3::new(
                fa[1].parse().unwrap(),
                fa[2].parse().unwrap(),
                fa[3].parse().unwrap(),
            );
            let q = Vec3::new(
                fb[1].parse().unwrap(),
                fb[2].parse().unwrap(),
                fb[3].parse().unwrap(),
            );
            assert!((q - t.transform_point(p)).max_abs() <= 0.0005 + 1e-9);
            // Same number of decimals as the input.
            assert_eq!(
                fa[1].split('.').nth(1).unwrap().len(),
                fb[1].split('.').nth(1).unwrap().len()
            );
        } else {
            assert_eq!(a, b);
        }
    }
}

#[test]
fn format_from_name_or_flag() {
    let d = tmpdir("fmt");
    let inp = d.join("structure.dat");
    std::fs::write(&inp, PDB).unwrap();
    let out = d.join("o.dat");
    let base = [
        "transform",
        inp.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--rotation",
        "quat:0,0,0,1",
        "--device=cpu",
    ];
    let (code, err) = rot(&base);
    assert_eq!(code, 2);
    assert!(err.contains("--format"), "{err}");
    let mut args = base.to_vec();
    args.extend(["--format", "pdb"]);
    assert_eq!(rot(&args).0, 0);
    assert_eq!(
        std::fs::read_to_string(&out).unwrap(),
        PDB,
        "identity keeps every byte"
    );
}
