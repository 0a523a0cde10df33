//! Every relative link and image in the repository's Markdown files resolves.
//!
//! Walks every `*.md` file of the repository (not `target/`, `.venv/`, `out/`, `.git/` or
//! `node_modules/`) and checks each inline link `[text](path)`, image `![alt](path)` and
//! reference definition `[label]: path` outside fenced code blocks and inline code:
//! `path` must name an existing file or directory relative to the Markdown file (a leading
//! `/` is the repository root), and an anchor `path#anchor` into a `.md` file, or `#anchor`
//! alone into the same file, must be the GitHub slug of one of its headings (lower case,
//! punctuation other than `-` and `_` dropped, spaces as `-`, repeats numbered `-1`, `-2`).
//! Links with a scheme (`http:`, `https:`, `mailto:`, ...) are not checked. On failure the
//! test lists every broken link with its file and line. Standard library only.

use std::collections::{HashMap, HashSet};
use std::fs;
use std::path::{Path, PathBuf};

/// Folders never searched, at any depth.
const SKIP_ANYWHERE: &[&str] = &[".git", ".venv", "node_modules", "target"];
/// Folders skipped only at the repository root (build and run outputs).
const SKIP_AT_ROOT: &[&str] = &["out"];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn markdown_files(dir: &Path, is_root: bool, out: &mut Vec<PathBuf>) {
    let Ok(entries) = fs::read_dir(dir) else { return };
    let mut entries: Vec<_> = entries.flatten().collect();
    entries.sort_by_key(|e| e.file_name());
    for entry in entries {
        let path = entry.path();
        let name = entry.file_name().to_string_lossy().into_owned();
        let Ok(kind) = entry.file_type() else { continue };
        if kind.is_dir() {
            if SKIP_ANYWHERE.contains(&name.as_str()) || (is_root && SKIP_AT_ROOT.contains(&name.as_str())) {
                continue;
            }
            markdown_files(&path, false, out);
        } else if name.to_ascii_lowercase().ends_with(".md") {
            out.push(path);
        }
    }
}

/// The text with fenced code blocks replaced by spaces (newlines kept, so that offsets and
/// line numbers stay those of the file).
fn blank_fences(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let blank = |l: &str| l.chars().map(|c| if c == '\n' { '\n' } else { ' ' }).collect::<String>();
    let mut fence: Option<(char, usize)> = None;
    for line in text.split_inclusive('\n') {
        let trimmed = line.trim_start_matches(' ');
        let indent = line.len() - trimmed.len();
        let run = |c: char| trimmed.chars().take_while(|&x| x == c).count();
        match fence {
            None => match ['`', '~'].into_iter().find(|&c| indent <= 3 && run(c) >= 3) {
                Some(c) => {
                    fence = Some((c, run(c)));
                    out.push_str(&blank(line));
                }
                None => out.push_str(line),
            },
            Some((c, n)) => {
                if indent <= 3 && run(c) >= n && trimmed.trim_start_matches(c).trim().is_empty() {
                    fence = None;
                }
                out.push_str(&blank(line));
            }
        }
    }
    out
}

/// The text with fenced code blocks and inline code spans replaced by spaces (newlines
/// kept).
fn strip_code(text: &str) -> String {
    let out = blank_fences(text);
    // Inline code: a run of n backticks up to the next run of exactly n, within a paragraph.
    let chars: Vec<char> = out.chars().collect();
    let mut res: Vec<char> = chars.clone();
    let mut i = 0;
    while i < chars.len() {
        if chars[i] == '\\' {
            i += 2;
            continue;
        }
        if chars[i] != '`' {
            i += 1;
            continue;
        }
        let start = i;
        while i < chars.len() && chars[i] == '`' {
            i += 1;
        }
        let n = i - start;
        let mut j = i;
        let mut end = None;
        while j < chars.len() {
            // A blank line ends the paragraph, and with it any open span.
            if chars[j] == '\n' && ends_paragraph(&chars, j) {
                break;
            }
            if chars[j] == '`' {
                let s = j;
                while j < chars.len() && chars[j] == '`' {
                    j += 1;
                }
                if j - s == n {
                    end = Some(j);
                    break;
                }
                continue;
            }
            j += 1;
        }
        if let Some(e) = end {
            for c in &mut res[start..e] {
                if *c != '\n' {
                    *c = ' ';
                }
            }
            i = e;
        }
    }
    res.into_iter().collect()
}

