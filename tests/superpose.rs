//! The batch superposition paths (rotgpu's trajectory fit and RMSD matrix)
//! against pairwise rotcore fits, and `rot superpose` / `rot rmsd-matrix`
//! end to end against the independent f64 reference `testkit::kabsch`
//! (nalgebra's SVD). rotcore's own fits are tested in rotcore.

mod common;

use rotcore::{
    rmsd_with, superpose, superposed_rmsd, Quaternion, RigidTransform, SuperposeError, Vec3,
};

use common::SplitMix64 as Rng;

// ---- Batch paths (rotgpu's CPU fits) against pairwise rotcore fits ----

/// F frames of N atoms: one structure, each frame turned, shifted and jiggled.
fn trajectory(rng: &mut Rng, frames: usize, atoms: usize, noise: f64) -> Vec<[f32; 3]> {
    let base: Vec<[f64; 3]> = (0..atoms).map(|_| rng.point(20.0)).collect();
    let mut out = Vec::with_capacity(frames * atoms);
    for _ in 0..frames {
        let q = Quaternion::try_from_array(rng.unit_quaternion()).unwrap();
        let t = Vec3::from_array(rng.point(40.0));
        let amp = noise * (0.2 + rng.unit().abs());
        for p in &base {
            let e = rng.point(amp);
            let y = q.rotate(Vec3::from_array(*p)) + t;
            #[allow(clippy::cast_possible_truncation)]
            out.push([
                (y.x + e[0]) as f32,
                (y.y + e[1]) as f32,
                (y.z + e[2]) as f32,
            ]);
        }
    }
    out
}

#[test]
fn trajectory_fits_match_pairwise_fits() {
    use rotgpu::{FitOptions, Rotator};
    let mut rng = Rng(20);
    let (f, n) = (12, 1337);
    let frames = trajectory(&mut rng, f, n, 1.0);
    let reference = frames[3 * n..4 * n].to_vec();
    let w: Vec<f32> = (0..n)
        .map(|i| {
            if i % 5 == 0 {
                0.0
            } else {
                1.0 + (i % 3) as f32
            }
        })
        .collect();
    let mut worst: f64 = 0.0;
    for weights in [None, Some(&w[..])] {
        let fits = Rotator::cpu()
            .fit_trajectory_with(
                &frames,
                n,
                &reference,
                &FitOptions::new().with_weights(weights),
            )
            .unwrap();
        let mut moved = frames.clone();
        let aligned = Rotator::cpu()
            .align_trajectory_with(
                &mut moved,
                n,
                &reference,
                &FitOptions::new().with_weights(weights),
            )
            .unwrap();
        assert_eq!(fits, aligned);
        for (k, fit) in fits.iter().enumerate() {
            let frame = &frames[k * n..(k + 1) * n];
            let pair = superpose(frame, &reference, weights).unwrap();
            let d = (fit.rmsd - f64::from(pair.rmsd)).abs();
            worst = worst.max(d);
            assert!(d < 1e-4, "frame {k}: {} vs {}", fit.rmsd, pair.rmsd);
            assert!(
                fit.transform
                    .rotation
                    .angle_to(&pair.transform.rotation.cast())
                    < 1e-4
            );
            // The moved frame sits on the reference with the fitted RMSD.
            let after = rmsd_with(
                &RigidTransform::IDENTITY,
                &moved[k * n..(k + 1) * n],
                &reference,
                weights,
            )
            .unwrap();
            assert!((f64::from(after) - fit.rmsd).abs() < 1e-4, "frame {k}");
        }
        assert!(
            fits[3].rmsd < 1e-5,
            "the reference onto itself: {}",
            fits[3].rmsd
        );
    }
    println!("largest |trajectory RMSD - pairwise f64 fit|: {worst:e} Å");
}

