//! The space-group symbols `Crystal` keeps, against gemmi's reading of
//! the same files, and a Hall symbol alone naming the group.

use super::Crystal;
use crate::structure::cif::Document;
use crate::structure::{Format, Input};
use std::path::{Path, PathBuf};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

fn crystal(text: &str, format: Format) -> Crystal {
    match format {
        Format::Pdb => crate::structure::pdb::parse(text).unwrap().crystal.unwrap(),
        _ => Crystal::from_cif(&Document::parse(text).unwrap().first_block()).unwrap(),
    }
}

/// gemmi's `spacegroup_hm` of each file (`None` when gemmi is not
/// installed, outside CI).
fn gemmi_hm(paths: &[PathBuf]) -> Option<Vec<String>> {
    let out = std::process::Command::new("python3")
        .args([
            "-c",
            "import sys, gemmi\nfor p in sys.argv[1:]: print(gemmi.read_structure(p).spacegroup_hm)",
        ])
        .args(paths)
        .output()
        .ok()?;
    if !out.status.success() && std::env::var_os("CI").is_none() {
        return None;
    }
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    Some(
        String::from_utf8(out.stdout)
            .unwrap()
            .lines()
            .map(str::to_owned)
            .collect(),
    )
}

/// The H-M symbol of CRYST1 and of `_symmetry.space_group_name_H-M` is
/// gemmi's, and names the group whose operators `--symmetry` uses.
#[test]
fn hm_symbols_equal_gemmi() {
    let names = [
        "1pfe.cif.gz",
        "5i55.cif",
        "1orc.pdb",
        "4oz7.pdb",
        "5e5z.pdb",
    ];
    let paths: Vec<PathBuf> = names.iter().map(|n| data(n)).collect();
    let ours: Vec<String> = paths
        .iter()
        .map(|p| {
            let input = Input::load(p, None).unwrap();
            let c = crystal(&input.text, input.format);
            assert_eq!(c.space_group.hall, None, "{}", p.display());
            c.space_group.symbol().unwrap().to_owned()
        })
        .collect();
    assert_eq!(ours[0], "P 63 2 2");
    if let Some(reference) = gemmi_hm(&paths) {
        assert_eq!(ours, reference);
    }
}

/// A file that names its group only by Hall symbol: kept as Hall, and its
/// operators are those of the same group by H-M symbol.
#[test]
fn a_hall_symbol_alone_names_the_group() {
    let cif = |item: &str| {
        format!(
            "data_x\n_cell.length_a 10\n_cell.length_b 11\n_cell.length_c 12\n\
             _cell.angle_alpha 90\n_cell.angle_beta 90\n_cell.angle_gamma 90\n{item}\n"
        )
    };
    let hall = crystal(&cif("_space_group.name_Hall '-P 2ac 2n'"), Format::Cif);
    assert_eq!(hall.space_group.hm, None);
    assert_eq!(hall.space_group.symbol(), Some("-P 2ac 2n"));
    let hm = crystal(
        &cif("_symmetry.space_group_name_H-M 'P n m a'"),
        Format::Cif,
    );
    assert_eq!(hm.space_group.hm.as_deref(), Some("P n m a"));
    let names = |c: &Crystal| {
        let mut v: Vec<String> = c
            .symmetry
            .as_ref()
            .unwrap()
            .iter()
            .map(|o| o.name.clone())
            .collect();
        v.sort();
        v
    };
    assert_eq!(names(&hall).len(), 8);
    assert_eq!(names(&hall), names(&hm));
}
