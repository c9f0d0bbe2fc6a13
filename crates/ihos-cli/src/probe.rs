//! `ihos probe`: the field at points from a CSV file.

use std::path::Path;

use ihos::probe::parse;
use ihos_mesh::Dataset;

/// Prints `x,y,z,cell,value` for every point: the value in the given cell, or in the first
/// cell containing the point; empty cell and value when none does.
pub fn run(ds: &Dataset, points: &Path) -> Result<(), String> {
    let name = points.display().to_string();
    let text = std::fs::read_to_string(points).map_err(|e| format!("{name}: {e}"))?;
    let rows = parse(&name, &text)?;
    outln!("x,y,z,cell,value");
    for (p, cell) in rows {
        let cell = match cell {
            Some(c) if c >= ds.cells.len() => {
                return Err(format!(
                    "{name}: cell {c} does not exist ({} cells)",
                    ds.cells.len()
                ));
            }
            Some(c) => Some(c),
            None => ds.locate(p, 1e-9),
        };
        // A curved cell given by the CSV whose map cannot be inverted at the point (far
        // outside it) leaves the value empty, like a point in no cell.
        match cell.and_then(|c| Some((c, ds.cells[c].value_at(p)?))) {
            Some((c, v)) => outln!("{:?},{:?},{:?},{c},{v:?}", p[0], p[1], p[2]),
            None => outln!(
                "{:?},{:?},{:?},{},",
                p[0],
                p[1],
                p[2],
                cell.map(|c| c.to_string()).unwrap_or_default()
            ),
        }
    }
    Ok(())
}
