//! Helpers shared by the end-to-end tests of the `rot` binary: the
//! workspace's test kit, and `rot` run through its runner.
#![allow(dead_code, unused_imports)]

use std::process::{Command, Stdio};
pub use testkit::{cif_atoms, lossy, pdb_atoms, run, tmpdir, SplitMix64};

/// A command for the `rot` binary under test.
pub fn rot_command() -> Command {
    Command::new(env!("CARGO_BIN_EXE_rot"))
}

/// Runs `rot` with `args` and `stdin`; returns (status, stdout, stderr),
/// both of which must be UTF-8.
pub fn rot(args: &[&str], stdin: &str) -> (i32, String, String) {
    let (code, out, err) = run(rot_command().args(args), stdin.as_bytes());
    (
        code,
        String::from_utf8(out).expect("UTF-8 output"),
        String::from_utf8(err).expect("UTF-8 errors"),
    )
}

/// Runs `rot` with `args`, bytes on stdin and the variable `env_remove`
/// unset; returns (status, stdout bytes, stderr text).
pub fn rot_bytes(args: &[&str], stdin: &[u8], env_remove: Option<&str>) -> (i32, Vec<u8>, String) {
    let mut cmd = rot_command();
    cmd.args(args);
    if let Some(v) = env_remove {
        cmd.env_remove(v);
    }
    let (code, out, err) = run(&mut cmd, stdin);
    (code, out, lossy(&err))
}

/// Runs `rot` with `args` and `WGPU_BACKEND` defaulting to Vulkan (the
/// backend of Mesa's lavapipe in CI); returns (status, stdout, stderr),
/// invalid UTF-8 replaced.
pub fn rot_vulkan(args: &[&str]) -> (i32, String, String) {
    let backend = std::env::var("WGPU_BACKEND").unwrap_or_else(|_| "vulkan".into());
    let (code, out, err) = run(rot_command().args(args).env("WGPU_BACKEND", backend), b"");
    (code, lossy(&out), lossy(&err))
}

/// Runs `rot` with `args` in directory `dir` with `stdin`; returns
/// (status, stdout bytes, stderr).
pub fn rot_in(dir: &std::path::Path, args: &[&str], stdin: &[u8]) -> (i32, Vec<u8>, String) {
    let (code, out, err) = run(rot_command().current_dir(dir).args(args), stdin);
    (code, out, String::from_utf8(err).expect("UTF-8 errors"))
}

