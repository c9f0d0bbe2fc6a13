//! Probe points from CSV text, as `ihos probe --points FILE.csv` reads them.

/// A point and, when the CSV names one, the cell to evaluate it in.
pub type ProbePoint = ([f64; 3], Option<usize>);

/// Points with an optional cell index, from CSV text: `#` comments are skipped; a header row
/// names the columns (`x`, `y`, `z`, optional `cell`; others ignored); without one the first
/// three columns are x, y, z.
///
/// # Errors
/// One line, `NAME: line N: …`: a header that does not name x, y and z, a missing column, a
/// coordinate that is not a finite number, a cell that is not an index.
pub fn parse(name: &str, text: &str) -> Result<Vec<ProbePoint>, String> {
    let mut cols: Option<(usize, usize, usize, Option<usize>)> = None;
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if cols.is_none() && fields.iter().take(3).any(|f| f.parse::<f64>().is_err()) {
            let find = |c: &str| fields.iter().position(|f| f.eq_ignore_ascii_case(c));
            let (Some(x), Some(y), Some(z)) = (find("x"), find("y"), find("z")) else {
                return Err(format!(
                    "{name}: line {}: header must name x, y and z columns",
                    n + 1
                ));
            };
            cols = Some((x, y, z, find("cell")));
            continue;
        }
        let (x, y, z, cell) = *cols.get_or_insert((0, 1, 2, None));
        let num = |i: usize| -> Result<f64, String> {
            let f = fields
                .get(i)
                .ok_or_else(|| format!("{name}: line {}: missing column {}", n + 1, i + 1))?;
            f.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("{name}: line {}: \"{f}\" is not a finite number", n + 1))
        };
        let c =
            match cell {
                Some(i) => {
                    let f = fields.get(i).copied().unwrap_or("");
                    Some(f.parse::<usize>().map_err(|_| {
                        format!("{name}: line {}: cell \"{f}\" is not an index", n + 1)
                    })?)
                }
                None => None,
            };
        out.push(([num(x)?, num(y)?, num(z)?], c));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::parse;

    #[test]
    fn csv_with_header_comments_and_extra_columns() {
        let rows = parse("p.csv", "# c\nid,z,y,x,cell\n7, 3, 2, 1, 4\n8,6,5,4,0\n").unwrap();
        assert_eq!(
            rows,
            vec![([1.0, 2.0, 3.0], Some(4)), ([4.0, 5.0, 6.0], Some(0))]
        );
        let rows = parse("p.csv", "1,2,3,extra\n").unwrap();
        assert_eq!(rows, vec![([1.0, 2.0, 3.0], None)]);
        assert_eq!(
            parse("p.csv", "a,b,c\n").unwrap_err(),
            "p.csv: line 1: header must name x, y and z columns"
        );
        assert_eq!(
            parse("p.csv", "x,y,z\n1,nan,2\n").unwrap_err(),
            "p.csv: line 2: \"nan\" is not a finite number"
        );
    }
}
