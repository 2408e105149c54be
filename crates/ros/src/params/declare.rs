//! How a parameter is declared: the [`declare_parameters!`] macro that
//! [`super::table`] invokes once, the [`ParamType`]s a parameter may have,
//! and the [`ParamInfo`] descriptors that the docs are generated from.

use super::range::{IntRange, NumRange, Range};
use ros2_client::ParameterValue;

/// The groups of parameters, in the order of the docs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Section {
    /// Defaults of unset request fields.
    Problem,
    /// How requests are served.
    Serving,
    /// Per-request work limits.
    Limits,
    /// The robot and its setpoint stream.
    Robot,
}

impl Section {
    /// Every section, in the order of the docs.
    pub const ALL: [Section; 4] = [
        Section::Problem,
        Section::Serving,
        Section::Limits,
        Section::Robot,
    ];

    /// The section's name in the docs' markers, e.g. `problem`.
    pub fn key(self) -> &'static str {
        match self {
            Section::Problem => "problem",
            Section::Serving => "serving",
            Section::Limits => "limits",
            Section::Robot => "robot",
        }
    }

    /// The section's heading.
    pub fn title(self) -> &'static str {
        match self {
            Section::Problem => "Problem defaults",
            Section::Serving => "Serving",
            Section::Limits => "Limits per request",
            Section::Robot => "The robot and its setpoint stream",
        }
    }

    /// What the section's parameters have in common.
    pub fn about(self) -> &'static str {
        match self {
            Section::Problem => {
                "Defaults of requests whose typed field is unset (`\"\"` or 0). \
                 All problem quantities are non-dimensional (leg length, body mass, g = 1)."
            }
            Section::Serving => "How requests are served.",
            Section::Limits => {
                "A request over a limit is answered `invalid_request` naming the limit and its \
                 parameter. The defaults are sized for a 2-core robot computer."
            }
            Section::Robot => {
                "Without a robot (`leg_length_m` and `body_mass_kg` 0) every output stays \
                 non-dimensional and there is no setpoint stream; a library source or \
                 `publish_setpoint_shm` without one is a start-up warning."
            }
        }
    }
}

/// One parameter, as the docs describe it.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamInfo {
    /// The name, as the YAML and `-p` spell it.
    pub name: &'static str,
    /// Its group.
    pub section: Section,
    /// Its documentation, one line per `///` line (Markdown).
    pub doc: &'static [&'static str],
    /// Its default, as `get_parameters` reports it.
    pub default: ParameterValue,
    /// The range checked at start-up, if it has one of its own.
    pub range: Option<Range>,
}

impl ParamInfo {
    /// The documentation as one paragraph.
    pub fn doc_text(&self) -> String {
        self.doc
            .iter()
            .map(|l| l.trim())
            .collect::<Vec<_>>()
            .join(" ")
    }
}

/// A Rust type a parameter may have: its ROS parameter value, and the kind
/// of range it may be given (checked by the compiler: an integer range on a
/// real parameter does not build).
pub trait ParamType {
    /// The kind of range of this type.
    type Range: Copy + Into<Range>;
    /// The value as `get_parameters` reports it.
    fn to_ros(&self) -> ParameterValue;
    /// `Err(message)` unless the value is in `range`.
    fn check(&self, range: Self::Range) -> Result<(), String>;
}

/// The range of a type that has none (strings, booleans, lists, the seed).
#[derive(Debug, Clone, Copy)]
pub enum NoRange {}

impl From<NoRange> for Range {
    fn from(r: NoRange) -> Self {
        match r {}
    }
}

impl ParamType for u32 {
    type Range = IntRange;
    fn to_ros(&self) -> ParameterValue {
        ParameterValue::Integer((*self).into())
    }
    fn check(&self, range: IntRange) -> Result<(), String> {
        range.check(*self)
    }
}

impl ParamType for u64 {
    type Range = NoRange;
    fn to_ros(&self) -> ParameterValue {
        ParameterValue::Integer(i64::try_from(*self).unwrap_or(i64::MAX))
    }
    fn check(&self, range: NoRange) -> Result<(), String> {
        match range {}
    }
}

