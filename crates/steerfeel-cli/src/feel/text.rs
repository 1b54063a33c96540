//! The table `steerfeel feel` prints: the run's settings, per figure the EPS car's and the SBW
//! car's value (SI units) and their difference, the same figures in the field's units with the
//! published passenger-car values beside them, the RWA's tracking, the loop's stability, and
//! with a sweep one row per latency, with a map one row per speed and frame loss.

use std::fmt::Write as _;

use steerfeel::feel::{
    comparison_rows, largest_difference, published_value, FigureRow, Manoeuvre, Published, RackTracking, SbwComparison,
    Stability, StabilityMap, StrategyStability, MARKED_DIFFERENCE_PCT,
};
use steerfeel::Num;

use super::FeelOutcome;

/// `v` with 4 significant digits (an exponent outside [1e-3, 1e5)).
fn sig(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let magnitude = v.abs().log10().floor() as i32;
    if !(-3..5).contains(&magnitude) {
        return format!("{v:.3e}");
    }
    let decimals = (3 - magnitude).max(0) as usize;
    format!("{v:.decimals$}")
}

/// A difference [%] with its sign and the mark beyond [`MARKED_DIFFERENCE_PCT`].
fn difference_text(d: Option<f64>) -> String {
    match d {
        Some(d) if d.abs() > MARKED_DIFFERENCE_PCT => format!("{d:+.2} % *"),
        Some(d) => format!("{d:+.2} %  "),
        None => "-  ".into(),
    }
}

fn value_text(v: Option<f64>) -> String {
    v.map_or("-".into(), sig)
}

/// The stability line: `stable`, or when and why it was lost.
fn stability_text(s: &Stability) -> String {
    match (s.stable, s.time, &s.reason) {
        (true, ..) => "stable".into(),
        (false, Some(t), Some(reason)) => format!("unstable from t = {} s: {reason}", sig(t)),
        (false, ..) => "unstable".into(),
    }
}

/// The tracking line: the rack and the pinion, in mm and ms.
fn tracking_text(t: &RackTracking) -> String {
    let part = |name: &str, x: &steerfeel::feel::Tracking| {
        format!(
            "{name} RMS {} mm, max {} mm, delay {} ms",
            sig(x.rms * 1e3),
            sig(x.max * 1e3),
            sig(x.delay * 1e3)
        )
    };
    format!("{}; {}", part("rack", &t.rack), part("pinion", &t.pinion))
}

fn figures_table(out: &mut String, rows: &[FigureRow]) {
    let _ = writeln!(
        out,
        "{:<28} {:<12} {:>12} {:>12} {:>13}",
        "figure", "unit", "EPS", "SBW", "difference"
    );
    for r in rows {
        let line = format!(
            "{:<28} {:<12} {:>12} {:>12} {:>13}",
            r.name,
            r.unit,
            value_text(r.eps),
            value_text(r.sbw),
            difference_text(r.difference)
        );
        // The difference column keeps its alignment with the mark's room; the line does not end
        // in blanks.
        let _ = writeln!(out, "{}", line.trim_end());
    }
}

/// A published value or range as the table writes it.
fn published_text(p: Published) -> String {
    match p {
        Published::Value(v) => sig(v),
        Published::Range(low, high) => format!("{} to {}", Num(low), Num(high)),
        Published::NotFound => "not found".into(),
    }
}

