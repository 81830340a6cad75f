//! Degenerate and suspicious fits say so: fewer than 3 paired atoms, or
//! (near-)collinear ones, are refused with the reason (status 2) unless
//! `--allow-degenerate`; `--trim` that would keep fewer than 3 is an
//! error; paired atoms whose residue names differ draw a warning.

mod common;

use common::{fresh_dir, pdb_atom, rot_in};
use std::path::Path;

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A PDB of Cα atoms at `points` (residues 1.., chain A).
fn ca_file(points: &[[f64; 3]], resname: &str) -> String {
    let mut t = String::new();
    for (i, p) in points.iter().enumerate() {
        t += &pdb_atom("ATOM", i + 1, "CA", resname, "A", i as i64 + 1, *p, "C");
    }
    t + "END\n"
}

fn superpose(d: &Path, a: &str, b: &str, extra: &[&str]) -> (i32, String, String) {
    let (pa, pb) = (d.join("a.pdb"), d.join("b.pdb"));
    std::fs::write(&pa, a).unwrap();
    std::fs::write(&pb, b).unwrap();
    let mut args = vec!["superpose", s(&pa), s(&pb)];
    args.extend(extra);
    let (code, out, err) = rot_in(d, &args, b"");
    (code, String::from_utf8(out).unwrap(), err)
}

#[test]
fn fewer_than_three_pairs_are_refused_unless_allowed() {
    let d = fresh_dir("fits-few");
    for n in [1, 2] {
        let pts: Vec<[f64; 3]> = (0..n).map(|i| [f64::from(i) * 3.8, 1.0, 2.0]).collect();
        let moved: Vec<[f64; 3]> = pts.iter().map(|p| [p[1], -p[0], p[2]]).collect();
        let out = d.join("o.pdb");
        let (code, stdout, err) = superpose(
            &d,
            &ca_file(&moved, "ALA"),
            &ca_file(&pts, "ALA"),
            &["-o", s(&out)],
        );
        assert_eq!(code, 2, "{n} pairs: {err}");
        assert!(err.contains(&format!("{n} paired")), "{err}");
        assert!(stdout.is_empty());
        assert!(!out.exists(), "{n} pairs: an output was written");
        let (code, _, err) = superpose(
            &d,
            &ca_file(&moved, "ALA"),
            &ca_file(&pts, "ALA"),
            &["--allow-degenerate"],
        );
        assert_eq!(code, 0, "{n} pairs with --allow-degenerate: {err}");
    }
}