/// GitHub's anchor of a heading's text.
fn slug(heading: &str) -> String {
    // The rendered text: links as their text, code and emphasis markers dropped.
    let mut text = String::new();
    let chars: Vec<char> = heading.chars().collect();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        if c == '!' && chars.get(i + 1) == Some(&'[') {
            i += 1;
            continue;
        }
        if c == ']' && chars.get(i + 1) == Some(&'(') {
            // Skip the destination of a link.
            let mut depth = 0;
            i += 1;
            while i < chars.len() {
                match chars[i] {
                    '(' => depth += 1,
                    ')' => {
                        depth -= 1;
                        if depth == 0 {
                            break;
                        }
                    }
                    _ => {}
                }
                i += 1;
            }
            i += 1;
            continue;
        }
        if matches!(c, '`' | '*' | '[' | ']') {
            i += 1;
            continue;
        }
        text.push(c);
        i += 1;
    }
    text.trim()
        .to_lowercase()
        .chars()
        .filter(|&c| c.is_alphanumeric() || c == '-' || c == '_' || c == ' ')
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

/// The anchors a Markdown file offers: its headings' slugs (repeats numbered) and explicit
/// `id="..."` / `name="..."` attributes.
fn anchors(text: &str) -> HashSet<String> {
    let stripped = blank_fences(text);
    let mut seen: HashMap<String, usize> = HashMap::new();
    let mut out = HashSet::new();
    let mut add = |s: String, out: &mut HashSet<String>| {
        let n = seen.entry(s.clone()).or_insert(0);
        out.insert(if *n == 0 { s.clone() } else { format!("{s}-{n}") });
        *n += 1;
    };
    let lines: Vec<&str> = stripped.lines().collect();
    for (k, line) in lines.iter().enumerate() {
        let t = line.trim_start_matches(' ');
        if line.len() - t.len() <= 3 && t.starts_with('#') {
            let hashes = t.chars().take_while(|&c| c == '#').count();
            let rest = &t[hashes..];
            if hashes <= 6 && (rest.is_empty() || rest.starts_with(' ') || rest.starts_with('\t')) {
                let title = rest.trim().trim_end_matches('#').trim_end();
                add(slug(title), &mut out);
                continue;
            }
        }
        // Setext headings: a line of `=` or `-` under a paragraph line.
        let u = line.trim();
        if k > 0 && !u.is_empty() && (u.chars().all(|c| c == '=') || (u.len() >= 2 && u.chars().all(|c| c == '-'))) {
            let prev = lines[k - 1].trim();
            let starts_block = |p: &str| p.starts_with(['#', '|', '>', '-', '*', '+']) || p.starts_with("    ");
            if !prev.is_empty() && !starts_block(prev) {
                add(slug(prev), &mut out);
            }
        }
    }
    for attr in ["id=\"", "name=\""] {
        let mut rest = text;
        while let Some(p) = rest.find(attr) {
            rest = &rest[p + attr.len()..];
            if let Some(e) = rest.find('"') {
                out.insert(rest[..e].to_string());
            }
        }
    }
    out
}

/// A link found in a file: its line (1-based) and destination.
struct Link {
    line: usize,
    dest: String,
}