#[test]
fn rmsd_matrix_matches_pairwise_fits() {
    use rotgpu::{FitOptions, Rotator};
    let mut rng = Rng(21);
    let (f, n) = (9, 3341);
    let mut frames = trajectory(&mut rng, f, n, 2.0);
    // Frame 8 repeats frame 2 exactly: their RMSD is zero to rounding.
    let copy = frames[2 * n..3 * n].to_vec();
    frames[8 * n..].copy_from_slice(&copy);
    let w: Vec<f32> = (0..n).map(|i| 1.0 + (i % 7) as f32).collect();
    let mut worst: f64 = 0.0;
    for weights in [None, Some(&w[..])] {
        let m = Rotator::cpu()
            .rmsd_matrix_with(&frames, n, &FitOptions::new().with_weights(weights))
            .unwrap();
        assert_eq!(m.frames(), f);
        for i in 0..f {
            assert_eq!(m.get(i, i), 0.0);
            for j in 0..f {
                assert_eq!(m.get(i, j), m.get(j, i));
                if i < j {
                    let (a, b) = (&frames[i * n..(i + 1) * n], &frames[j * n..(j + 1) * n]);
                    let r = f64::from(superposed_rmsd(a, b, weights).unwrap());
                    let d = (m.get(i, j) - r).abs();
                    worst = worst.max(d);
                    assert!(d < 1e-4, "({i}, {j}): {} vs {r}", m.get(i, j));
                }
            }
        }
        assert!(m.get(2, 8) < 1e-5, "{}", m.get(2, 8));
    }
    println!("largest |matrix RMSD - pairwise f64 fit|: {worst:e} Å");
}

#[test]
fn batch_errors_name_the_problem() {
    use rotgpu::GpuError;
    use rotgpu::{FitOptions, Rotator};
    let frames = vec![[0.0f32; 3]; 10];
    assert!(matches!(
        Rotator::cpu().rmsd_matrix_with(&frames, 3, &FitOptions::new().with_weights(None)),
        Err(GpuError::LengthMismatch { got: 10, .. })
    ));
    assert!(matches!(
        Rotator::cpu().fit_trajectory_with(
            &frames,
            5,
            &frames[..4],
            &FitOptions::new().with_weights(None)
        ),
        Err(GpuError::LengthMismatch {
            what: "reference",
            expected: 5,
            got: 4
        })
    ));
    let mut bad = frames.clone();
    bad[7][1] = f32::NAN;
    assert!(matches!(
        Rotator::cpu().rmsd_matrix_with(&bad, 5, &FitOptions::new().with_weights(None)),
        Err(GpuError::NonFinite {
            frame: 1,
            atom: 2,
            ..
        })
    ));
    assert!(matches!(
        Rotator::cpu().rmsd_matrix_with(
            &frames,
            5,
            &FitOptions::new().with_weights(Some(&[0.0; 5]))
        ),
        Err(GpuError::Superpose(SuperposeError::ZeroWeight))
    ));
    assert!(matches!(
        Rotator::cpu().rmsd_matrix_with(&frames, 0, &FitOptions::new().with_weights(None)),
        Err(GpuError::Superpose(SuperposeError::Empty))
    ));
}

// ---- The `rot` commands end to end on multi-model, multi-chain files ----

mod cli {
    use super::common::tmpdir;
    use super::Rng;
    use rotcore::{Quaternion, Vec3};
    use std::path::Path;
    use testkit::{kabsch, ref_rmsd};

    fn rot(args: &[&str]) -> (i32, String, String) {
        super::common::rot(args, "")
    }

    const NAMES: [(&str, &str); 6] = [
        ("N", "N"),
        ("CA", "C"),
        ("C", "C"),
        ("O", "O"),
        ("CB", "C"),
        ("H", "H"),
    ];

    /// One atom: (chain, resnum, name, element, xyz).
    type Rec = (char, i32, &'static str, &'static str, [f64; 3]);