/// The figures in the field's units, each car's value and the published value beside it (its
/// source numbered below the table, each source once).
fn field_table(out: &mut String, rows: &[FigureRow]) {
    let with_published = rows.iter().any(|r| published_value(r.name).is_some());
    let _ = writeln!(
        out,
        "In the field's units{}:\n{:<28} {:<12} {:>12} {:>12}  {}",
        if with_published {
            ", with published passenger-car values"
        } else {
            ""
        },
        "figure",
        "unit",
        "EPS",
        "SBW",
        if with_published { "published" } else { "" }
    );
    let mut sources = Vec::new();
    for r in rows {
        let field = |v: Option<f64>| value_text(v.map(|v| r.field.of(v)));
        let published = published_value(r.name).map_or(String::new(), |p| {
            let number = match sources.iter().position(|&s| s == p.source) {
                Some(i) => i + 1,
                None => {
                    sources.push(p.source);
                    sources.len()
                }
            };
            format!("{} [{number}]", published_text(p.value))
        });
        let line = format!(
            "{:<28} {:<12} {:>12} {:>12}  {published}",
            r.name,
            r.field.unit,
            field(r.eps),
            field(r.sbw)
        );
        let _ = writeln!(out, "{}", line.trim_end());
    }
    for (i, source) in sources.iter().enumerate() {
        let _ = writeln!(out, "[{}] {source}", i + 1);
    }
    let _ = writeln!(out);
}

/// One row per latency: stability, the largest |difference| and its figure, the rack's
/// tracking; then the reason of each unstable one.
fn sweep_table(out: &mut String, o: &FeelOutcome, sweep: &[SbwComparison]) {
    let _ = writeln!(
        out,
        "\nLatency sweep (SBW against the same EPS car; rack tracking in mm and ms):\n{:>8}  {:<10} {:>12}  {:<28} {:>9} {:>9} {:>9}",
        "latency", "stability", "largest", "figure", "rack RMS", "rack max", "delay"
    );
    for c in sweep {
        let rows = comparison_rows(&o.report.eps, c);
        let (largest, figure) = match largest_difference(&rows) {
            Some((name, d)) => (difference_text(Some(d)), name),
            None => ("-  ".into(), "-"),
        };
        let track = |pick: fn(&RackTracking) -> f64| c.tracking.as_ref().map_or("-".into(), |t| sig(pick(t) * 1e3));
        let _ = writeln!(
            out,
            "{:>5} ms  {:<10} {:>12}  {:<28} {:>9} {:>9} {:>9}",
            Num(c.latency * 1e3).to_string(),
            if c.stability.stable { "stable" } else { "UNSTABLE" },
            largest,
            figure,
            track(|t| t.rack.rms),
            track(|t| t.rack.max),
            track(|t| t.rack.delay)
        );
    }
    for c in sweep.iter().filter(|c| !c.stability.stable) {
        let _ = writeln!(out, "  {} ms: {}", Num(c.latency * 1e3), stability_text(&c.stability));
    }
}

/// The map: per speed and frame loss one line, the largest |difference| at each latency
/// (`UNSTABLE` where the loop lost stability), marked `*` above the marking threshold.
fn map_table(out: &mut String, map: &StabilityMap) {
    let mut latencies: Vec<f64> = Vec::new();
    for c in &map.cells {
        if !latencies.contains(&c.latency) {
            latencies.push(c.latency);
        }
    }
    let _ = write!(
        out,
        "\nStability map ({}, HWA {}; the largest |difference| from the EPS car at the same speed, * above {} %):\n{:>9} {:>6}",
        map.manoeuvre, map.strategy, Num(MARKED_DIFFERENCE_PCT), "speed", "loss"
    );
    for l in &latencies {
        let _ = write!(out, " {:>9}", format!("{} ms", Num(l * 1e3)));
    }
    out.push('\n');
    for row in map.cells.chunks(latencies.len().max(1)) {
        let _ = write!(
            out,
            "{:>9} {:>6}",
            format!("{} km/h", Num(row[0].speed * 3.6)),
            format!("{} %", Num(row[0].frame_loss * 100.0))
        );
        for c in row {
            let cell = match (c.stable, c.largest_difference_pct) {
                (false, _) => "UNSTABLE".to_string(),
                (true, Some(d)) => {
                    let mark = if d.abs() > MARKED_DIFFERENCE_PCT { "*" } else { "" };
                    format!("{}{mark}", sig(d.abs()))
                }
                (true, None) => "-".to_string(),
            };
            let _ = write!(out, " {cell:>9}");
        }
        out.push('\n');
    }
}

