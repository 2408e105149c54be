//! Where the parameters come from: `config/gaitopt_node.yaml` in the
//! standard `node_name: ros__parameters:` form, `--params-file` files and
//! `-p` overrides, applied in that order over the defaults, once at
//! start-up. Types are checked by serde (so a wrong type names its
//! parameter), then every value ([`super::check`]).

use super::{NodeParams, PARAMETER_NAMES};
use crate::args::RosArgs;
use std::path::Path;

/// Largest params file, in bytes: the node's own has a few kB.
pub const MAX_PARAMS_FILE_BYTES: u64 = 1 << 20;

/// Deepest nesting of a params file (mappings, sequences, flow brackets):
/// the node's parameters are two levels under `node: ros__parameters:`.
pub const MAX_PARAMS_FILE_DEPTH: usize = 32;

/// The nesting depth of YAML `text`, estimated before parsing and never
/// below the true depth: the indentation levels open on each line, plus
/// the `- ` and `key:` markers that open a level on the same line, plus
/// open flow brackets outside quotes. A file of 100,000 nested brackets
/// would otherwise keep the parser busy for minutes.
fn yaml_depth(text: &str) -> usize {
    let mut indents: Vec<usize> = Vec::new();
    let mut flow = 0usize;
    let mut deepest = 0usize;
    for line in text.lines() {
        let body = line.trim_start_matches(' ');
        let indent = line.len() - body.len();
        let content = body.trim_end();
        if content.is_empty() || content.starts_with('#') {
            continue;
        }
        if flow == 0 {
            while indents.last().is_some_and(|&i| i >= indent) {
                indents.pop();
            }
            indents.push(indent);
        }
        // `- - - x` opens a sequence per dash on one line
        let mut rest = content;
        let mut inline = 0;
        while let Some(r) = rest
            .strip_prefix("- ")
            .or_else(|| rest.strip_prefix('-').filter(|r| r.is_empty()))
        {
            inline += 1;
            rest = r.trim_start();
        }
        let (mut quote, mut line_flow_max) = (None, flow);
        for c in rest.chars() {
            match (quote, c) {
                (Some(q), c) if c == q => quote = None,
                (Some(_), _) => {}
                (None, '"' | '\'') => quote = Some(c),
                (None, '#') => break,
                (None, '[' | '{') => {
                    flow += 1;
                    line_flow_max = line_flow_max.max(flow);
                }
                (None, ']' | '}') => flow = flow.saturating_sub(1),
                _ => {}
            }
        }
        deepest = deepest.max(indents.len() + inline + line_flow_max);
    }
    deepest
}