    /// A two-chain "protein": chain A 12 residues, chain B 8.
    fn protein(rng: &mut Rng) -> Vec<Rec> {
        let mut out = Vec::new();
        for (chain, len) in [('A', 12), ('B', 8)] {
            for r in 1..=len {
                for (name, el) in NAMES {
                    let base = [
                        f64::from(r) * 3.8,
                        if chain == 'A' { 0.0 } else { 10.0 },
                        0.0,
                    ];
                    let e = rng.point(1.5);
                    out.push((
                        chain,
                        r,
                        name,
                        el,
                        [base[0] + e[0], base[1] + e[1], base[2] + e[2]],
                    ));
                }
            }
        }
        out
    }

    /// `q x + t` plus noise for every atom.
    fn moved(
        atoms: &[Rec],
        rng: &mut Rng,
        q: &Quaternion<f64>,
        t: Vec3<f64>,
        noise: f64,
    ) -> Vec<Rec> {
        atoms
            .iter()
            .map(|&(c, r, n, e, p)| {
                let y = q.rotate(Vec3::from_array(p)) + t;
                let d = rng.point(noise);
                (c, r, n, e, [y.x + d[0], y.y + d[1], y.z + d[2]])
            })
            .collect()
    }

    fn pdb_line(serial: usize, rec: &Rec) -> String {
        let (c, r, n, e, p) = rec;
        let name = if n.len() < 4 {
            format!(" {n:<3}")
        } else {
            (*n).to_owned()
        };
        format!(
            "ATOM  {serial:>5} {name} ALA {c}{r:>4}    {:>8.3}{:>8.3}{:>8.3}  1.00 10.00          {e:>2}  \n",
            p[0], p[1], p[2]
        )
    }

    fn pdb(models: &[Vec<Rec>]) -> String {
        let mut s = String::from("HEADER    SUPERPOSE TEST\nREMARK   1 KEPT AS IT IS\n");
        for (k, m) in models.iter().enumerate() {
            if models.len() > 1 {
                s.push_str(&format!("MODEL     {:>4}\n", k + 1));
            }
            for (i, a) in m.iter().enumerate() {
                s.push_str(&pdb_line(i + 1, a));
            }
            s.push_str("TER\n");
            if models.len() > 1 {
                s.push_str("ENDMDL\n");
            }
        }
        s.push_str("END\n");
        s
    }

    fn cif(models: &[Vec<Rec>]) -> String {
        let mut s = String::from(
            "data_test\nloop_\n_atom_site.group_PDB\n_atom_site.id\n_atom_site.type_symbol\n\
             _atom_site.label_atom_id\n_atom_site.label_alt_id\n_atom_site.label_comp_id\n\
             _atom_site.label_asym_id\n_atom_site.label_seq_id\n_atom_site.pdbx_PDB_ins_code\n\
             _atom_site.Cartn_x\n_atom_site.Cartn_y\n_atom_site.Cartn_z\n\
             _atom_site.auth_seq_id\n_atom_site.auth_asym_id\n_atom_site.pdbx_PDB_model_num\n",
        );
        let mut id = 1;
        for (k, m) in models.iter().enumerate() {
            for (c, r, n, e, p) in m {
                s.push_str(&format!(
                    "ATOM {id} {e} {n} . ALA {c} {r} ? {:.3} {:.3} {:.3} {r} {c} {}\n",
                    p[0],
                    p[1],
                    p[2],
                    k + 1
                ));
                id += 1;
            }
        }
        s
    }

    /// The atoms named `name` (all when None), as f64 at the written precision.
    fn select(atoms: &[Rec], names: Option<&[&str]>) -> Vec<[f64; 3]> {
        atoms
            .iter()
            .filter(|a| names.is_none_or(|n| n.contains(&a.2)))
            .map(|a| a.4.map(|x| (x * 1000.0).round() / 1000.0))
            .collect()
    }

    fn json_number(s: &str, key: &str) -> f64 {
        let i = s
            .find(&format!("\"{key}\": "))
            .unwrap_or_else(|| panic!("{key} in {s}"));
        let rest = &s[i + key.len() + 4..];
        let end = rest.find([',', '}', ']']).unwrap();
        rest[..end].trim().parse().unwrap()
    }

