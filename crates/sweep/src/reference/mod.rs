//! Robot-ready references: the robot's SI scaling ([`units`]),
//! a library of optimal gaits over speed ([`library`], resampled onto a
//! common phase grid, [`grid`], and cached on disk, [`cache`]), and the
//! continuous setpoint stream a controller consumes ([`stream`]), which
//! plays strides solved between library speeds ([`resolve`]) and the
//! optimal strides from one gait to the next ([`transition`]). Pure
//! Rust; the ROS node and shared memory sit above this.

pub mod cache;
pub mod failures;
pub mod grid;
pub mod library;
pub mod realtime;
pub mod resolve;
pub mod stream;
pub mod stride;
pub mod stride_law;
pub mod tie_class;
pub mod transition;
pub mod units;

pub use cache::{load_or_build_cached, CacheStatus, Cached};
pub use grid::{LegSample, StrideSample};
pub use library::{Library, LibraryError, Reference, StrideLaw};
pub use resolve::{solve_at, ResolveError, ResolveOptions, ResolveSpec, ResolveStats, Resolver};
pub use stream::{CommandOutcome, LegSetpoint, Setpoint, Source, Stream, StreamError};
pub use units::{Robot, UnitsError};
