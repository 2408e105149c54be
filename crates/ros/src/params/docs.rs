//! The parameter reference, generated from the declaration: the shipped
//! `config/gaitopt_node.yaml` ([`params_yaml`]) and Markdown tables
//! ([`markdown_reference`], and [`update_markdown_blocks`] for the book's
//! tables). `gaitopt_node --print-params-yaml` and `--print-params-markdown`
//! print them; the tests here fail when the shipped files differ from the
//! declaration (run them with `GAITOPT_BLESS=1` to rewrite the files).

use super::{ParamInfo, Section, PARAMETERS};
use ros2_client::ParameterValue;

/// The opening marker of a generated table in Markdown, followed by the
/// section keys (`problem serving limits robot`) and ` -->`.
pub const MARKDOWN_BEGIN: &str = "<!-- parameters:";

/// The closing marker of a generated table in Markdown.
pub const MARKDOWN_END: &str = "<!-- /parameters -->";

/// A value as YAML writes it (and as the docs show a default).
fn value_text(v: &ParameterValue) -> String {
    let list = |items: Vec<String>| format!("[{}]", items.join(", "));
    match v {
        ParameterValue::NotSet => "~".into(),
        ParameterValue::Boolean(b) => b.to_string(),
        ParameterValue::Integer(i) => i.to_string(),
        ParameterValue::Double(x) => format!("{x:?}"),
        ParameterValue::String(s) => yaml_string(s),
        ParameterValue::ByteArray(a) => list(a.iter().map(u8::to_string).collect()),
        ParameterValue::BooleanArray(a) => list(a.iter().map(bool::to_string).collect()),
        ParameterValue::IntegerArray(a) => list(a.iter().map(i64::to_string).collect()),
        ParameterValue::DoubleArray(a) => list(a.iter().map(|x| format!("{x:?}")).collect()),
        ParameterValue::StringArray(a) => list(a.iter().map(|s| yaml_string(s)).collect()),
    }
}

/// `s` plain when YAML reads it back as the same string, else quoted.
fn yaml_string(s: &str) -> String {
    let plain = !s.is_empty()
        && !s.contains('#')
        && serde_yaml::from_str::<serde_yaml::Value>(s).is_ok_and(|v| v.as_str() == Some(s));
    if plain {
        s.to_string()
    } else {
        serde_json::to_string(s).unwrap_or_else(|_| format!("{s:?}"))
    }
}

/// The ROS parameter type of a value.
fn type_name(v: &ParameterValue) -> &'static str {
    match v {
        ParameterValue::NotSet => "not set",
        ParameterValue::Boolean(_) => "bool",
        ParameterValue::Integer(_) => "integer",
        ParameterValue::Double(_) => "double",
        ParameterValue::String(_) => "string",
        ParameterValue::ByteArray(_) => "byte[]",
        ParameterValue::BooleanArray(_) => "bool[]",
        ParameterValue::IntegerArray(_) => "integer[]",
        ParameterValue::DoubleArray(_) => "double[]",
        ParameterValue::StringArray(_) => "string[]",
    }
}

/// The words of `text`, a `code span` or a numeric range such as
/// `(0, 100]` kept in one piece so that a wrapped line never splits it.
fn words(text: &str) -> Vec<String> {
    let open = |w: &str| {
        let range = w.starts_with(['[', '('])
            && w[1..].starts_with(|c: char| c.is_ascii_digit() || c == '-')
            && !w.ends_with([']', ')'])
            && !w.contains([']', ')']);
        w.matches('`').count() % 2 == 1 || range
    };
    let mut out: Vec<String> = Vec::new();
    let mut joining = false;
    for w in text.split_whitespace() {
        match out.last_mut() {
            Some(last) if joining => {
                last.push(' ');
                last.push_str(w);
            }
            _ => out.push(w.to_string()),
        }
        joining = out.last().is_some_and(|l| open(l));
    }
    out
}