    fn write(d: &Path, name: &str, text: &str) -> String {
        let p = d.join(name);
        std::fs::write(&p, text).unwrap();
        p.display().to_string()
    }

    #[test]
    fn pair_fit_matches_the_reference_and_writes_the_moved_file() {
        let d = tmpdir("pair");
        let mut rng = Rng(40);
        let a = protein(&mut rng);
        let q = Quaternion::try_from_array(rng.unit_quaternion()).unwrap();
        let b = moved(&a, &mut rng, &q, Vec3::new(5.0, -3.0, 12.0), 0.4);
        // MOVING has two models (the second one displaced); FIXED one.
        let a2 = moved(
            &a,
            &mut rng,
            &Quaternion::IDENTITY,
            Vec3::new(1.0, 0.0, 0.0),
            0.0,
        );
        let mp = write(&d, "moving.pdb", &pdb(&[a.clone(), a2]));
        let fp = write(&d, "fixed.cif", &cif(std::slice::from_ref(&b)));
        let (ma, fb) = (select(&a, Some(&["CA"])), select(&b, Some(&["CA"])));
        let (_, _, want) = kabsch(&ma, &fb, None);
        let out = d.join("moved.pdb").display().to_string();
        let (code, stdout, stderr) = rot(&["superpose", &mp, &fp, "--json", "-o", &out]);
        assert_eq!(code, 0, "{stderr}");
        let rmsd = json_number(&stdout, "rmsd");
        assert!((rmsd - want).abs() < 1e-9, "{rmsd} vs {want}");
        assert_eq!(json_number(&stdout, "atoms"), 20.0);
        assert_eq!(json_number(&stdout, "kept"), 20.0);
        assert!(stdout.contains("\"rotation\": {\"quat\": [") && stdout.contains("\"matrix\": [["));
        assert!(stdout.contains("\"translation\": ["));
        // The moved file: CA of model 1 lands on FIXED with that RMSD; every
        // line but the coordinates is kept.
        let text = std::fs::read_to_string(&out).unwrap();
        let orig = std::fs::read_to_string(&mp).unwrap();
        assert_eq!(text.lines().count(), orig.lines().count());
        let mut moved_ca = Vec::new();
        let mut in_model_1 = true;
        for (l, o) in text.lines().zip(orig.lines()) {
            if l.starts_with("ATOM") {
                assert_eq!(&l[..30], &o[..30]);
                assert_eq!(&l[54..], &o[54..]);
                if in_model_1 && &l[12..16] == " CA " {
                    let f = |a: usize| l[a..a + 8].trim().parse::<f64>().unwrap();
                    moved_ca.push([f(30), f(38), f(46)]);
                }
            } else {
                assert_eq!(l, o);
                if l.starts_with("ENDMDL") {
                    in_model_1 = false;
                }
            }
        }
        let s: f64 = moved_ca
            .iter()
            .zip(&fb)
            .map(|(x, y)| (0..3).map(|k| (x[k] - y[k]).powi(2)).sum::<f64>())
            .sum();
        assert!(((s / 20.0).sqrt() - want).abs() < 2e-3);

        // Text output names the RMSD, the atoms and the transform.
        let (code, stdout, _) = rot(&["superpose", &mp, &fp]);
        assert_eq!(code, 0);
        assert!(
            stdout.contains(&format!("RMSD {want:.4} Å over 20 atoms")),
            "{stdout}"
        );
        assert!(stdout.contains("quaternion (λ μ ν ρ)"));

        // Fit on CA, score on heavy atoms: the reference transform applied to heavy atoms.
        let (code, stdout, stderr) = rot(&[
            "superpose",
            &mp,
            &fp,
            "--fit-on",
            "ca",
            "--score-on",
            "heavy",
            "--json",
        ]);
        assert_eq!(code, 0, "{stderr}");
        let (r, t, _) = kabsch(&ma, &fb, None);
        let heavy = ["N", "CA", "C", "O", "CB"];
        let (ha, hb) = (select(&a, Some(&heavy)), select(&b, Some(&heavy)));
        let want_heavy = ref_rmsd(&r, &t, &ha, &hb, None);
        assert!((json_number(&stdout, "rmsd") - want_heavy).abs() < 1e-9);
        assert_eq!(json_number(&stdout, "atoms"), 100.0);

        // Mass weights over the backbone.
        let (code, stdout, _) = rot(&[
            "superpose",
            &mp,
            &fp,
            "--select",
            "backbone",
            "--weights",
            "mass",
            "--json",
        ]);
        assert_eq!(code, 0);
        let bb = ["N", "CA", "C", "O"];
        let mass = |n: &str| match n {
            "N" => 14.007,
            "O" => 15.999,
            _ => 12.011,
        };
        let w: Vec<f64> = a
            .iter()
            .filter(|x| bb.contains(&x.2))
            .map(|x| mass(x.2))
            .collect();
        let (_, _, want_bb) = kabsch(&select(&a, Some(&bb)), &select(&b, Some(&bb)), Some(&w));
        assert!((json_number(&stdout, "rmsd") - want_bb).abs() < 1e-9);

        // The second model of MOVING is the first shifted: same RMSD.
        let (code, stdout, _) = rot(&["superpose", &mp, &fp, "--model-moving", "2", "--json"]);
        assert_eq!(code, 0);
        assert!((json_number(&stdout, "rmsd") - want).abs() < 1e-9);
        let (code, _, stderr) = rot(&["superpose", &mp, &fp, "--model-moving", "7"]);
        assert_eq!(code, 2);
        assert!(
            stderr.contains("no model 7") && stderr.contains("models 1, 2"),
            "{stderr}"
        );
    }

