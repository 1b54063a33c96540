//! The data behind each figure, as plain series computed from the results and kept apart from
//! the drawing in [`crate::plot`]: the figure types here, the paper's figures in [`paper`] (with
//! the members they draw, [`members`]), `simulate --plot` in [`trajectory`], the scaling
//! study's in [`scaling`] and `steerfeel feel`'s in [`feel`].

pub mod feel;
pub mod matching;
pub mod members;
pub mod paper;
pub mod scaling;
pub mod trajectory;

pub use members::MemberChoice;
pub use paper::paper_figures;
pub use trajectory::{trajectory_figure, TRAJECTORY_STEM};

/// What a series stands for; the drawing picks its colour and line or marker from it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// The EPS reference (stage a).
    Reference,
    /// The `n`-th chosen family member (0 = first of `--members`), or the `n`-th panel's curve.
    Member(usize),
    /// The refined best member.
    Best,
    /// A momentary error trace.
    Error,
    /// steerfeel's family errors against amplitude (line with markers).
    Family,
    /// The paper's published values (markers only).
    Paper,
    /// The refined minimum (one large marker).
    RefinedMinimum,
    /// Markers only, in the `n`-th member colour.
    Points(usize),
    /// A line with markers in the `n`-th member colour, broken where a value is not finite (one
    /// of several figures over a sweep, missing where a run gave none).
    Curve(usize),
    /// Markers only, at points where a run gave no value (an unstable loop).
    Unstable,
    /// Vertical whiskers in the `n`-th member colour: a segment from each point at an even
    /// position (0, 2, ...) to the next one (no legend entry).
    Interval(usize),
}

/// How the shared x axis maps values.
#[derive(Debug, Clone, PartialEq)]
pub enum XAxis {
    /// Linear in the values.
    Linear,
    /// Logarithmic (base 2) in the values, which must be > 0; ticks show the values.
    Log2,
    /// Categories at x = 0, 1, ...: the tick at i shows the i-th name.
    Categories(Vec<String>),
}

/// One curve or set of markers: `y[k]` against `x[k]`, in the plotted units. A panel whose
/// series all have empty labels gets no legend.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// What it stands for.
    pub role: Role,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
}

/// One set of axes (the legend goes in the corner where it hides the fewest points).
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// Y axis label, with its unit.
    pub y_label: String,
    /// The series, drawn in order.
    pub series: Vec<Series>,
    /// Force the y axis to include 0.
    pub y_from_zero: bool,
}

/// A figure: a title, one shared x axis label and one or more panels stacked vertically.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// File name without extension, e.g. `fig4a_torques`.
    pub stem: String,
    /// Title drawn above the plot.
    pub title: String,
    /// Caption for the report (what is drawn, units, normalisation).
    pub caption: String,
    /// X axis label, with its unit.
    pub x_label: String,
    /// How the x axis maps the values.
    pub x_axis: XAxis,
    /// The panels, top to bottom.
    pub panels: Vec<Panel>,
}
