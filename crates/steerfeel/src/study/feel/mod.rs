//! Steering feel, EPS against SBW: the same manoeuvre on the EPS car and on the SBW car, the
//! weave figures of each, their difference and the RWA's tracking; the figures' table
//! ([`WEAVE_FIGURES`], [`SWEEP_FIGURES`]: SI and the field's units), the marking threshold that
//! reports read, and the published passenger-car values beside them ([`PUBLISHED_VALUES`]).

mod compare;
mod floquet;
mod manoeuvre;
mod map;
mod metrics;
mod report_json;
mod run;
mod stability;
mod table;

pub use compare::{
    latency_periods, latency_sweep, run_feel, sized_plan, Differences, FeelConfig, FeelReport, Figures, RackTracking,
    ReleaseDifferences, ReleaseFigures, SbwComparison, Stability, SweepDifferences, SweepFigures,
};
pub use floquet::{FloquetMultiplier, Orbit};
pub use manoeuvre::{AngleTarget, Manoeuvre, ManoeuvrePlan, ON_CENTRE_SPEED};
pub use map::{stability_map, MapCell, MapGrid, StabilityMap};
pub use metrics::{
    content_above, difference_pct, tracking, weave_figures, AnalysisWindow, FigureDifferences, Tracking, WeaveFigures,
    WeaveSeries, ACCELERATION_BAND, ANGLE_BAND_FRACTION, LEVEL_01G, STANDARD_GRAVITY,
};
pub use report_json::report_json;
pub use run::{run_eps_car, run_sbw_car, sbw_loop, CarHistory, LoopOutcome, SbwOptions, OSCILLATION_LIMIT};
pub use stability::{delay_margin, delay_margins, line_delays, stability_analysis, DelayMargin, StrategyStability};
pub use table::{
    comparison_rows, figure_rows, largest_difference, published_value, FieldUnit, FigureRow, FigureSpec, Published,
    PublishedValue, MARKED_DIFFERENCE_PCT, PUBLISHED_VALUES, SWEEP_FIGURES, WEAVE_FIGURES,
};
