//! The benchmark tables of docs/performance.md are their scripts' output: each table's header
//! is the header its script prints, and its rows have the header's cells, so a table edited by
//! hand away from its script's format fails here.

use std::path::PathBuf;

fn repo_file(path: &str) -> String {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(path);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The cells of a Markdown table line.
fn cells(line: &str) -> Vec<String> {
    let inner = line.trim().trim_start_matches('|').trim_end_matches('|');
    inner.split('|').map(|c| c.trim().to_owned()).collect()
}

/// The header the script prints: its `printf '| scene | …|\n'` line.
fn script_header(script: &str) -> Vec<String> {
    let text = repo_file(script);
    let line = text
        .lines()
        .find_map(|l| l.trim().strip_prefix("printf '| scene |"))
        .unwrap_or_else(|| panic!("{script}: no table header"));
    let header = line.split("\\n").next().unwrap();
    cells(&format!("| scene |{header}"))
}

/// The header and rows of the first table under `heading` in docs/performance.md.
fn doc_table(heading: &str) -> (Vec<String>, Vec<Vec<String>>) {
    let doc = repo_file("docs/performance.md");
    let section = doc
        .split("\n## ")
        .find(|s| s.starts_with(heading))
        .unwrap_or_else(|| panic!("docs/performance.md: no section {heading:?}"));
    let mut lines = section.lines().skip_while(|l| !l.starts_with('|'));
    let header = cells(lines.next().expect("a table"));
    let rows = lines
        .skip(1)
        .take_while(|l| l.starts_with('|'))
        .map(cells)
        .collect();
    (header, rows)
}

#[test]
fn the_docs_benchmark_tables_have_their_scripts_format() {
    // The CPU table is bench-render.sh's output for one build, less its build and frames
    // columns (which compare two builds).
    let want: Vec<String> = script_header("scripts/bench-render.sh")
        .into_iter()
        .filter(|c| c != "build" && c != "frames")
        .collect();
    let (header, rows) = doc_table("CPU rendering: the current build");
    assert_eq!(header, want, "docs/performance.md's CPU table");
    assert!(rows.len() >= 5, "{rows:?}");
    let min_median = |c: &str| {
        let parts: Vec<&str> = c.trim_end_matches(" s").split(" / ").collect();
        parts.len() == 2 && parts.iter().all(|p| p.parse::<f64>().is_ok())
    };
    for row in &rows {
        assert_eq!(row.len(), header.len(), "{row:?}");
        for (name, cell) in header.iter().zip(row) {
            if name.starts_with("phase") || name == "exact renderer" {
                assert!(min_median(cell), "{name}: {cell:?} is not `min / median s`");
            }
            if ["holes", "false hits", "wrong sheet"].contains(&name.as_str()) {
                let pct = cell.strip_suffix('%').and_then(|p| p.parse::<f64>().ok());
                assert!(pct.is_some(), "{name}: {cell:?} is not a percentage");
            }
        }
    }
    // The scene effects' table is bench-scenes.sh's output as printed.
    let (header, rows) = doc_table("Scene effects");
    assert_eq!(header, script_header("scripts/bench-scenes.sh"));
    assert!(rows.iter().all(|r| r.len() == header.len()), "{rows:?}");
}
