//! The docs quote the examples' printed tables rather than copies of them: every fenced
//! block after a marker `<!-- output: NAME FIRST-LAST -->` in `docs/*.md` must equal lines
//! FIRST..=LAST of `tests/outputs/NAME.txt`, which `tests/outputs/check` holds to a fresh
//! run of the example. `BASEDAMP_UPDATE_DOCS=1` rewrites the quoted blocks from the outputs.

use std::path::{Path, PathBuf};

/// One quotation: where it is and what it must say.
struct Quote {
    file: PathBuf,
    /// The 0-based line of the block's first content line.
    start: usize,
    /// Its content lines.
    quoted: Vec<String>,
    /// The output lines it quotes.
    expected: Vec<String>,
    marker: String,
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The lines FIRST..=LAST (1-based) of an output, or why there are none.
fn output_lines(name: &str, range: &str) -> Result<Vec<String>, String> {
    let path = root().join("tests/outputs").join(format!("{name}.txt"));
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let (first, last) = range
        .split_once('-')
        .and_then(|(a, b)| Some((a.parse::<usize>().ok()?, b.parse::<usize>().ok()?)))
        .filter(|&(a, b)| a >= 1 && a <= b)
        .ok_or_else(|| format!("range `{range}` is not FIRST-LAST"))?;
    let lines: Vec<String> = text.lines().map(str::to_owned).collect();
    if last > lines.len() {
        return Err(format!("{name}.txt has {} lines, not {last}", lines.len()));
    }
    Ok(lines[first - 1..last].to_vec())
}

/// Every quotation of a docs page.
fn quotes(file: &Path) -> Vec<Quote> {
    let text = std::fs::read_to_string(file).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let mut found = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        let Some(spec) = line
            .strip_prefix("<!-- output: ")
            .and_then(|s| s.strip_suffix(" -->"))
        else {
            continue;
        };
        let at = format!("{}:{}", file.display(), i + 1);
        let (name, range) = spec
            .split_once(' ')
            .unwrap_or_else(|| panic!("{at}: marker `{spec}` is not `NAME FIRST-LAST`"));
        assert!(
            lines.get(i + 1).is_some_and(|l| l.starts_with("```")),
            "{at}: a marker must be followed by a fenced block"
        );
        let end = (i + 2..lines.len())
            .find(|&j| lines[j].starts_with("```"))
            .unwrap_or_else(|| panic!("{at}: the block is not closed"));
        found.push(Quote {
            file: file.to_owned(),
            start: i + 2,
            quoted: lines[i + 2..end].iter().map(|s| s.to_string()).collect(),
            expected: output_lines(name, range).unwrap_or_else(|e| panic!("{at}: {e}")),
            marker: at,
        });
    }
    found
}

fn pages() -> Vec<PathBuf> {
    let mut pages: Vec<PathBuf> = std::fs::read_dir(root().join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .collect();
    pages.sort();
    pages
}

/// Replace each quotation's block by the lines it quotes (the last block first, so that
/// the earlier ones' line numbers hold).
fn rewrite(file: &Path, quotes: &[&Quote]) {
    let text = std::fs::read_to_string(file).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    for q in quotes.iter().rev() {
        lines.splice(q.start..q.start + q.quoted.len(), q.expected.clone());
    }
    std::fs::write(file, lines.join("\n") + "\n").unwrap();
}

#[test]
fn the_docs_quote_the_committed_example_outputs_verbatim() {
    if !root().join("tests/outputs").is_dir() {
        // The published package leaves the committed outputs out.
        eprintln!("skipped: no tests/outputs (a packaged crate)");
        return;
    }
    let all: Vec<Quote> = pages().iter().flat_map(|p| quotes(p)).collect();
    assert!(
        all.len() >= 3,
        "the experiments' tables are quoted ({} quotations found)",
        all.len()
    );
    let stale: Vec<&Quote> = all.iter().filter(|q| q.quoted != q.expected).collect();
    if std::env::var_os("BASEDAMP_UPDATE_DOCS").is_some() {
        for page in pages() {
            let here: Vec<&Quote> = stale.iter().copied().filter(|q| q.file == page).collect();
            if !here.is_empty() {
                rewrite(&page, &here);
            }
        }
        return;
    }
    let report: Vec<String> = stale
        .iter()
        .map(|q| format!("{}: the quoted block differs from its output", q.marker))
        .collect();
    assert!(
        report.is_empty(),
        "{}\n(BASEDAMP_UPDATE_DOCS=1 rewrites them)",
        report.join("\n")
    );
}
