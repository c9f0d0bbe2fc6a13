//! The docs hold to what makes them: the benchmark tables of docs/performance.md, the sweep's
//! tables of docs/accuracy.md and the hard-case table of docs/hard-cases.md are their
//! scripts' and commands' output (each table's header is the header its maker prints, and its
//! rows have the header's cells, so a table edited by hand away from that format fails here),
//! and every relative link of the README and docs/ resolves, to a file and a heading.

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

/// The header `source` prints: the first line of its text holding `| {first} |`, up to the
/// end of the printed line (a `\n`, or the quote closing the string).
fn script_header(source: &str, first: &str) -> Vec<String> {
    let text = repo_file(source);
    let start = format!("| {first} |");
    let line = text
        .lines()
        .find_map(|l| l.find(&start).map(|at| &l[at..]))
        .unwrap_or_else(|| panic!("{source}: no table header starting {start:?}"));
    let header = line.split(['\\', '"', '\'']).next().unwrap();
    cells(header)
}

/// A Markdown table: its header's cells and its rows' cells.
type Table = (Vec<String>, Vec<Vec<String>>);

/// Every table of the section under the `## ` heading starting `heading` in the file `path`.
fn tables(path: &str, heading: &str) -> Vec<Table> {
    let text = repo_file(path);
    let section = text
        .split("\n## ")
        .find(|s| s.starts_with(heading))
        .unwrap_or_else(|| panic!("{path}: no section {heading:?}"));
    let mut out = Vec::new();
    let mut lines = section.lines().peekable();
    while lines.peek().is_some() {
        let mut table = lines.by_ref().skip_while(|l| !l.starts_with('|'));
        let Some(header) = table.next() else { break };
        let rows = table
            .skip(1)
            .take_while(|l| l.starts_with('|'))
            .map(cells)
            .collect();
        out.push((cells(header), rows));
    }
    out
}

/// The first table under `heading` in docs/performance.md.
fn doc_table(heading: &str) -> Table {
    tables("docs/performance.md", heading).swap_remove(0)
}

#[test]
fn the_docs_benchmark_tables_have_their_scripts_format() {
    // The CPU table is bench-render.sh's output for one build, less its build and frames
    // columns (which compare two builds).
    let want: Vec<String> = script_header("scripts/bench-render.sh", "scene")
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
    assert_eq!(header, script_header("scripts/bench-scenes.sh", "scene"));
    assert!(rows.iter().all(|r| r.len() == header.len()), "{rows:?}");
}

#[test]
fn the_docs_growth_viewer_gpu_and_curved_tables_are_their_scripts_output() {
    for (heading, source, first, min_rows) in [
        (
            "Cost growth",
            "crates/ihos-cpu/benches/growth.rs",
            "cells",
            4,
        ),
        ("The viewer", "scripts/bench-view.sh", "data", 4),
        ("The GPU backend", "scripts/bench-gpu.sh", "scene", 4),
        ("Curved cells", "scripts/bench-curved.sh", "mesh", 6),
    ] {
        let (header, rows) = doc_table(heading);
        assert_eq!(header, script_header(source, first), "{heading}: {source}");
        assert!(rows.len() >= min_rows, "{heading}: {rows:?}");
        for row in &rows {
            assert_eq!(row.len(), header.len(), "{heading}: {row:?}");
        }
    }
}

