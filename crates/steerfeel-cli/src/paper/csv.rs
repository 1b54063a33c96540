//! The CSV outputs of `steerfeel paper --out`: `angles.csv`, `torques.csv` (the inputs the
//! experiment ran with), `table.csv` and `momentary_error.csv`. Members are in grid order, the
//! refined best last.

use std::path::Path;

use anyhow::Result;
use steerfeel::{paper_figures, Eps, ExperimentResult, Hwa, Member};

use crate::output::{Csv, Transaction};

/// The family members in grid order, then the refined best, each with its column label
/// (`j0`, `j1`, ..., `best`) and its grid index (`None` for the best).
fn members(r: &ExperimentResult) -> Vec<(String, Option<usize>, &Member)> {
    r.family
        .iter()
        .enumerate()
        .map(|(j, m)| (format!("j{j}"), Some(j), m))
        .chain(std::iter::once(("best".to_string(), None, &r.best)))
        .collect()
}

/// `t`, the EPS reference steering wheel angle and every member's [rad].
pub fn angles(r: &ExperimentResult) -> Result<Csv> {
    let members = members(r);
    let mut header = vec!["t".to_string(), "theta_sw_eps".to_string()];
    header.extend(members.iter().map(|(label, ..)| format!("theta_sw_hwa_{label}")));
    let mut csv = Csv::new(&header)?;
    let reference = r.reference.column(Eps::STEERING_WHEEL_ANGLE);
    let columns: Vec<Vec<f64>> = members
        .iter()
        .map(|(_, _, m)| m.trajectory.column(Hwa::STEERING_WHEEL_ANGLE))
        .collect();
    for (k, &t) in r.reference.times().iter().enumerate() {
        let row = [t, reference[k]].into_iter().chain(columns.iter().map(|c| c[k]));
        csv.row(row.map(Some))?;
    }
    Ok(csv)
}

/// `t`, the EPS reference motor torque and every member's [N m], at the samples of the
/// reference: the signals the experiment ran with.
pub fn torques(r: &ExperimentResult) -> Result<Csv> {
    let members = members(r);
    let mut header = vec!["t".to_string(), "t_em_eps".to_string()];
    header.extend(members.iter().map(|(label, ..)| format!("t_em_hwa_{label}")));
    let mut csv = Csv::new(&header)?;
    for &t in r.reference.times() {
        let row =
            std::iter::once(r.reference_torque.value(t)).chain(members.iter().map(|(_, _, m)| m.motor_torque.value(t)));
        csv.row(std::iter::once(t).chain(row).map(Some))?;
    }
    Ok(csv)
}

/// Table 1: grid index (empty for the refined best), amplitude, error and the paper's error.
pub fn table(r: &ExperimentResult) -> Result<Csv> {
    let mut csv = Csv::new(&["index", "amplitude", "mean_relative_error_pct", "paper_error_pct"])?;
    for (_, index, m) in members(r) {
        csv.row([
            index.map(|j| j as f64),
            Some(m.amplitude),
            Some(m.mean_relative_error_pct),
            paper_figures::table1_error(m.amplitude),
        ])?;
    }
    Ok(csv)
}

/// The momentary relative error of the best member (Eq. 4.2) over the window [%]; empty where
/// the reference is zero.
pub fn momentary_error(r: &ExperimentResult) -> Result<Csv> {
    let mut csv = Csv::new(&["t", "delta_pct"])?;
    for (e, &t) in r.momentary_error_pct.iter().zip(r.reference.times()) {
        csv.row([Some(t), *e])?;
    }
    Ok(csv)
}

/// The four CSV files' names.
pub const ANGLES: &str = "angles.csv";
/// See [`ANGLES`].
pub const TORQUES: &str = "torques.csv";
/// See [`ANGLES`].
pub const TABLE: &str = "table.csv";
/// See [`ANGLES`].
pub const MOMENTARY_ERROR: &str = "momentary_error.csv";

