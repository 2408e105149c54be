//! Plots of a sweep directory, as SVG with plotters (feature `plots`; the
//! numbers behind them, read back from the table, are always there):
//!
//! - `plots/phase.svg` (two or more varied axes): the phase diagram over the
//!   first two varied axes, each cell coloured by its winner's `gait_class`,
//!   with iso-cost-of-transport contours of the winning cost and the
//!   interpolated walk–run boundary (where the cheapest walk and the
//!   cheapest run (pendular, bouncing or grounded) cost the same); one file per value of any
//!   further varied axis (`phase-<field>=<value>….svg`);
//! - `plots/cot.svg` (one varied axis): cost of transport against the axis,
//!   one curve per gait class (the cheapest structure of that class at each
//!   value);
//! - `plots/stride.svg` (one varied axis and a `stride_length` column that
//!   is not an axis, i.e. a free-stride sweep): the optimal stride length.
//!
//! The data come from `points.csv` read by column name, so columns another
//! part of the program adds are no obstacle. Contours are marching squares
//! ([`isolines`]) on the grid points, with linear interpolation along cell
//! edges, so a field that is linear in each cell is contoured exactly.
//!
//! The parts, each re-exported here (the viewer of `gaitopt-cli` draws its
//! HTML map from the same numbers through these paths):
//!
//! - `marching`: marching squares ([`isolines()`], [`Segment`]);
//! - `pieces`: a level's segments chained into polylines ([`chain`]);
//! - `labels`: contour labels, one per piece, never overprinting
//!   ([`place_labels`]);
//! - `contours`: the contour levels, the walk and run families and the
//!   walk–run boundary ([`phase_layers`]);
//! - `style`: class colours, field units and axis labels;
//! - `sweep_table`: `points.csv` and `sweep.json` read back ([`read_table`],
//!   [`SweepTable`], [`Point`], [`StructureRow`], [`Slice`]);
//! - `svg`: the SVG files ([`write_plots`]).

mod contours;
mod labels;
mod marching;
mod pieces;
mod style;
#[cfg(feature = "plots")]
mod svg;
mod sweep_table;

pub use contours::{
    contour_levels, family_sign, nice_levels, phase_layers, walk_run_boundary, PhaseLayers,
    RUN_FAMILY, WALK_FAMILY,
};
pub use labels::{place_labels, LabelBox, Placed};
pub use marching::{isolines, Segment};
pub use pieces::{arc_length, chain, point_along, Polyline};
pub use style::{axis_label, class_colour, class_letter, field_unit, Rgb};
#[cfg(feature = "plots")]
pub use svg::write_plots;
pub use sweep_table::{read_table, Point, Slice, StructureRow, SweepTable, Table, MAX_SLICES};

use super::SweepError;

/// Why the plots could not be made.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The directory is not a sweep (no or a bad `sweep.json`).
    #[error(transparent)]
    Manifest(#[from] SweepError),
    /// `points.csv` is missing or malformed; the message names the column.
    #[error("{path}: {message}")]
    Table {
        /// The table file.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// Drawing or writing an SVG failed.
    #[error("drawing {path}: {message}")]
    Draw {
        /// The SVG file.
        path: String,
        /// The backend's error.
        message: String,
    },
}

/// `n` evenly spaced values from `a` to `b`, ends included: the grids of the
/// tests of every part.
#[cfg(test)]
fn lin(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
        .collect()
}