    #[test]
    fn trimming_reports_the_kept_atoms() {
        let d = tmpdir("trim");
        let mut rng = Rng(41);
        let a = protein(&mut rng);
        let q = Quaternion::try_from_array(rng.unit_quaternion()).unwrap();
        let mut b = moved(&a, &mut rng, &q, Vec3::new(0.0, 2.0, 0.0), 0.2);
        for atom in b.iter_mut().filter(|x| x.2 == "CA" && x.1 % 5 == 0) {
            atom.4[0] += 9.0;
        }
        let mp = write(&d, "a.pdb", &pdb(std::slice::from_ref(&a)));
        let fp = write(&d, "b.pdb", &pdb(&[b.clone()]));
        let (code, stdout, stderr) = rot(&[
            "superpose",
            &mp,
            &fp,
            "--trim",
            "2",
            "--cycles",
            "5",
            "--json",
        ]);
        assert_eq!(code, 0, "{stderr}");
        let kept = json_number(&stdout, "kept");
        assert_eq!(kept, json_number(&stdout, "atoms"));
        assert_eq!(kept, 17.0, "{stdout}"); // A/5, A/10 and B/5 are gone
        let (ma, fb) = (select(&a, Some(&["CA"])), select(&b, Some(&["CA"])));
        let (_, _, plain) = kabsch(&ma, &fb, None);
        assert!(json_number(&stdout, "rmsd") < plain / 3.0);
        let (code, _, stderr) = rot(&["superpose", &mp, &fp, "--cycles", "3"]);
        assert_eq!(code, 2, "--cycles needs --trim: {stderr}");
    }