/// Inline links and images `[text](dest "title")`, and reference definitions `[label]: dest`.
fn links(text: &str) -> Vec<Link> {
    let clean = strip_code(text);
    let chars: Vec<char> = clean.chars().collect();
    let line_of = |idx: usize| chars[..idx].iter().filter(|&&c| c == '\n').count() + 1;
    let mut out = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        if chars[i] == '\\' {
            i += 2;
            continue;
        }
        if chars[i] != '[' {
            i += 1;
            continue;
        }
        // The matching `]`, brackets nested, within the paragraph.
        let open = i;
        let mut depth = 0;
        let mut j = i;
        let mut close = None;
        while j < chars.len() {
            match chars[j] {
                '\n' if ends_paragraph(&chars, j) => break,
                '\\' => j += 1,
                '[' => depth += 1,
                ']' => {
                    depth -= 1;
                    if depth == 0 {
                        close = Some(j);
                        break;
                    }
                }
                _ => {}
            }
            j += 1;
        }
        let Some(close) = close else {
            i += 1;
            continue;
        };
        if chars.get(close + 1) == Some(&'(') {
            // The destination: `<...>` or up to whitespace or the matching `)`.
            let mut k = close + 2;
            while k < chars.len() && (chars[k] == ' ' || chars[k] == '\n') {
                k += 1;
            }
            let mut dest = String::new();
            if chars.get(k) == Some(&'<') {
                k += 1;
                while k < chars.len() && chars[k] != '>' && chars[k] != '\n' {
                    dest.push(chars[k]);
                    k += 1;
                }
            } else {
                let mut parens = 0;
                while k < chars.len() {
                    let c = chars[k];
                    if c.is_whitespace() || (c == ')' && parens == 0) {
                        break;
                    }
                    if c == '(' {
                        parens += 1;
                    }
                    if c == ')' {
                        parens -= 1;
                    }
                    if c == '\\' && k + 1 < chars.len() {
                        k += 1;
                        dest.push(chars[k]);
                        k += 1;
                        continue;
                    }
                    dest.push(c);
                    k += 1;
                }
            }
            out.push(Link { line: line_of(open), dest });
            // Go on inside the text too: an image inside a link is a link of its own.
            i = open + 1;
            continue;
        }
        if chars.get(close + 1) == Some(&':') {
            // A reference definition starts its line (up to three spaces in).
            let line_start = chars[..open].iter().rposition(|&c| c == '\n').map_or(0, |p| p + 1);
            if open - line_start <= 3 && chars[line_start..open].iter().all(|&c| c == ' ') {
                let rest: String = chars[close + 2..].iter().take_while(|&&c| c != '\n').collect();
                let dest = rest.split_whitespace().next().unwrap_or("").trim_matches(['<', '>']).to_string();
                if !dest.is_empty() {
                    out.push(Link { line: line_of(open), dest });
                }
            }
        }
        i = open + 1;
    }
    out
}

/// Whether the newline at `j` is followed by a blank line.
fn ends_paragraph(chars: &[char], j: usize) -> bool {
    let mut k = j + 1;
    while k < chars.len() && (chars[k] == ' ' || chars[k] == '\t') {
        k += 1;
    }
    k >= chars.len() || chars[k] == '\n'
}