/// Starts `rot args` (standard streams closed but standard error), waits
/// until the file `tmp(pid)` exists, sends `signal` (`-TERM`, `-INT`) and
/// checks that the file is gone; returns (status, stderr).
pub fn interrupt(
    args: &[&str],
    tmp: &dyn Fn(u32) -> std::path::PathBuf,
    signal: &str,
) -> (Option<i32>, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_rot"))
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("rot runs");
    let tmp = tmp(child.id());
    let start = std::time::Instant::now();
    while !tmp.exists() {
        if let Some(status) = child.try_wait().expect("status") {
            panic!("rot ended ({status}) before its temporary file was seen");
        }
        assert!(start.elapsed().as_secs() < 120, "no temporary file");
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    let killed = Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(killed.success());
    let out = child.wait_with_output().expect("rot finishes");
    assert!(!tmp.exists(), "temporary file left behind");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A fresh empty directory under the system's temporary directory.
pub fn fresh_dir(name: &str) -> std::path::PathBuf {
    tmpdir(name)
}

/// One PDB ATOM/HETATM record (80 columns).
#[allow(clippy::too_many_arguments)]
pub fn pdb_atom(
    record: &str,
    serial: usize,
    name: &str,
    resname: &str,
    chain: &str,
    resseq: i64,
    xyz: [f64; 3],
    element: &str,
) -> String {
    // Names of one-letter elements start in column 14.
    let name = if name.len() < 4 && element.len() == 1 {
        format!(" {name:<3}")
    } else {
        format!("{name:<4}")
    };
    format!(
        "{record:<6}{serial:>5} {name} {resname:>3} {chain}{resseq:>4}    {:8.3}{:8.3}{:8.3}  1.00 20.00          {element:>2}  \n",
        xyz[0], xyz[1], xyz[2]
    )
}

/// A small protein as PDB: `models` models of chain A, `residues` residues
/// of N CA C O CB each (model k displaced by `shift(k, atom)`), then
/// HETATM waters (HOH O) and a ligand whose atoms are named N, CA, C and
/// O; MODEL/ENDMDL records when `models > 1`.
pub fn protein_pdb(
    models: usize,
    residues: usize,
    shift: impl Fn(usize, usize) -> [f64; 3],
) -> String {
    const NAMES: [(&str, &str); 5] = [("N", "N"), ("CA", "C"), ("C", "C"), ("O", "O"), ("CB", "C")];
    let mut s =
        String::from("CRYST1   60.000   60.000   60.000  90.00  90.00  90.00 P 1           1\n");
    for m in 0..models {
        if models > 1 {
            s += &format!("MODEL     {:>4}\n", m + 1);
        }
        let mut serial = 1;
        let mut atom = 0;
        for r in 0..residues {
            #[allow(clippy::cast_precision_loss)]
            let t = r as f64;
            for (k, (name, el)) in NAMES.iter().enumerate() {
                #[allow(clippy::cast_precision_loss)]
                let a = t * 1.7 + k as f64 * 0.35;
                let base = [
                    8.0 * a.cos() + 0.3 * k as f64,
                    8.0 * a.sin(),
                    1.5 * t + 0.2 * k as f64,
                ];
                let d = shift(m, atom);
                let p = [base[0] + d[0], base[1] + d[1], base[2] + d[2]];
                let resname = ["ALA", "GLY", "SER", "LEU"][r % 4];
                s += &pdb_atom("ATOM", serial, name, resname, "A", 1 + r as i64, p, el);
                serial += 1;
                atom += 1;
            }
        }
        s += "TER\n";
        let het: [(&str, &str, &str, i64); 6] = [
            ("O", "HOH", "O", 301),
            ("O", "HOH", "O", 302),
            ("N", "LIG", "N", 401),
            ("CA", "LIG", "C", 401),
            ("C", "LIG", "C", 401),
            ("O", "LIG", "O", 401),
        ];
        for (i, (name, resname, el, resseq)) in het.iter().enumerate() {
            #[allow(clippy::cast_precision_loss)]
            let base = [
                20.0 + 1.1 * i as f64,
                -3.0 + 0.7 * i as f64,
                5.0 - 0.4 * i as f64,
            ];
            let d = shift(m, atom);
            let p = [base[0] + d[0], base[1] + d[1], base[2] + d[2]];
            s += &pdb_atom("HETATM", serial, name, resname, "A", *resseq, p, el);
            serial += 1;
            atom += 1;
        }
        if models > 1 {
            s += "ENDMDL\n";
        }
    }
    s += "END\n";
    s
}

/// The atoms of a PDB text written as an mmCIF `_atom_site` loop (the
/// same model numbers, names, residues and coordinates, 3 decimals).
pub fn pdb_to_cif(pdb: &str) -> String {
    let mut s = String::from(
        "data_test\n#\nloop_\n_atom_site.group_PDB\n_atom_site.id\n_atom_site.type_symbol\n\
         _atom_site.label_atom_id\n_atom_site.label_alt_id\n_atom_site.label_comp_id\n\
         _atom_site.label_asym_id\n_atom_site.label_seq_id\n_atom_site.pdbx_PDB_ins_code\n\
         _atom_site.Cartn_x\n_atom_site.Cartn_y\n_atom_site.Cartn_z\n_atom_site.occupancy\n\
         _atom_site.B_iso_or_equiv\n_atom_site.auth_seq_id\n_atom_site.auth_asym_id\n\
         _atom_site.pdbx_PDB_model_num\n",
    );
    let mut model = 1;
    for l in pdb.lines() {
        if let Some(m) = l.strip_prefix("MODEL") {
            model = m.trim().parse().expect("model number");
        }
        let record = l.get(..6).unwrap_or("").trim();
        if record != "ATOM" && record != "HETATM" {
            continue;
        }
        let c = |a: usize, b: usize| l[a..b].trim();
        s += &format!(
            "{record} {} {} {} . {} {} {} ? {} {} {} 1.00 20.00 {} {} {model}\n",
            c(6, 11),
            c(76, 78),
            c(12, 16),
            c(17, 20),
            c(21, 22),
            c(22, 26),
            c(30, 38),
            c(38, 46),
            c(46, 54),
            c(22, 26),
            c(21, 22),
        );
    }
    s + "#\n"
}

/// Whether python3 with gemmi is there (required under CI).
pub fn have_gemmi() -> bool {
    let ok = Command::new("python3")
        .args(["-c", "import gemmi"])
        .output()
        .is_ok_and(|o| o.status.success());
    assert!(
        ok || std::env::var_os("CI").is_none(),
        "gemmi is not installed (required under CI)"
    );
    if !ok {
        eprintln!("skipped: gemmi is not installed");
    }
    ok
}