    #[test]
    fn ensemble_and_matrix_match_pairwise_fits() {
        let d = tmpdir("ensemble");
        let mut rng = Rng(42);
        let a = protein(&mut rng);
        let models: Vec<Vec<_>> = (0..5)
            .map(|k| {
                let q = Quaternion::try_from_array(rng.unit_quaternion()).unwrap();
                moved(
                    &a,
                    &mut rng,
                    &q,
                    Vec3::new(f64::from(k) * 3.0, 1.0, -2.0),
                    0.3 + 0.2 * f64::from(k),
                )
            })
            .collect();
        for (name, text) in [("ens.pdb", pdb(&models)), ("ens.cif", cif(&models))] {
            let p = write(&d, name, &text);
            let (code, stdout, stderr) =
                rot(&["superpose", "--ensemble", &p, "--reference", "2", "--json"]);
            assert_eq!(code, 0, "{stderr}");
            assert!(
                stdout.starts_with("{\"reference\": 2, \"models\": [{\"model\": 1, \"rmsd\": "),
                "{stdout}"
            );
            let reference = select(&models[1], Some(&["CA"]));
            for (k, m) in models.iter().enumerate() {
                let (_, _, want) = kabsch(&select(m, Some(&["CA"])), &reference, None);
                let key = format!("{{\"model\": {}, \"rmsd\": ", k + 1);
                let at = stdout.find(&key).unwrap() + key.len();
                let got: f64 = stdout[at..].split(',').next().unwrap().parse().unwrap();
                assert!(
                    (got - want).abs() < 1e-4,
                    "model {}: {got} vs {want}",
                    k + 1
                );
            }
            assert!(stdout.contains("\"atoms\": 20}"));
            let (code, gpu, stderr) = rot(&[
                "superpose",
                "--ensemble",
                &p,
                "--reference",
                "2",
                "--json",
                "--device",
                "gpu",
            ]);
            if code == 0 {
                // The device path sums in f32 on the device (no f64 rescoring of
                // near-perfect fits), so it is held to 1e-2 Å here.
                for k in 1..=5 {
                    let key = format!("{{\"model\": {k}, \"rmsd\": ");
                    let get = |s: &str| -> f64 {
                        let at = s.find(&key).unwrap() + key.len();
                        s[at..].split(',').next().unwrap().parse().unwrap()
                    };
                    assert!(
                        (get(&gpu) - get(&stdout)).abs() < 1e-2,
                        "model {k}: {gpu} vs {stdout}"
                    );
                }
            } else {
                assert!(
                    stderr.contains("--device gpu") && std::env::var("CI").is_err(),
                    "{stderr}"
                );
            }
            // -o: every model moved onto model 2.
            let out = d.join(format!("aligned-{name}")).display().to_string();
            let (code, _, stderr) = rot(&[
                "superpose",
                "--ensemble",
                &p,
                "--reference",
                "2",
                "-o",
                &out,
            ]);
            assert_eq!(code, 0, "{stderr}");
            let (code, stdout, _) = rot(&["rmsd-matrix", &out, "--json"]);
            assert_eq!(code, 0);
            assert!(stdout.starts_with("{\"models\": [1, 2, 3, 4, 5], \"atoms\": 20, \"rmsd\": [["));
            // The all-pairs matrix against pairwise reference fits.
            let (code, stdout, stderr) = rot(&["rmsd-matrix", &p, "--json", "--select", "heavy"]);
            assert_eq!(code, 0, "{stderr}");
            let rows = &stdout[stdout.find("\"rmsd\": [").unwrap() + 9..];
            let heavy = ["N", "CA", "C", "O", "CB"];
            for (i, row) in rows.split("], [").enumerate().take(5) {
                let vals: Vec<f64> = row
                    .trim_matches(|c| c == '[' || c == ']' || c == '}' || c == '\n')
                    .split(", ")
                    .map(|v| v.parse().unwrap())
                    .collect();
                assert_eq!(vals.len(), 5);
                for (j, v) in vals.iter().enumerate() {
                    let (_, _, want) = kabsch(
                        &select(&models[i], Some(&heavy)),
                        &select(&models[j], Some(&heavy)),
                        None,
                    );
                    assert!((v - want).abs() < 1e-4, "({i}, {j}) {v} vs {want}");
                }
            }
        }
        // CSV and PNG.
        let p = write(&d, "ens2.pdb", &pdb(&models));
        let (csv, png) = (d.join("m.csv"), d.join("m.png"));
        let (code, stdout, stderr) = rot(&[
            "rmsd-matrix",
            &p,
            "--csv",
            &csv.display().to_string(),
            "--png",
            &png.display().to_string(),
        ]);
        assert_eq!(code, 0, "{stderr}");
        assert!(stdout.contains("5 models"));
        let text = std::fs::read_to_string(&csv).unwrap();
        assert_eq!(text.lines().next(), Some("model,1,2,3,4,5"));
        assert_eq!(text.lines().count(), 6);
        let bytes = std::fs::read(&png).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        // Every device gives the same matrix (to the f32 sums); without a
        // GPU, --device gpu is an error that says so (and fails under CI).
        let (code, cpu, _) = rot(&["rmsd-matrix", &p, "--device", "cpu", "--json"]);
        assert_eq!(code, 0);
        let numbers = |s: &str| -> Vec<f64> {
            s[s.find("\"rmsd\"").unwrap()..]
                .split(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-'))
                .filter_map(|t| t.parse().ok())
                .collect()
        };
        for dev in ["auto", "gpu"] {
            let (code, out, stderr) = rot(&["rmsd-matrix", &p, "--device", dev, "--json"]);
            if code == 0 {
                let (a, b) = (numbers(&cpu), numbers(&out));
                assert_eq!(a.len(), 25);
                assert_eq!(a.len(), b.len());
                for (x, y) in a.iter().zip(&b) {
                    assert!((x - y).abs() < 1e-4, "{dev}: {x} vs {y}");
                }
            } else {
                assert_eq!(code, 1, "{stderr}");
                assert!(stderr.contains("--device gpu"), "{stderr}");
                assert!(std::env::var("CI").is_err(), "no GPU under CI: {stderr}");
            }
        }
        let (code, _, stderr) = rot(&["rmsd-matrix", &p, "--device", "gpu", "--weights", "mass"]);
        assert_eq!(code, 2);
        assert!(
            stderr.contains("weighted fits run on the CPU only"),
            "{stderr}"
        );
    }

    #[test]
    fn mismatched_atom_sets_are_errors_naming_what_is_missing() {
        let d = tmpdir("mismatch");
        let mut rng = Rng(43);
        let a = protein(&mut rng);
        let other: Vec<_> = a
            .iter()
            .map(|&(c, r, n, e, p)| (if c == 'A' { 'Y' } else { 'Z' }, r, n, e, p))
            .collect();
        let mp = write(&d, "a.pdb", &pdb(std::slice::from_ref(&a)));
        let fp = write(&d, "z.pdb", &pdb(&[other]));
        let (code, _, stderr) = rot(&["superpose", &mp, &fp]);
        assert_eq!(code, 2);
        assert!(
            stderr.contains("no fit atoms (ca) pair up")
                && stderr.contains("A/1 CA")
                && stderr.contains("Y/1 CA"),
            "{stderr}"
        );
        // A duplicate atom (same altloc) is ambiguous.
        let mut dup = a.clone();
        dup.push(a[1]);
        let dp = write(&d, "dup.pdb", &pdb(&[dup]));
        let (code, _, stderr) = rot(&["superpose", &dp, &mp]);
        assert_eq!(code, 2);
        assert!(stderr.contains("A/1 CA appears twice"), "{stderr}");
        // Partly paired: a warning names the unpaired, the fit goes on.
        let fewer: Vec<_> = a.iter().filter(|x| x.0 == 'A').copied().collect();
        let fewer_path = write(&d, "fewer.pdb", &pdb(&[fewer]));
        let (code, stdout, stderr) = rot(&["superpose", &mp, &fewer_path, "--json"]);
        assert_eq!(code, 0);
        assert!(
            stderr.contains("8 of") && stderr.contains("B/1 CA"),
            "{stderr}"
        );
        assert_eq!(json_number(&stdout, "atoms"), 12.0);
        let (code, _, stderr) = rot(&["superpose", &mp]);
        assert_eq!(code, 2, "{stderr}");
        let (code, _, stderr) = rot(&[
            "superpose",
            "--ensemble",
            &mp,
            "--device",
            "gpu",
            "--weights",
            "mass",
        ]);
        assert_eq!(code, 2);
        assert!(
            stderr.contains("weighted fits run on the CPU only"),
            "{stderr}"
        );
    }
}
