//! mmCIF: `_cell`, the space-group symbol (`_symmetry`/`_space_group`,
//! H-M or Hall), its operator list (`_space_group_symop`,
//! `_symmetry_equiv`), `_pdbx_struct_oper_list` and
//! `_pdbx_struct_assembly_gen`, from the first data block of the one mmCIF
//! reader's [`Document`].

use super::{
    cartesian_operators, combine, parse_expression, space_group_operators, Assembly, Crystal,
    Operator, Part, SpaceGroupName,
};
use crate::structure::cif::Document;
use rotcore::{SymOp, UnitCell};

fn cell_of(doc: &Document<'_>) -> Result<Option<UnitCell<f64>>, String> {
    let names = [
        "length_a",
        "length_b",
        "length_c",
        "angle_alpha",
        "angle_beta",
        "angle_gamma",
    ];
    let v: Vec<Option<f64>> = names
        .iter()
        .map(|n| doc.number(&format!("_cell.{n}")))
        .collect();
    if v.iter().all(Option::is_none) {
        return Ok(None);
    }
    let v: Vec<f64> = v
        .into_iter()
        .collect::<Option<_>>()
        .ok_or_else(|| "_cell is incomplete".to_owned())?;
    if v[..3] == [1.0, 1.0, 1.0] {
        return Ok(None);
    }
    UnitCell::try_new(v[0], v[1], v[2], v[3], v[4], v[5])
        .map(Some)
        .map_err(|e| format!("_cell: {e}"))
}

fn oper_list(doc: &Document<'_>) -> Result<Vec<Operator>, String> {
    let Some(t) = doc.table("_pdbx_struct_oper_list.id") else {
        return Ok(Vec::new());
    };
    let id = t.col("id").ok_or("_pdbx_struct_oper_list.id is missing")?;
    let mut cols = [[0usize; 4]; 3];
    for (i, row) in cols.iter_mut().enumerate() {
        for (j, c) in row.iter_mut().enumerate() {
            let tag = if j < 3 {
                format!("_pdbx_struct_oper_list.matrix[{}][{}]", i + 1, j + 1)
            } else {
                format!("_pdbx_struct_oper_list.vector[{}]", i + 1)
            };
            *c = t
                .tags
                .iter()
                .position(|x| *x == tag)
                .ok_or_else(|| format!("{tag} is missing"))?;
        }
    }
    let mut ops = Vec::new();
    for r in 0..t.rows() {
        let name = doc.get(t, r, id).unwrap_or("?").to_owned();
        let mut m = [[0.0; 4]; 3];
        for i in 0..3 {
            for j in 0..4 {
                let v = doc.get(t, r, cols[i][j]).unwrap_or("");
                m[i][j] = v
                    .parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| {
                        format!("_pdbx_struct_oper_list {name}: {v:?} is not a number")
                    })?;
            }
        }
        ops.push(Operator::from_rows(name, m));
    }
    Ok(ops)
}

fn assemblies(doc: &Document<'_>) -> Result<Vec<Assembly>, String> {
    let Some(t) = doc.table("_pdbx_struct_assembly_gen.oper_expression") else {
        return Ok(Vec::new());
    };
    let table = oper_list(doc)?;
    let (ia, ie, il) = (
        t.col("assembly_id")
            .ok_or("_pdbx_struct_assembly_gen.assembly_id is missing")?,
        t.col("oper_expression")
            .ok_or("oper_expression is missing")?,
        t.col("asym_id_list")
            .ok_or("_pdbx_struct_assembly_gen.asym_id_list is missing")?,
    );
    let mut out: Vec<Assembly> = Vec::new();
    for r in 0..t.rows() {
        let id = doc.get(t, r, ia).unwrap_or("?").to_owned();
        let e = doc.get(t, r, ie).unwrap_or("");
        let groups = parse_expression(e)?;
        let ops = combine(&groups, &table).map_err(|x| format!("assembly {id}: {x}"))?;
        let chains = doc
            .get(t, r, il)
            .unwrap_or("")
            .split(',')
            .map(str::trim)
            .filter(|c| !c.is_empty())
            .map(str::to_owned)
            .collect();
        let part = Part { ops, chains };
        match out.iter_mut().find(|a| a.id == id) {
            Some(a) => a.parts.push(part),
            None => out.push(Assembly {
                id,
                parts: vec![part],
            }),
        }
    }
    Ok(out)
}

/// The first of `tags` with a value, trimmed (`None` when blank).
fn first_value(doc: &Document<'_>, tags: &[&str]) -> Option<String> {
    tags.iter()
        .find_map(|tag| doc.find(tag).and_then(|(t, c)| doc.get(t, 0, c)))
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(str::to_owned)
}

/// The space-group symbols: H-M (either spelling) and Hall.
fn space_group_name(doc: &Document<'_>) -> SpaceGroupName {
    SpaceGroupName {
        hm: first_value(
            doc,
            &[
                "_symmetry.space_group_name_H-M",
                "_space_group.name_H-M_alt",
                "_symmetry_space_group_name_H-M",
            ],
        ),
        hall: first_value(
            doc,
            &[
                "_space_group.name_Hall",
                "_symmetry.space_group_name_Hall",
                "_symmetry_space_group_name_Hall",
            ],
        ),
    }
}

/// The space-group operators: the file's list (`_space_group_symop`,
/// `_symmetry_equiv`), else the group named by its H-M or Hall symbol.
fn symmetry(
    doc: &Document<'_>,
    name: &SpaceGroupName,
    cell: Option<&UnitCell<f64>>,
) -> Result<Vec<Operator>, String> {
    let list = [
        "_space_group_symop.operation_xyz",
        "_symmetry_equiv.pos_as_xyz",
        "_symmetry_equiv_pos_as_xyz",
        "_space_group_symop_operation_xyz",
    ]
    .iter()
    .find_map(|tag| doc.find(tag));
    let symbol = name.symbol();
    let cell = match (list, symbol, cell) {
        (None, None, _) => {
            return Err("the file has no _space_group_symop.operation_xyz, \
                 _symmetry_equiv.pos_as_xyz or space-group symbol"
                .to_owned())
        }
        (_, _, None) => return Err("the file has no _cell".to_owned()),
        (_, _, Some(cell)) => cell,
    };
    let Some((t, c)) = list else {
        return space_group_operators(symbol.unwrap_or_default(), cell);
    };
    let ops = (0..t.rows())
        .map(|r| {
            let s = doc.get(t, r, c).unwrap_or("");
            s.parse::<SymOp>()
                .map_err(|e| format!("symmetry operator {s:?}: {e}"))
        })
        .collect::<Result<Vec<_>, _>>()?;
    cartesian_operators(&ops, cell)
}

impl Crystal {
    /// The crystal of an mmCIF file (its first data block).
    ///
    /// # Errors
    /// An incomplete or bad `_cell`, a bad operator list or assembly
    /// expression.
    pub fn from_cif(doc: &Document<'_>) -> Result<Self, String> {
        let cell = cell_of(doc)?;
        let assemblies = assemblies(doc)?;
        let space_group = space_group_name(doc);
        let symmetry = symmetry(doc, &space_group, cell.as_ref());
        Ok(Self {
            cell,
            space_group,
            assemblies,
            symmetry,
        })
    }
}
