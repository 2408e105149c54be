//! The ROS 2 command-line arguments a node is started with:
//!
//! ```text
//! gaitopt_node [--ros-args [--params-file FILE] [-p NAME:=VALUE] [-r FROM:=TO]
//!                          [--log-level LEVEL] [-e ENCLAVE] [--] ]...
//! ```
//!
//! as `ros2 run` and `ros2 launch` pass them (see the ROS 2 design article
//! "ROS command line arguments"). Several `--ros-args` blocks may appear; a
//! block ends at `--` or at the next `--ros-args`. `-p` values are YAML
//! scalars, as in ROS (`-p time_limit_s:=30`, `-p structure:="s1 d s2 d"`).
//! A remap may be limited to one node: `gaitopt:__ns:=/robot`.

use std::path::PathBuf;

/// What the ROS arguments asked for.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RosArgs {
    /// `--params-file` paths, in order (later files override earlier ones).
    pub params_files: Vec<PathBuf>,
    /// `-p name:=value` overrides, value as written (a YAML scalar), in order.
    pub params: Vec<(String, String)>,
    /// `-r __node:=NAME`.
    pub node_name: Option<String>,
    /// `-r __ns:=/NS`.
    pub namespace: Option<String>,
    /// Other remaps `-r from:=to`, with an optional `node:` prefix already
    /// checked and removed.
    pub remaps: Vec<(String, String)>,
    /// `--log-level LEVEL` (or `--log-level name:=LEVEL`'s level).
    pub log_level: Option<String>,
    /// Arguments outside `--ros-args` blocks (the program's own).
    pub other: Vec<String>,
}

/// A malformed ROS argument.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RosArgsError {
    /// A flag that needs a value came last.
    #[error("`{0}` needs a value")]
    MissingValue(String),
    /// A `-p`/`-r` value without `:=`.
    #[error("`{flag} {value}`: expected NAME:=VALUE")]
    NoAssign {
        /// The flag.
        flag: String,
        /// What followed it.
        value: String,
    },
    /// An unknown flag inside `--ros-args`.
    #[error("unknown ROS argument `{0}` (known: --params-file, -p/--param, -r/--remap, --log-level, -e/--enclave, --)")]
    Unknown(String),
}

fn split_assign(flag: &str, v: &str) -> Result<(String, String), RosArgsError> {
    match v.split_once(":=") {
        Some((a, b)) if !a.is_empty() => Ok((a.to_string(), b.to_string())),
        _ => Err(RosArgsError::NoAssign {
            flag: flag.to_string(),
            value: v.to_string(),
        }),
    }
}

