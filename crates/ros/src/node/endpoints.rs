//! The names of the node's endpoints: `~/x` private names of the node in its
//! namespace, after `-r from:=to` remaps, and their ros2-client [`Name`]s.

use super::error::NodeError;
use ros2_client::Name;

/// Resolved names of the node's endpoints.
#[derive(Debug, Clone, PartialEq)]
pub struct Endpoints {
    /// Fully qualified node name, e.g. `/gaitopt`.
    pub node: String,
    /// The service, e.g. `/gaitopt/optimize_gait`.
    pub service: String,
    /// The action, e.g. `/gaitopt/optimize_gait_action`.
    pub action: String,
    /// The latched gait topic.
    pub reference_trajectory: String,
    /// The latched knee joint trajectory topic.
    pub knee_joint_trajectory: String,
    /// The setpoint stream, `~/setpoint`.
    pub setpoint: String,
    /// The speed command, `~/cmd_vel`.
    pub cmd_vel: String,
    /// The library service, `~/load_library`.
    pub load_library: String,
    /// The diagnostics topic, `/diagnostics` (remappable as `/diagnostics:=…`).
    pub diagnostics: String,
}

impl Endpoints {
    /// Private names `~/x` of node `name` in `namespace`, after `remaps`.
    pub fn resolve(namespace: &str, name: &str, remaps: &[(String, String)]) -> Self {
        let ns = namespace.trim_end_matches('/');
        let node = format!("{ns}/{name}");
        let private = |base: &str| {
            let full = format!("{node}/{base}");
            for (from, to) in remaps {
                if *from == full || *from == format!("~/{base}") || *from == base {
                    return if to.starts_with('/') {
                        to.clone()
                    } else if let Some(rest) = to.strip_prefix("~/") {
                        format!("{node}/{rest}")
                    } else {
                        format!("{ns}/{to}")
                    };
                }
            }
            full
        };
        let global = |full: &str| {
            remaps
                .iter()
                .find(|(from, _)| from == full || from.as_str() == full.trim_start_matches('/'))
                .map(|(_, to)| {
                    if to.starts_with('/') {
                        to.clone()
                    } else {
                        format!("{ns}/{to}")
                    }
                })
                .unwrap_or_else(|| full.to_string())
        };
        Endpoints {
            setpoint: private("setpoint"),
            cmd_vel: private("cmd_vel"),
            load_library: private("load_library"),
            diagnostics: global("/diagnostics"),
            service: private("optimize_gait"),
            action: private("optimize_gait_action"),
            reference_trajectory: private("reference_trajectory"),
            knee_joint_trajectory: private("knee_joint_trajectory"),
            node,
        }
    }
}

/// The ros2-client name of the absolute name `full` (`/a/b/c` → namespace
/// `/a/b`, base `c`).
pub(super) fn ros_name(full: &str) -> Result<Name, NodeError> {
    let err = |m: String| NodeError::Name {
        name: full.to_string(),
        message: m,
    };
    let (ns, base) = full
        .rsplit_once('/')
        .ok_or_else(|| err("not absolute".into()))?;
    Name::new(if ns.is_empty() { "/" } else { ns }, base).map_err(|e| err(format!("{e:?}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn endpoint_names_follow_namespace_node_and_remaps() {
        let e = Endpoints::resolve("/", "gaitopt", &[]);
        assert_eq!(e.service, "/gaitopt/optimize_gait");
        assert_eq!(e.action, "/gaitopt/optimize_gait_action");
        assert_eq!(e.reference_trajectory, "/gaitopt/reference_trajectory");
        let e = Endpoints::resolve(
            "/robot",
            "planner",
            &[("reference_trajectory".into(), "/ref".into())],
        );
        assert_eq!(e.node, "/robot/planner");
        assert_eq!(
            e.knee_joint_trajectory,
            "/robot/planner/knee_joint_trajectory"
        );
        assert_eq!(e.reference_trajectory, "/ref");
        assert!(ros_name(&e.service).is_ok());
        // the robot's endpoints: private names, and the global /diagnostics
        let e = Endpoints::resolve(
            "/robot",
            "gaitopt",
            &[
                ("cmd_vel".into(), "/cmd_vel".into()),
                ("/diagnostics".into(), "/robot/diag".into()),
            ],
        );
        assert_eq!(e.setpoint, "/robot/gaitopt/setpoint");
        assert_eq!(e.load_library, "/robot/gaitopt/load_library");
        assert_eq!(e.cmd_vel, "/cmd_vel");
        assert_eq!(e.diagnostics, "/robot/diag");
        assert_eq!(
            Endpoints::resolve("/", "gaitopt", &[]).diagnostics,
            "/diagnostics"
        );
    }
}