/// Per strategy: the computed delay margin (Floquet, along the weave's period) and its mode,
/// the margin and mode of the loop linearised at the centre alone, and the simulated sweep's
/// first unstable latency.
fn stability_table(out: &mut String, rows: &[StrategyStability]) {
    let last = rows
        .first()
        .and_then(|r| r.computed.spectral_radius.last())
        .map_or(0.0, |l| l.0);
    let _ = writeln!(
        out,
        "\nStability over 0 to {} ms (the weave's loop linearised along its period: Floquet multipliers; at its centre alone beside; the sweep simulated):\n{:<12} {:>14} {:>10} {:>14} {:>10} {:>24}",
        Num(last * 1e3),
        "strategy",
        "delay margin",
        "mode",
        "at centre",
        "mode",
        "first unstable (sweep)"
    );
    let ms = |l: Option<f64>| l.map_or("none".to_string(), |l| format!("{} ms", Num(l * 1e3)));
    let hz = |f: Option<f64>| f.map_or("-".to_string(), |f| format!("{} Hz", sig(f)));
    for r in rows {
        let c = &r.computed;
        let _ = writeln!(
            out,
            "{:<12} {:>14} {:>10} {:>14} {:>10} {:>24}",
            c.strategy,
            ms(c.margin),
            hz(c.frequency),
            ms(c.centre_margin),
            hz(c.centre_frequency),
            ms(r.simulated)
        );
    }
}

/// The whole text report.
pub fn report_text(o: &FeelOutcome) -> String {
    let r = &o.report;
    let mut out = String::new();
    let speed = if r.speed > 0.0 {
        format!("{:.0} km/h", r.speed * 3.6)
    } else {
        "standstill".into()
    };
    let _ = writeln!(
        out,
        "Steering feel, EPS against SBW: {} at {speed}, HWA strategy {}, bus latency {} ms; figures over [{}, {}] s",
        r.manoeuvre,
        r.strategy,
        Num(r.sbw.latency * 1e3),
        Num(r.window[0]),
        Num(r.window[1])
    );
    let _ = writeln!(out, "Parameters: {}; car: {}\n", o.params_source, o.car_source);
    let rows = comparison_rows(&r.eps, &r.sbw);
    figures_table(&mut out, &rows);
    let marked: Vec<&str> = rows.iter().filter(|r| r.marked()).map(|r| r.name).collect();
    let _ = writeln!(
        out,
        "(difference = 100 (SBW - EPS) / |EPS|; - where a figure is absent or too small to compare; * beyond {MARKED_DIFFERENCE_PCT} %: {})\n",
        if marked.is_empty() {
            "none".to_string()
        } else {
            marked.join(", ")
        }
    );
    field_table(&mut out, &rows);
    if let Some(t) = &r.sbw.tracking {
        let _ = writeln!(out, "RWA tracking: {}", tracking_text(t));
    }
    let _ = writeln!(out, "SBW loop: {}", stability_text(&r.sbw.stability));
    if let Some(sweep) = &o.sweep {
        sweep_table(&mut out, o, sweep);
    }
    if let Some(stability) = &o.stability {
        stability_table(&mut out, stability);
    }
    if let Some(map) = &o.map {
        map_table(&mut out, map);
    }
    if r.manoeuvre == Manoeuvre::Parking.name() {
        let _ = writeln!(
            out,
            "\nAt standstill the lateral acceleration is 0: no torque against lateral acceleration figure."
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_have_four_significant_digits() {
        assert_eq!(sig(1.23456), "1.235");
        assert_eq!(sig(12.3456), "12.35");
        assert_eq!(sig(0.0123456), "0.01235");
        assert_eq!(sig(-2500.0), "-2500");
        assert_eq!(sig(1.5e-5), "1.500e-5");
        assert_eq!(sig(0.0), "0");
        assert_eq!(difference_text(Some(12.345)), "+12.35 % *");
        assert_eq!(difference_text(Some(-2.5)), "-2.50 %  ");
    }
}
