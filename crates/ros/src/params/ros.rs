//! The parameters as ROS parameters: declared on the node (so that
//! `ros2 param list /gaitopt` shows them), reported by `get_parameters`, and
//! read-only: they are read once, at start-up, so `set_parameters` refuses
//! every change with the reason rather than report a success that changes
//! nothing.

use super::NodeParams;
use ros2_client::ParameterValue;
use std::collections::BTreeMap;

/// The parameters as ROS parameter values, in declaration order (see
/// [`refuse_parameter_change`] for why they cannot be set).
pub fn parameter_values(p: &NodeParams) -> Vec<(&'static str, ParameterValue)> {
    p.ros_values()
}

/// The `set_parameters` answer: every change is refused, naming the
/// parameter and why; a set to the current value (as at start-up) is accepted.
pub fn refuse_parameter_change(
    declared: &BTreeMap<&'static str, ParameterValue>,
    name: &str,
    value: &ParameterValue,
) -> Result<(), String> {
    match declared.get(name) {
        Some(v) if v == value => Ok(()),
        Some(_) => Err(format!(
            "parameter `{name}` is read-only: gaitopt_node reads its parameters once at start-up; restart it with `-p {name}:=VALUE`"
        )),
        None => Err(format!(
            "unknown parameter `{name}`: gaitopt_node has no such parameter (and its parameters are read-only)"
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_parameter_is_declared_and_read_only() {
        let p = NodeParams::default();
        let values = parameter_values(&p);
        let names: Vec<&str> = values.iter().map(|(n, _)| *n).collect();
        assert_eq!(names, super::super::PARAMETER_NAMES);
        assert!(values.contains(&("time_limit_s", ParameterValue::Double(300.0))));
        assert!(values.contains(&("max_jobs", ParameterValue::Integer(48))));
        assert!(values.contains(&(
            "library_stride",
            ParameterValue::DoubleArray(vec![2.5, 0.6])
        )));
        let declared: BTreeMap<_, _> = values.into_iter().collect();
        let now = ParameterValue::Double(300.0);
        assert!(refuse_parameter_change(&declared, "time_limit_s", &now).is_ok());
        let e = refuse_parameter_change(&declared, "time_limit_s", &ParameterValue::Double(5.0))
            .unwrap_err();
        assert!(e.contains("`time_limit_s` is read-only"), "{e}");
        let e = refuse_parameter_change(&declared, "bogus", &now).unwrap_err();
        assert!(e.contains("unknown parameter `bogus`"), "{e}");
    }
}