/// `text` as comment lines of at most about 78 columns, each `indent# …`.
fn comment(text: &str, indent: &str) -> String {
    let mut out = String::new();
    let mut line = String::new();
    for word in words(text) {
        let word = word.as_str();
        let width = |s: &str| s.chars().count();
        if !line.is_empty() && width(indent) + 2 + width(&line) + 1 + width(word) > 78 {
            out.push_str(&format!("{indent}# {line}\n"));
            line.clear();
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
    }
    if !line.is_empty() {
        out.push_str(&format!("{indent}# {line}\n"));
    }
    out
}

/// A parameter's documentation with its range, as one paragraph.
fn doc_with_range(p: &ParamInfo) -> String {
    match &p.range {
        Some(r) => format!("{} Range: {}.", p.doc_text(), r.describe()),
        None => p.doc_text(),
    }
}

/// The shipped params file, `config/gaitopt_node.yaml`: every parameter at
/// its default, documented, for the node named `gaitopt`.
pub fn params_yaml() -> String {
    let mut y = String::from(
        "# Parameters of gaitopt_node (ROS 2 params-file form), every one at its\n\
         # default. Generated from crates/ros/src/params/table.rs; do not edit:\n\
         #   gaitopt_node --print-params-yaml > config/gaitopt_node.yaml\n\
         # Start the node with\n\
         #   gaitopt_node --ros-args --params-file config/gaitopt_node.yaml [-p name:=value]\n\
         gaitopt:\n  ros__parameters:\n",
    );
    for section in Section::ALL {
        y.push('\n');
        y.push_str(&comment(
            &format!("== {}. {}", section.title(), section.about()),
            "    ",
        ));
        for p in PARAMETERS.iter().filter(|p| p.section == section) {
            y.push('\n');
            y.push_str(&comment(&doc_with_range(p), "    "));
            y.push_str(&format!("    {}: {}\n", p.name, value_text(&p.default)));
        }
    }
    y
}

/// A Markdown table of the parameters of `sections`: name, type, default,
/// range and meaning.
pub fn markdown_table(sections: &[Section]) -> String {
    let cell = |s: &str| s.replace('|', "\\|");
    let mut t =
        String::from("| parameter | type | default | range | meaning |\n|---|---|---|---|---|\n");
    for p in PARAMETERS.iter().filter(|p| sections.contains(&p.section)) {
        t.push_str(&format!(
            "| `{}` | {} | `{}` | {} | {} |\n",
            p.name,
            type_name(&p.default),
            cell(&value_text(&p.default)),
            cell(&p.range.map(|r| r.describe()).unwrap_or_default()),
            cell(&p.doc_text())
        ));
    }
    t
}

/// The whole parameter reference in Markdown: a heading, a sentence and a
/// table per section.
pub fn markdown_reference() -> String {
    let mut m = String::from("# gaitopt_node parameters\n");
    for section in Section::ALL {
        m.push_str(&format!(
            "\n## {}\n\n{}\n\n{}",
            section.title(),
            section.about(),
            markdown_table(&[section])
        ));
    }
    m
}

/// `text` with every generated block (`<!-- parameters: problem serving -->`
/// … `<!-- /parameters -->`) replaced by the table of its sections; an error
/// names a marker without its end or an unknown section.
pub fn update_markdown_blocks(text: &str) -> Result<String, String> {
    let mut out = String::new();
    let mut rest = text;
    while let Some(at) = rest.find(MARKDOWN_BEGIN) {
        let (before, from) = rest.split_at(at);
        out.push_str(before);
        let close = from
            .find("-->")
            .ok_or_else(|| format!("`{MARKDOWN_BEGIN}` without `-->`"))?;
        let keys = &from[MARKDOWN_BEGIN.len()..close];
        let sections = keys
            .split_whitespace()
            .map(|k| {
                Section::ALL
                    .into_iter()
                    .find(|s| s.key() == k)
                    .ok_or_else(|| format!("unknown parameter section `{k}` in `{keys}`"))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let end = from[close..]
            .find(MARKDOWN_END)
            .map(|e| close + e)
            .ok_or_else(|| format!("`{MARKDOWN_BEGIN}{keys}-->` without `{MARKDOWN_END}`"))?;
        out.push_str(&from[..close + 3]);
        out.push('\n');
        out.push_str(&markdown_table(&sections));
        out.push_str(MARKDOWN_END);
        rest = &from[end + MARKDOWN_END.len()..];
    }
    out.push_str(rest);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{NodeParams, PARAMETER_NAMES};
    use std::path::{Path, PathBuf};

    fn repo_file(path: &str) -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../..")
            .join(path)
    }

    /// `generated` must be the content of `path`; with `GAITOPT_BLESS=1`
    /// the file is rewritten instead.
    fn assert_file(path: &str, generated: &str, how: &str) {
        let file = repo_file(path);
        if std::env::var_os("GAITOPT_BLESS").is_some() {
            std::fs::write(&file, generated).unwrap();
            return;
        }
        let shipped = std::fs::read_to_string(&file).unwrap();
        assert!(
            shipped == generated,
            "{path} is not what the parameter table generates; {how}, or run \
             `GAITOPT_BLESS=1 cargo test -p gaitopt-ros params::docs` to rewrite it"
        );
    }

    #[test]
    fn shipped_yaml_is_the_defaults() {
        let path = repo_file("config/gaitopt_node.yaml");
        let (p, warnings) = NodeParams::from_file(&path, "/gaitopt").unwrap();
        assert!(warnings.is_empty(), "{warnings:?}");
        assert_eq!(p, NodeParams::default());
    }

    #[test]
    fn shipped_yaml_is_generated_from_the_table() {
        let generated = params_yaml();
        // it is a params file of every parameter at its default
        let values = crate::params::params_from_yaml(&generated, "/gaitopt", "generated").unwrap();
        let names: Vec<&str> = values.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, PARAMETER_NAMES);
        let (p, _) = NodeParams::from_values(values).unwrap();
        assert_eq!(p, NodeParams::default());
        assert_file(
            "config/gaitopt_node.yaml",
            &generated,
            "regenerate it with `gaitopt_node --print-params-yaml > config/gaitopt_node.yaml`",
        );
    }

    /// The book's chapters that hold the generated parameter tables.
    const DOCUMENTED_IN: [&str; 2] = ["docs/src/robots/node.md", "docs/src/robots/setpoints.md"];

    #[test]
    fn book_tables_are_generated_from_the_table() {
        let mut all = String::new();
        for path in DOCUMENTED_IN {
            let text = std::fs::read_to_string(repo_file(path)).unwrap();
            let updated = update_markdown_blocks(&text).unwrap();
            all.push_str(&updated);
            assert_file(
                path,
                &updated,
                "paste `gaitopt_node --print-params-markdown`'s tables into its blocks",
            );
        }
        // every parameter is in one of the book's tables
        for name in PARAMETER_NAMES {
            assert!(
                all.contains(&format!("| `{name}` |")),
                "the book documents no parameter `{name}`: add its section to a \
                 `{MARKDOWN_BEGIN} … -->` block in {DOCUMENTED_IN:?}"
            );
        }
    }

    #[test]
    fn docs_show_defaults_types_and_ranges() {
        let t = markdown_table(&Section::ALL);
        assert!(t.contains("| `time_limit_s` | double | `300.0` | [0.1, 86400] s, or 0 for none |"));
        assert!(t.contains("| `max_request_bytes` | integer | `65536` | [1024, 16777216] |"));
        assert!(t.contains("| `options` | string | `\"\"` |  |"));
        assert!(t.contains("| `library_stride` | double[] | `[2.5, 0.6]` |"));
        assert!(t.contains("| `shm_service` | string | `gaitopt/optimal_gait` |"));
        assert_eq!(t.lines().count(), 2 + PARAMETER_NAMES.len());
        let y = params_yaml();
        assert!(y.contains("\n    leg_length_m: 0.0\n"));
        assert!(y.lines().all(|l| l.chars().count() <= 90), "{y}");
        let m = markdown_reference();
        assert_eq!(m.matches("\n## ").count(), Section::ALL.len());
        // a block is replaced; text around it is kept
        let doc = format!("a\n{MARKDOWN_BEGIN} limits -->\nold\n{MARKDOWN_END}\nb\n");
        let new = update_markdown_blocks(&doc).unwrap();
        assert!(new.starts_with("a\n") && new.ends_with(&format!("{MARKDOWN_END}\nb\n")));
        assert!(new.contains("| `max_jobs` |") && !new.contains("old"));
        assert!(update_markdown_blocks(&format!("{MARKDOWN_BEGIN} nope -->")).is_err());
    }
}