/// A parameter file or value that could not be used.
#[derive(Debug, thiserror::Error)]
pub enum ParamError {
    /// The file could not be read.
    #[error("cannot read parameter file `{path}`: {source}")]
    Io {
        /// The path.
        path: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// The file is not YAML of the `node: ros__parameters:` form.
    #[error("parameter file `{path}`: {message}")]
    File {
        /// The path.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// A parameter has the wrong type or an impossible value.
    #[error("parameter `{name}`: {message}")]
    Value {
        /// The parameter.
        name: String,
        /// What is wrong.
        message: String,
    },
}

fn flatten(prefix: &str, v: &serde_yaml::Value, out: &mut Vec<(String, serde_yaml::Value)>) {
    match v {
        serde_yaml::Value::Mapping(m) => {
            for (k, v) in m {
                let k = match k {
                    serde_yaml::Value::String(s) => s.clone(),
                    other => serde_yaml::to_string(other)
                        .unwrap_or_default()
                        .trim()
                        .to_string(),
                };
                let name = if prefix.is_empty() {
                    k
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&name, v, out);
            }
        }
        other => out.push((prefix.to_string(), other.clone())),
    }
}

/// Whether a params-file key (`/**`, `gaitopt`, `/ns/gaitopt`, `/**/gaitopt`)
/// addresses the node `full_name` (`/ns/name`).
pub fn key_matches_node(key: &str, full_name: &str) -> bool {
    let key = key.trim();
    let base = full_name.rsplit('/').next().unwrap_or(full_name);
    key == "/**"
        || key == "**"
        || key == base
        || key == full_name
        || key.trim_start_matches('/') == full_name.trim_start_matches('/')
        || key
            .strip_prefix("/**/")
            .is_some_and(|rest| rest == base || full_name.ends_with(&format!("/{rest}")))
}

/// The parameters of node `full_name` in the YAML text of a params file,
/// flattened (`a: {b: 1}` → `a.b`), in file order.
pub fn params_from_yaml(
    text: &str,
    full_name: &str,
    origin: &str,
) -> Result<Vec<(String, serde_yaml::Value)>, ParamError> {
    let file_err = |message: String| ParamError::File {
        path: origin.to_string(),
        message,
    };
    let depth = yaml_depth(text);
    if depth > MAX_PARAMS_FILE_DEPTH {
        return Err(file_err(format!(
            "nested {depth} levels deep, more than {MAX_PARAMS_FILE_DEPTH}: not a params file"
        )));
    }
    let doc: serde_yaml::Value = serde_yaml::from_str(text).map_err(|e| file_err(e.to_string()))?;
    let mut out = Vec::new();
    let serde_yaml::Value::Mapping(top) = doc else {
        if doc.is_null() {
            return Ok(out);
        }
        return Err(file_err(
            "expected a mapping `node_name: {ros__parameters: {...}}`".into(),
        ));
    };
    for (k, v) in &top {
        let Some(key) = k.as_str() else { continue };
        if !key_matches_node(key, full_name) {
            continue;
        }
        let Some(params) = v.get("ros__parameters") else {
            return Err(file_err(format!(
                "section `{key}` has no `ros__parameters` mapping"
            )));
        };
        flatten("", params, &mut out);
    }
    Ok(out)
}

impl NodeParams {
    /// Resolve the parameters: defaults, then every `--params-file` in order,
    /// then every `-p`. Unknown names are returned as warnings (ROS ignores
    /// undeclared parameters too), wrong types are errors.
    pub fn resolve(args: &RosArgs, full_name: &str) -> Result<(Self, Vec<String>), ParamError> {
        let mut values: Vec<(String, serde_yaml::Value)> = Vec::new();
        for p in &args.params_files {
            let text = read_capped(p)?;
            values.extend(params_from_yaml(
                &text,
                full_name,
                &p.display().to_string(),
            )?);
        }
        for (name, raw) in &args.params {
            // ROS parses `-p` values as YAML scalars
            let v: serde_yaml::Value = serde_yaml::from_str(raw)
                .unwrap_or_else(|_| serde_yaml::Value::String(raw.clone()));
            values.push((name.clone(), v));
        }
        Self::from_values(values)
    }

    /// Build from (name, value) pairs applied in order over the defaults.
    pub fn from_values(
        values: Vec<(String, serde_yaml::Value)>,
    ) -> Result<(Self, Vec<String>), ParamError> {
        let mut warnings = Vec::new();
        let mut map = match serde_yaml::to_value(NodeParams::default()) {
            Ok(serde_yaml::Value::Mapping(m)) => m,
            _ => serde_yaml::Mapping::new(),
        };
        for (name, v) in values {
            if !PARAMETER_NAMES.contains(&name.as_str()) {
                warnings.push(format!(
                    "ignoring unknown parameter `{name}` (known: {})",
                    PARAMETER_NAMES.join(", ")
                ));
                continue;
            }
            // check the type of each value on its own, so the error names it
            let mut one = serde_yaml::Mapping::new();
            one.insert(serde_yaml::Value::String(name.clone()), v.clone());
            if let Err(e) = serde_yaml::from_value::<NodeParams>(serde_yaml::Value::Mapping(one)) {
                return Err(ParamError::Value {
                    name,
                    message: format!("{} ({})", e, yaml_inline(&v)),
                });
            }
            map.insert(serde_yaml::Value::String(name), v);
        }
        let p: NodeParams =
            serde_yaml::from_value(serde_yaml::Value::Mapping(map)).map_err(|e| {
                ParamError::Value {
                    name: "?".into(),
                    message: e.to_string(),
                }
            })?;
        p.check()?;
        warnings.extend(p.setpoint_warnings());
        Ok((p, warnings))
    }

    /// Load a params file alone (for tools and tests).
    pub fn from_file(path: &Path, full_name: &str) -> Result<(Self, Vec<String>), ParamError> {
        let args = RosArgs {
            params_files: vec![path.to_path_buf()],
            ..RosArgs::default()
        };
        Self::resolve(&args, full_name)
    }
}

/// The text of params file `p`, refused above [`MAX_PARAMS_FILE_BYTES`]
/// (by its size before reading, and by what is read).
fn read_capped(p: &Path) -> Result<String, ParamError> {
    use std::io::Read;
    let io = |e: std::io::Error| ParamError::Io {
        path: p.display().to_string(),
        source: e,
    };
    let too_big = || ParamError::File {
        path: p.display().to_string(),
        message: format!("larger than {MAX_PARAMS_FILE_BYTES} bytes: not a params file"),
    };
    let f = std::fs::File::open(p).map_err(io)?;
    if f.metadata().map_err(io)?.len() > MAX_PARAMS_FILE_BYTES {
        return Err(too_big());
    }
    let mut text = String::new();
    f.take(MAX_PARAMS_FILE_BYTES + 1)
        .read_to_string(&mut text)
        .map_err(io)?;
    if text.len() as u64 > MAX_PARAMS_FILE_BYTES {
        return Err(too_big());
    }
    Ok(text)
}

fn yaml_inline(v: &serde_yaml::Value) -> String {
    serde_yaml::to_string(v)
        .unwrap_or_default()
        .trim()
        .to_string()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::args::parse_ros_args;

    #[test]
    fn files_then_overrides_and_section_matching() {
        let dir = std::env::temp_dir().join(format!("gaitopt-params-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("p.yaml");
        std::fs::write(
            &f,
            "/**:\n  ros__parameters:\n    intervals: 100\nother:\n  ros__parameters:\n    intervals: 7\n/robot/planner:\n  ros__parameters:\n    starts: 5\n    time_limit_s: 10\n",
        )
        .unwrap();
        let args = parse_ros_args(
            [
                "--ros-args",
                "--params-file",
                f.to_str().unwrap(),
                "-p",
                "starts:=6",
                "-p",
                "structure:=s1 d s2 d",
                "-p",
                "bogus:=1",
            ],
            "gaitopt",
        )
        .unwrap();
        let (p, warnings) = NodeParams::resolve(&args, "/robot/planner").unwrap();
        assert_eq!(p.intervals, 100);
        assert_eq!(p.starts, 6);
        assert_eq!(p.time_limit_s, 10.0);
        assert_eq!(p.structure, "s1 d s2 d");
        assert_eq!(warnings.len(), 1);
        assert!(warnings[0].contains("bogus"));
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn bad_values_are_named() {
        let e = NodeParams::from_values(vec![("intervals".into(), "many".into())])
            .unwrap_err()
            .to_string();
        assert!(e.contains("intervals"), "{e}");
        let e = NodeParams::from_values(vec![(
            "max_concurrent_solves".into(),
            serde_yaml::Value::from(0),
        )])
        .unwrap_err()
        .to_string();
        assert!(e.contains("max_concurrent_solves"), "{e}");
        let e = NodeParams::from_values(vec![("options".into(), "b1 = = 2".into())])
            .unwrap_err()
            .to_string();
        assert!(e.contains("options"), "{e}");
        assert!(key_matches_node("/**/gaitopt", "/a/b/gaitopt"));
        // deep nesting is refused before parsing, ordinary files pass
        let deep = format!("/**:\n  ros__parameters:\n    x: {}", "[".repeat(100_000));
        let e = params_from_yaml(&deep, "/gaitopt", "deep.yaml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("deep.yaml") && e.contains("levels deep"), "{e}");
        let dashes = format!("/**:\n  ros__parameters:\n    x:\n{}1\n", "- ".repeat(100));
        assert!(params_from_yaml(&dashes, "/gaitopt", "d.yaml").is_err());
        let ok =
            "/**:\n  ros__parameters:\n    library_stride: [2.5, 0.6]\n    x: {a: [1, {b: 2}]}\n";
        assert!(yaml_depth(ok) < 8, "{}", yaml_depth(ok));
        assert!(params_from_yaml(ok, "/gaitopt", "ok.yaml").is_ok());
        assert!(!key_matches_node("/x/gaitopt", "/gaitopt"));
    }
}