impl ParamType for f64 {
    type Range = NumRange;
    fn to_ros(&self) -> ParameterValue {
        ParameterValue::Double(*self)
    }
    fn check(&self, range: NumRange) -> Result<(), String> {
        range.check(*self)
    }
}

impl ParamType for bool {
    type Range = NoRange;
    fn to_ros(&self) -> ParameterValue {
        ParameterValue::Boolean(*self)
    }
    fn check(&self, range: NoRange) -> Result<(), String> {
        match range {}
    }
}

impl ParamType for String {
    type Range = NoRange;
    fn to_ros(&self) -> ParameterValue {
        ParameterValue::String(self.clone())
    }
    fn check(&self, range: NoRange) -> Result<(), String> {
        match range {}
    }
}

impl ParamType for Vec<f64> {
    type Range = NoRange;
    fn to_ros(&self) -> ParameterValue {
        ParameterValue::DoubleArray(self.clone())
    }
    fn check(&self, range: NoRange) -> Result<(), String> {
        match range {}
    }
}

/// `Some(range)` of a parameter declared with one, else `None`.
macro_rules! optional_range {
    () => {
        None
    };
    ($range:expr) => {
        Some($crate::params::Range::from($range))
    };
}

/// Declares every parameter of the node once, in sections:
///
/// ```text
/// section Serving {
///     /// Docs (Markdown): rustdoc, the YAML's comments and the README.
///     name: Type = default, range IntRange::new(1, 64);
/// }
/// ```
///
/// and generates from it: the `NodeParams` struct (serde, so that a YAML
/// value of the wrong type is an error naming the parameter), its
/// `Default`, `PARAMETER_NAMES`, `NodeParams::ros_values` (what
/// `get_parameters` reports), `NodeParams::check_ranges` (each range, in
/// declaration order) and `PARAMETERS`, the descriptors of the docs.
macro_rules! declare_parameters {
    ($(
        section $section:ident {
            $(
                $(#[doc = $doc:literal])*
                $name:ident: $ty:ty = $default:expr $(, range $range:expr)?;
            )*
        }
    )*) => {
        /// Every parameter of `gaitopt_node`, with its default: see
        /// [`PARAMETERS`] and `gaitopt_node --print-params-markdown`.
        #[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
        #[serde(default)]
        pub struct NodeParams {
            $($(
                $(#[doc = $doc])*
                pub $name: $ty,
            )*)*
        }

        impl Default for NodeParams {
            fn default() -> Self {
                NodeParams {
                    $($( $name: $default, )*)*
                }
            }
        }

        /// Parameter names, as the YAML and `-p` spell them, in declaration order.
        pub const PARAMETER_NAMES: &[&str] = &[$($( stringify!($name), )*)*];

        impl NodeParams {
            /// The parameters as ROS parameter values, in declaration order.
            pub fn ros_values(&self) -> Vec<(&'static str, ros2_client::ParameterValue)> {
                vec![$($(
                    (stringify!($name), $crate::params::ParamType::to_ros(&self.$name)),
                )*)*]
            }

            /// Each parameter's own range, in declaration order.
            pub(super) fn check_ranges(&self) -> Result<(), $crate::params::ParamError> {
                $($($(
                    $crate::params::ParamType::check(&self.$name, $range).map_err(|message| {
                        $crate::params::ParamError::Value {
                            name: stringify!($name).into(),
                            message,
                        }
                    })?;
                )?)*)*
                Ok(())
            }
        }

        /// Every parameter, described for the docs, in declaration order.
        pub static PARAMETERS: std::sync::LazyLock<Vec<$crate::params::ParamInfo>> =
            std::sync::LazyLock::new(|| {
                let defaults = NodeParams::default();
                vec![$($(
                    $crate::params::ParamInfo {
                        name: stringify!($name),
                        section: $crate::params::Section::$section,
                        doc: &[$($doc),*],
                        default: $crate::params::ParamType::to_ros(&defaults.$name),
                        range: $crate::params::declare::optional_range!($($range)?),
                    },
                )*)*]
            });
    };
}

pub(super) use declare_parameters;
pub(super) use optional_range;