/// Writes the four CSV files into `dir`, a folder of the output transaction `tx`.
pub fn write_all(r: &ExperimentResult, dir: &Path, tx: &mut Transaction) -> Result<()> {
    tx.write(&dir.join(ANGLES), &angles(r)?.into_bytes()?)?;
    tx.write(&dir.join(TORQUES), &torques(r)?.into_bytes()?)?;
    tx.write(&dir.join(TABLE), &table(r)?.into_bytes()?)?;
    tx.write(&dir.join(MOMENTARY_ERROR), &momentary_error(r)?.into_bytes()?)
}

#[cfg(test)]
mod tests {
    use steerfeel::Signal;

    use super::*;
    use crate::testing::experiment;

    fn parse(csv: Csv) -> (Vec<String>, Vec<Vec<Option<f64>>>) {
        let text = String::from_utf8(csv.into_bytes().unwrap()).unwrap();
        let mut lines = text.lines();
        let header = lines.next().unwrap().split(',').map(String::from).collect();
        let rows = lines
            .map(|l| {
                l.split(',')
                    .map(|v| (!v.is_empty()).then(|| v.parse().unwrap()))
                    .collect()
            })
            .collect();
        (header, rows)
    }

    #[test]
    fn torques_are_the_signals_the_experiment_ran_with() {
        // Recorded inputs that no pulse of the amplitudes would give: the file shows the signals.
        let mut r = experiment().clone();
        r.reference_torque = Signal::Step {
            amplitude: 1.5,
            start: 0.0,
        };
        r.family[1].motor_torque = Signal::pulse(2.0, 0.25);
        r.best.motor_torque = Signal::Zero;
        let (header, rows) = parse(torques(&r).unwrap());
        let n = r.family.len();
        assert_eq!(header.len(), 2 + n + 1);
        assert_eq!(header[..3], ["t", "t_em_eps", "t_em_hwa_j0"]);
        assert_eq!(header.last().unwrap(), "t_em_hwa_best");
        assert_eq!(rows.len(), r.reference.len());
        for row in &rows {
            let t = row[0].unwrap();
            assert_eq!(row[1], Some(1.5));
            assert_eq!(row[3], Some(if t < 0.25 { 2.0 } else { 0.0 }), "t = {t}");
            assert_eq!(row[2 + n], Some(0.0));
            for (j, m) in r.family.iter().enumerate() {
                assert_eq!(row[2 + j], Some(m.motor_torque.value(t)));
            }
        }
    }

    #[test]
    fn table_and_angles_list_the_family_by_grid_index_then_the_best() {
        let r = experiment();
        let (header, rows) = parse(table(r).unwrap());
        assert_eq!(
            header,
            ["index", "amplitude", "mean_relative_error_pct", "paper_error_pct"]
        );
        assert_eq!(rows.len(), r.family.len() + 1);
        for (j, (row, m)) in rows.iter().zip(&r.family).enumerate() {
            assert_eq!(
                row[..3],
                [Some(j as f64), Some(m.amplitude), Some(m.mean_relative_error_pct)]
            );
        }
        let best = rows.last().unwrap();
        assert_eq!(
            best[..3],
            [None, Some(r.best.amplitude), Some(r.best.mean_relative_error_pct)]
        );

        let (header, rows) = parse(angles(r).unwrap());
        assert_eq!(header[1], "theta_sw_eps");
        assert_eq!(header[2 + 3], "theta_sw_hwa_j3");
        let k = 200;
        assert_eq!(rows[k][1], Some(r.reference.column(0)[k]));
        assert_eq!(rows[k][2 + 3], Some(r.family[3].trajectory.column(0)[k]));
        assert_eq!(rows[k].last().unwrap(), &Some(r.best.trajectory.column(0)[k]));
    }

    #[test]
    fn momentary_error_is_empty_where_undefined() {
        let r = experiment();
        let (_, rows) = parse(momentary_error(r).unwrap());
        assert_eq!(rows.len(), r.momentary_error_pct.len());
        assert_eq!(rows[0], [Some(0.0), None]);
        assert_eq!(rows[10][1], r.momentary_error_pct[10]);
    }
}