/// Parse the arguments after the program name. `default_node` is the node's
/// own name, against which node-prefixed remaps (`node:from:=to`) are matched.
pub fn parse_ros_args<I, S>(args: I, default_node: &str) -> Result<RosArgs, RosArgsError>
where
    I: IntoIterator<Item = S>,
    S: Into<String>,
{
    let args: Vec<String> = args.into_iter().map(Into::into).collect();
    let mut out = RosArgs::default();
    let mut i = 0;
    let mut in_ros = false;
    // node-prefixed remaps are checked after the node's own name is known
    let mut remaps: Vec<(Option<String>, String, String)> = Vec::new();
    while i < args.len() {
        let a = args[i].as_str();
        if a == "--ros-args" {
            in_ros = true;
            i += 1;
            continue;
        }
        if !in_ros {
            out.other.push(a.to_string());
            i += 1;
            continue;
        }
        let mut value = |flag: &str| -> Result<String, RosArgsError> {
            i += 1;
            args.get(i)
                .cloned()
                .ok_or_else(|| RosArgsError::MissingValue(flag.to_string()))
        };
        match a {
            "--" => in_ros = false,
            "--params-file" => out.params_files.push(PathBuf::from(value(a)?)),
            "-p" | "--param" => {
                let v = value(a)?;
                out.params.push(split_assign(a, &v)?);
            }
            "-r" | "--remap" => {
                let v = value(a)?;
                let (from, to) = split_assign(a, &v)?;
                // `node:from` limits the remap to one node; `~/x` and `/a/b`
                // never contain a single `:` before the name.
                let (node, from) = match from.split_once(':') {
                    Some((n, f)) if !n.is_empty() && !n.contains('/') => {
                        (Some(n.to_string()), f.to_string())
                    }
                    _ => (None, from),
                };
                remaps.push((node, from, to));
            }
            "--log-level" => {
                let v = value(a)?;
                let level = v.rsplit_once(":=").map(|(_, l)| l.to_string()).unwrap_or(v);
                out.log_level = Some(level);
            }
            "-e" | "--enclave" => {
                value(a)?;
            }
            "--enable-rosout-logs"
            | "--disable-rosout-logs"
            | "--enable-stdout-logs"
            | "--disable-stdout-logs"
            | "--enable-external-lib-logs"
            | "--disable-external-lib-logs" => {}
            _ => return Err(RosArgsError::Unknown(a.to_string())),
        }
        i += 1;
    }
    // `__node` first, so that `newname:__ns:=` after `-r __node:=newname` applies
    for (node, from, to) in &remaps {
        if node.is_none() && (from == "__node" || from == "__name") {
            out.node_name = Some(to.clone());
        }
    }
    let me = out
        .node_name
        .clone()
        .unwrap_or_else(|| default_node.to_string());
    for (node, from, to) in remaps {
        if node
            .as_deref()
            .is_some_and(|n| n != me && n != default_node)
        {
            continue;
        }
        match from.as_str() {
            "__node" | "__name" => out.node_name = Some(to),
            "__ns" => out.namespace = Some(to),
            _ => out.remaps.push((from, to)),
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn typical_launch_line() {
        let a = parse_ros_args(
            [
                "--ros-args",
                "--params-file",
                "/tmp/p.yaml",
                "-p",
                "time_limit_s:=30",
                "--param",
                "structure:=s1 d s2 d",
                "-r",
                "__ns:=/robot",
                "-r",
                "__node:=planner",
                "-r",
                "reference_trajectory:=ref",
                "--log-level",
                "debug",
            ],
            "gaitopt",
        )
        .unwrap();
        assert_eq!(a.params_files, vec![PathBuf::from("/tmp/p.yaml")]);
        assert_eq!(
            a.params,
            vec![
                ("time_limit_s".into(), "30".into()),
                ("structure".into(), "s1 d s2 d".into())
            ]
        );
        assert_eq!(a.namespace.as_deref(), Some("/robot"));
        assert_eq!(a.node_name.as_deref(), Some("planner"));
        assert_eq!(
            a.remaps,
            vec![("reference_trajectory".into(), "ref".into())]
        );
        assert_eq!(a.log_level.as_deref(), Some("debug"));
        assert!(a.other.is_empty());
    }

    #[test]
    fn blocks_node_prefixes_and_errors() {
        let a = parse_ros_args(
            [
                "mine",
                "--ros-args",
                "-r",
                "other:__ns:=/x",
                "-r",
                "gaitopt:__ns:=/y",
                "--",
                "tail",
                "--ros-args",
                "-p",
                "a:=1",
            ],
            "gaitopt",
        )
        .unwrap();
        assert_eq!(a.namespace.as_deref(), Some("/y"));
        assert_eq!(a.other, vec!["mine".to_string(), "tail".to_string()]);
        assert_eq!(a.params, vec![("a".into(), "1".into())]);
        assert_eq!(
            parse_ros_args(["--ros-args", "-p"], "n").unwrap_err(),
            RosArgsError::MissingValue("-p".into())
        );
        assert!(matches!(
            parse_ros_args(["--ros-args", "-p", "novalue"], "n").unwrap_err(),
            RosArgsError::NoAssign { .. }
        ));
        assert!(matches!(
            parse_ros_args(["--ros-args", "--bogus"], "n").unwrap_err(),
            RosArgsError::Unknown(_)
        ));
        assert_eq!(
            parse_ros_args(Vec::<String>::new(), "n").unwrap(),
            RosArgs::default()
        );
    }
}
