//! Where the parameters come from: `config/gaitopt_node.yaml` in the
//! standard `node_name: ros__parameters:` form, `--params-file` files and
//! `-p` overrides, applied in that order over the defaults, once at
//! start-up. Types are checked by serde (so a wrong type names its
//! parameter), then every value ([`super::check`]).

use super::{NodeParams, PARAMETER_NAMES};
use crate::args::RosArgs;
use std::path::Path;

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
            let text = std::fs::read_to_string(p).map_err(|e| ParamError::Io {
                path: p.display().to_string(),
                source: e,
            })?;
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
        assert!(!key_matches_node("/x/gaitopt", "/gaitopt"));
    }
}