fn percent_decode(s: &str) -> String {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            let hex = std::str::from_utf8(&bytes[i + 1..i + 3]).ok();
            if let Some(b) = hex.and_then(|h| u8::from_str_radix(h, 16).ok()) {
                out.push(b);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

fn has_scheme(dest: &str) -> bool {
    let Some(colon) = dest.find(':') else { return false };
    let scheme = &dest[..colon];
    !scheme.is_empty()
        && scheme.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
        && scheme.chars().all(|c| c.is_ascii_alphanumeric() || matches!(c, '+' | '-' | '.'))
}

/// Every broken link of the Markdown files under `root`, as `file:line: message`.
fn broken_links(root: &Path) -> Vec<String> {
    let mut files = Vec::new();
    markdown_files(root, true, &mut files);
    let mut cache: HashMap<PathBuf, HashSet<String>> = HashMap::new();
    let mut anchors_of = |path: &Path| -> HashSet<String> {
        cache.entry(path.to_path_buf()).or_insert_with(|| anchors(&fs::read_to_string(path).unwrap_or_default())).clone()
    };
    let mut broken = Vec::new();
    for file in &files {
        let Ok(text) = fs::read_to_string(file) else { continue };
        let shown = file.strip_prefix(root).unwrap_or(file).display().to_string();
        for link in links(&text) {
            let dest = link.dest.trim();
            if dest.is_empty() || has_scheme(dest) {
                continue;
            }
            let (path_part, anchor) = match dest.split_once('#') {
                Some((p, a)) => (p, Some(percent_decode(a))),
                None => (dest, None),
            };
            let path_part = path_part.split_once('?').map_or(path_part, |(p, _)| p);
            let target = if path_part.is_empty() {
                file.clone()
            } else if let Some(abs) = path_part.strip_prefix('/') {
                root.join(percent_decode(abs))
            } else {
                file.parent().unwrap().join(percent_decode(path_part))
            };
            if !target.exists() {
                broken.push(format!(
                    "{shown}:{}: `{dest}`: no file or directory {}",
                    link.line,
                    target.strip_prefix(root).unwrap_or(&target).display()
                ));
                continue;
            }
            let Some(anchor) = anchor else { continue };
            let is_md = target.is_file() && target.extension().is_some_and(|e| e.eq_ignore_ascii_case("md"));
            if is_md && !anchor.is_empty() && !anchors_of(&target).contains(&anchor) {
                let in_file = if path_part.is_empty() {
                    "this file".to_string()
                } else {
                    target.strip_prefix(root).unwrap_or(&target).display().to_string()
                };
                broken.push(format!("{shown}:{}: `{dest}`: no heading with anchor #{anchor} in {in_file}", link.line));
            }
        }
    }
    broken
}

#[test]
fn every_relative_link_in_the_markdown_files_resolves() {
    let root = root();
    let broken = broken_links(&root);
    assert!(broken.is_empty(), "{} broken link(s) in the repository's Markdown files:\n{}", broken.len(), broken.join("\n"));
}

#[test]
fn the_checker_finds_what_it_should_and_nothing_else() {
    let dir = std::env::temp_dir().join(format!("lanegame-doc-links-{}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(dir.join("docs")).unwrap();
    fs::create_dir_all(dir.join("target")).unwrap();
    fs::write(dir.join("target/ignored.md"), "[gone](nowhere.md)\n").unwrap();
    fs::write(dir.join("pic.png"), b"").unwrap();
    fs::write(
        dir.join("docs/a.md"),
        "# Doc A\n\n## The motorway mode (beyond the paper)\n\n## Choices: ranking, `core.safety`\n\n## Repeat\n\n## Repeat\n",
    )
    .unwrap();
    fs::write(
        dir.join("README.md"),
        concat!(
            "# Top\n\n",
            "Good: [a](docs/a.md), [dir](docs/), [img ![x](pic.png)](docs/a.md#doc-a),\n",
            "[mode](docs/a.md#the-motorway-mode-beyond-the-paper) and\n",
            "[choices](docs/a.md#choices-ranking-coresafety), [again](docs/a.md#repeat-1),\n",
            "[self](#top), [web](https://example.org/x), [mail](mailto:a@b.c), [`code` text](/docs/a.md).\n",
            "Ignored: `[x](missing-in-code.md)` and\n\n```\n[y](missing-in-fence.md)\n```\n\n",
            "Bad: [m](missing.md)\n",
            "and ![p](missing.png) and [h](docs/a.md#no-such) and [s](#nope) and [r](docs/a.md#repeat-2).\n\n",
            "[ref]: missing-ref.md\n",
        ),
    )
    .unwrap();
    let broken = broken_links(&dir);
    let _ = fs::remove_dir_all(&dir);
    let want = [
        ("README.md:13:", "missing.md"),
        ("README.md:14:", "missing.png"),
        ("README.md:14:", "#no-such"),
        ("README.md:14:", "#nope"),
        ("README.md:14:", "#repeat-2"),
        ("README.md:16:", "missing-ref.md"),
    ];
    assert_eq!(broken.len(), want.len(), "{broken:#?}");
    for ((at, what), got) in want.iter().zip(&broken) {
        assert!(got.starts_with(at) && got.contains(what), "expected {at} {what}, got {got}");
    }
}

#[test]
fn slugs_follow_github() {
    assert_eq!(slug("Your own network"), "your-own-network");
    assert_eq!(slug("The motorway mode (beyond the paper)"), "the-motorway-mode-beyond-the-paper");
    assert_eq!(slug("Planning: the ego's value and its ranking"), "planning-the-egos-value-and-its-ranking");
    assert_eq!(slug("Other nets (`motorway/curved`, `motorway/160`)"), "other-nets-motorwaycurved-motorway160");
    assert_eq!(slug("Sweeps beyond one machine"), "sweeps-beyond-one-machine");
    assert_eq!(slug("`core.safety.cut_in` and [a link](x.md)"), "coresafetycut_in-and-a-link");
}