#[test]
fn collinear_pairs_are_refused_with_the_reason() {
    let d = fresh_dir("fits-line");
    // Ten atoms on one line (and ones 1e-5 Å off it): rotation about the
    // line is undetermined.
    for wobble in [0.0, 1e-5] {
        let pts: Vec<[f64; 3]> = (0..10)
            .map(|i| {
                let t = f64::from(i);
                [1.0 + 2.0 * t, 2.0 + t + wobble * (t * 7.0).sin(), 3.0 - t]
            })
            .collect();
        let moved: Vec<[f64; 3]> = pts.iter().map(|p| [p[1], -p[0], p[2] + 4.0]).collect();
        let (code, _, err) = superpose(&d, &ca_file(&moved, "GLY"), &ca_file(&pts, "GLY"), &[]);
        assert_eq!(code, 2, "wobble {wobble}: {err}");
        assert!(err.contains("collinear"), "{err}");
    }
    // A set spread in three dimensions fits.
    let pts: Vec<[f64; 3]> = (0..10)
        .map(|i| {
            let t = f64::from(i);
            [3.0 * t.cos(), 3.0 * t.sin(), 1.5 * t]
        })
        .collect();
    let (code, _, err) = superpose(&d, &ca_file(&pts, "GLY"), &ca_file(&pts, "GLY"), &[]);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn trimming_to_fewer_than_three_is_an_error() {
    let d = fresh_dir("fits-trim");
    // Twelve Cα pairs, every moving atom displaced differently.
    let fixed: Vec<[f64; 3]> = (0..12)
        .map(|i| {
            let t = f64::from(i);
            [4.0 * t.cos(), 4.0 * t.sin(), 1.5 * t]
        })
        .collect();
    let moving: Vec<[f64; 3]> = fixed
        .iter()
        .enumerate()
        .map(|(i, p)| {
            #[allow(clippy::cast_precision_loss)]
            let k = i as f64;
            [
                p[0] + (k * 1.3).sin(),
                p[1] + 0.8 * (k * 0.7).cos(),
                p[2] + 0.6 * (k * 2.1).sin(),
            ]
        })
        .collect();
    // The cutoffs at which rotcore's trimming (the reference) keeps
    // fewer than 3 pairs, and one at which it keeps more; a cutoff that
    // keeps none is refused by rotcore itself (it was once answered with
    // the untrimmed fit, "12 kept of 12", exit 0).
    let kept = |cutoff: f64| {
        let mut mask = vec![true; 12];
        let trim = rotcore::Trim { cutoff, cycles: 5 };
        match rotcore::superpose_trimmed(&moving, &fixed, None, trim, &mut mask) {
            Ok(fit) => fit.count,
            Err(rotcore::SuperposeError::TrimmedAway { kept, .. }) => kept,
            Err(e) => panic!("--trim {cutoff}: {e}"),
        }
    };
    let cuts = [0.9, 0.7, 0.5, 0.4, 0.3, 0.2, 0.1, 0.05, 0.01];
    let few = cuts
        .into_iter()
        .find(|c| (1..3).contains(&kept(*c)))
        .expect("a cutoff that keeps 1 or 2");
    let none = cuts
        .into_iter()
        .find(|c| kept(*c) == 0)
        .expect("a cutoff that keeps none");
    let (a, b) = (ca_file(&moving, "ALA"), ca_file(&fixed, "ALA"));
    for cut in [few, none] {
        for degenerate in [&[][..], &["--allow-degenerate"]] {
            let c = cut.to_string();
            let mut args = vec!["--trim", &c, "--cycles", "5"];
            args.extend_from_slice(degenerate);
            let (code, out, err) = superpose(&d, &a, &b, &args);
            let k = kept(cut);
            if k > 0 && !degenerate.is_empty() {
                assert_eq!(code, 0, "--trim {c} keeps {k}, degenerate allowed: {err}");
                continue;
            }
            assert_eq!(code, 2, "--trim {c} keeps {k}: {out} {err}");
            assert!(
                err.contains(&format!("--trim {c} keeps {k} of 12")),
                "{err}"
            );
        }
    }
    assert!(kept(3.0) >= 3);
    let (code, _, err) = superpose(&d, &a, &b, &["--trim", "3", "--cycles", "5"]);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn pairs_with_different_residue_names_are_reported() {
    let d = fresh_dir("fits-resname");
    let pts: Vec<[f64; 3]> = (0..8)
        .map(|i| {
            let t = f64::from(i);
            [3.0 * t.cos(), 3.0 * t.sin(), 1.5 * t]
        })
        .collect();
    let a = ca_file(&pts, "VAL");
    let b = ca_file(&pts, "ILE");
    let (code, stdout, err) = superpose(&d, &a, &b, &[]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("RMSD"), "{stdout}");
    assert!(
        err.contains("8 paired atoms have different residue names"),
        "{err}"
    );
    assert!(err.contains("VAL") && err.contains("ILE"), "{err}");
    // The same names: no warning.
    let (code, _, err) = superpose(&d, &a, &a, &[]);
    assert_eq!(code, 0, "{err}");
    assert!(!err.contains("residue names"), "{err}");
}

#[test]
fn an_ensemble_whose_fit_set_is_degenerate_is_refused_unless_allowed() {
    let d = fresh_dir("fits-ensemble");
    // Two models of two Cα atoms: the rotation about their line is arbitrary.
    let pts = [[0.0, 1.0, 2.0], [3.8, 1.0, 2.0]];
    let model = |k: usize, p: &[[f64; 3]]| {
        format!(
            "MODEL     {k:4}\n{}ENDMDL\n",
            ca_file(p, "ALA").trim_end_matches("END\n")
        )
    };
    let moved: Vec<[f64; 3]> = pts.iter().map(|p| [p[1], -p[0], p[2]]).collect();
    let nmr = d.join("nmr.pdb");
    std::fs::write(&nmr, model(1, &pts) + &model(2, &moved) + "END\n").unwrap();
    let out = d.join("aligned.pdb");
    let (code, _, err) = rot_in(
        &d,
        &["superpose", "--ensemble", s(&nmr), "-o", s(&out)],
        b"",
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("2 paired"), "{err}");
    assert!(!out.exists(), "an output was written");
    let (code, _, err) = rot_in(
        &d,
        &["superpose", "--ensemble", s(&nmr), "--allow-degenerate"],
        b"",
    );
    assert_eq!(code, 0, "{err}");
}