/// GitHub's anchor of a heading: lower case, spaces as hyphens, punctuation dropped.
fn anchor(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

#[test]
fn every_relative_link_in_the_readme_and_docs_resolves() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut pages = vec![root.join("README.md")];
    for e in std::fs::read_dir(root.join("docs")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "md") {
            pages.push(p);
        }
    }
    let anchors = |page: &std::path::Path| -> Vec<String> {
        let text = std::fs::read_to_string(page).unwrap();
        let mut in_code = false;
        text.lines()
            .filter(|l| {
                if l.starts_with("```") {
                    in_code = !in_code;
                }
                !in_code && l.starts_with('#')
            })
            .map(|l| anchor(l.trim_start_matches('#')))
            .collect()
    };
    let mut broken = Vec::new();
    for page in &pages {
        let text = std::fs::read_to_string(page).unwrap();
        for link in text.split("](").skip(1).filter_map(|t| t.split(')').next()) {
            if link.starts_with("http") || link.starts_with("mailto:") {
                continue;
            }
            let (file, frag) = link.split_once('#').unwrap_or((link, ""));
            let target = if file.is_empty() {
                page.clone()
            } else {
                page.parent().unwrap().join(file)
            };
            if !target.exists() {
                broken.push(format!("{}: {link} (no such file)", page.display()));
            } else if !frag.is_empty()
                && target.extension().is_some_and(|x| x == "md")
                && !anchors(&target).iter().any(|a| a == frag)
            {
                broken.push(format!("{}: {link} (no such heading)", page.display()));
            }
        }
    }
    assert!(broken.is_empty(), "broken links:\n{}", broken.join("\n"));
}

#[test]
fn the_readmes_table_is_the_cpu_tables_figures() {
    // The README shows the CPU table's rows, in its order, with phase 2 as "median (min)" in
    // milliseconds and zero errors as "0".
    let (header, rows) = doc_table("CPU rendering: the current build");
    let col = |name: &str| header.iter().position(|c| c == name).unwrap();
    let (readme_header, readme_rows) =
        tables("README.md", "What it costs, and how accurate it is").swap_remove(0);
    assert_eq!(
        readme_header,
        [
            "scene",
            "phase 2, median (min)",
            "holes",
            "false hits",
            "wrong sheet",
            "PSNR"
        ]
    );
    assert_eq!(readme_rows.len(), rows.len(), "one README row per scene");
    let ms = |s: &str| (s.parse::<f64>().unwrap() * 1000.0).round();
    for (r, row) in readme_rows.iter().zip(&rows) {
        let p2: Vec<&str> = row[col("phase 2")]
            .trim_end_matches(" s")
            .split(" / ")
            .collect();
        let want = format!("{} ms ({} ms)", ms(p2[1]), ms(p2[0]));
        assert_eq!(r[1], want, "{}: phase 2", r[0]);
        for (k, name) in ["holes", "false hits", "wrong sheet", "PSNR"]
            .iter()
            .enumerate()
        {
            let doc = &row[col(name)];
            let zero = doc.trim_end_matches('%').parse::<f64>() == Ok(0.0);
            let want = if zero { "0" } else { doc.as_str() };
            assert_eq!(r[2 + k], want, "{}: {name}", r[0]);
        }
    }
}

#[test]
fn the_sweep_and_hard_case_tables_are_the_commands_output() {
    // docs/accuracy.md: bench-sweep.sh's two tables, sweep.md's as `ihos sweep` writes it.
    let want = script_header("crates/ihos/src/sweep.rs", "| method");
    let sweeps = tables("docs/accuracy.md", "The sweep");
    assert_eq!(
        sweeps.len(),
        2,
        "docs/accuracy.md: the PyFR and dg-flow tables"
    );
    for (header, rows) in &sweeps {
        assert_eq!(*header, want, "docs/accuracy.md's sweep table");
        assert!(rows.len() >= 20, "{rows:?}");
        assert!(rows.iter().any(|r| r[0] == "★"), "no Pareto row: {rows:?}");
        for row in rows {
            assert_eq!(row.len(), header.len(), "{row:?}");
        }
    }
    // docs/hard-cases.md: `ihos hard-cases`'s table, every case on every method.
    let want = script_header("crates/ihos-hard/src/run.rs", "case");
    let (header, rows) = tables("docs/hard-cases.md", "Measured").swap_remove(0);
    assert_eq!(header, want, "docs/hard-cases.md's table");
    let cases = ihos_hard::hard_cases();
    let names: Vec<&str> = cases.iter().map(|c| c.name).collect();
    for case in &cases {
        let methods = rows.iter().filter(|r| r[0] == case.name).count();
        assert_eq!(
            methods, 6,
            "docs/hard-cases.md: {} on every method",
            case.name
        );
    }
    for row in &rows {
        assert_eq!(row.len(), header.len(), "{row:?}");
        assert!(names.contains(&row[0].as_str()), "not a case: {row:?}");
    }
}
