//! Bench logs, the data of `identify`: a CSV file with a header row, a time column `t` [s]
//! (strictly increasing), the model's inputs by their port symbols (`T_em`, `T_dr`, `F_r`;
//! piecewise linear between rows, as `simulate --input table` reads them) and measured columns
//! named as the model's outputs (its states, `theta_sw` ..., and `torsion_bar_torque` where the
//! model has a torsion bar), any subset. Every check names the file, the line or the column.

use std::fmt::Write as _;
use std::path::Path;

use steerfeel_core::{Port, SystemKind};

use crate::error::{Error, Result};
use crate::input::{Inputs, Signal, Table};
use crate::io::csv::NumericCsv;
use crate::io::NumberText;

/// The name of a bench log's time column [s].
pub const TIME_COLUMN: &str = "t";

/// The output name of the torsion bar torque `k_tb (theta_sw - theta_ww)` [N m] (EPS, HWA): what
/// the torque sensor on the torsion bar reads.
pub const TORSION_BAR_TORQUE: &str = "torsion_bar_torque";

/// A measured quantity of a model: one of its states, or the torsion bar torque. Each is linear
/// in the state (the fit uses this for its sensitivities).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Output {
    /// The state of this index (an angle [rad], the rack position [m], or a velocity).
    State(usize),
    /// The torsion bar torque `k_tb (theta_sw - theta_ww)` [N m] (EPS, HWA).
    TorsionBarTorque,
}

impl Output {
    /// The output of `kind` named `name`, if `kind` has one.
    pub fn of(kind: SystemKind, name: &str) -> Option<Output> {
        if name == TORSION_BAR_TORQUE {
            return (kind != SystemKind::Rwa).then_some(Output::TorsionBarTorque);
        }
        kind.state_names().iter().position(|s| *s == name).map(Output::State)
    }

    /// Every output name of `kind`: its states, then the torsion bar torque where it has one.
    pub fn names(kind: SystemKind) -> Vec<&'static str> {
        let mut names = kind.state_names().to_vec();
        if kind != SystemKind::Rwa {
            names.push(TORSION_BAR_TORQUE);
        }
        names
    }
}

/// One measured column of a bench log.
#[derive(Debug, Clone, PartialEq)]
pub struct Measured {
    /// The column's name, the model output's (`theta_sw`, `torsion_bar_torque`, ...).
    pub name: String,
    /// The output it measures.
    pub output: Output,
    /// One value per row, in the output's SI unit.
    pub values: Vec<f64>,
}

/// One experiment on the bench: the inputs applied and what was measured, row by row.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchLog {
    /// The file (or a description) the log came from, for messages.
    pub source: String,
    /// The system the log is of.
    pub kind: SystemKind,
    /// The times of the rows [s], strictly increasing.
    pub times: Vec<f64>,
    /// The inputs (tables of the log's input columns; zero for a port without a column).
    pub inputs: Inputs,
    /// The measured columns, in the file's order.
    pub measured: Vec<Measured>,
}

impl BenchLog {
    /// Reads a bench log of `kind` from the CSV file at `path`.
    pub fn from_path(kind: SystemKind, path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(kind, &text, &path.display().to_string())
    }

    /// Parses a bench log of `kind`; `source` names it in errors.
    pub fn parse(kind: SystemKind, text: &str, source: &str) -> Result<Self> {
        let bad = |line: Option<u64>, column: Option<&str>, reason: String| Error::BenchLog {
            file: source.to_string(),
            line,
            column: column.map(str::to_string),
            reason,
        };
        let table = NumericCsv::parse(text, source)?;
        let header = table.header.clone().ok_or_else(|| {
            bad(
                Some(1),
                None,
                format!("no header row: expected column names, `{TIME_COLUMN}` first among them"),
            )
        })?;
        for (i, name) in header.iter().enumerate() {
            if header[..i].contains(name) {
                return Err(bad(
                    Some(1),
                    Some(name),
                    "given twice: expected each column once".into(),
                ));
            }
        }
        let time = header.iter().position(|h| h == TIME_COLUMN).ok_or_else(|| {
            bad(
                Some(1),
                None,
                format!("no time column `{TIME_COLUMN}` (columns: {})", header.join(", ")),
            )
        })?;
        let system = kind.name().to_uppercase();
        let symbols: Vec<&str> = kind.ports().iter().map(|p| p.symbol()).collect();
        let mut ports: Vec<(usize, Port)> = Vec::new();
        let mut outputs: Vec<(usize, Output)> = Vec::new();
        for (i, name) in header.iter().enumerate() {
            if i == time {
                continue;
            }
            if let Some(&port) = Port::ALL.iter().find(|p| p.symbol() == name) {
                if !kind.ports().contains(&port) {
                    let reason = format!(
                        "an input the {system} does not have (its inputs: {})",
                        symbols.join(", ")
                    );
                    return Err(bad(Some(1), Some(name), reason));
                }
                ports.push((i, port));
            } else if let Some(output) = Output::of(kind, name) {
                outputs.push((i, output));
            } else {
                let reason = format!(
                    "neither an input nor an output of the {system} (inputs: {}; outputs: {})",
                    symbols.join(", "),
                    Output::names(kind).join(", ")
                );
                return Err(bad(Some(1), Some(name), reason));
            }
        }
        if outputs.is_empty() {
            return Err(bad(
                Some(1),
                None,
                format!(
                    "no measured column: expected one or more of the model's outputs ({})",
                    Output::names(kind).join(", ")
                ),
            ));
        }
        if table.rows.len() < 2 {
            return Err(bad(
                None,
                None,
                format!("{} data rows: expected at least 2", table.rows.len()),
            ));
        }
        let mut times = Vec::with_capacity(table.rows.len());
        for (k, row) in table.rows.iter().enumerate() {
            if row.values.len() != header.len() {
                return Err(bad(
                    Some(row.line),
                    None,
                    format!(
                        "{} fields: expected {} (the header's columns)",
                        row.values.len(),
                        header.len()
                    ),
                ));
            }
            let t = row.values[time];
            if k > 0 && t <= times[k - 1] {
                return Err(bad(
                    Some(row.line),
                    Some(TIME_COLUMN),
                    format!(
                        "t = {t} s is not after the previous row's t = {} s: times must increase",
                        times[k - 1]
                    ),
                ));
            }
            times.push(t);
        }
        let column = |i: usize| table.rows.iter().map(|r| r.values[i]).collect::<Vec<f64>>();
        let mut inputs = Inputs::default();
        for &(i, port) in &ports {
            let signal = Signal::Table(Table::new(
                times.clone(),
                column(i),
                &format!("{source}: column `{}`", header[i]),
            )?);
            match port {
                Port::MotorTorque => inputs.motor_torque = signal,
                Port::DriverTorque => inputs.driver_torque = signal,
                _ => inputs.rack_force = signal,
            }
        }
        let measured = outputs
            .iter()
            .map(|&(i, output)| Measured {
                name: header[i].clone(),
                output,
                values: column(i),
            })
            .collect();
        Ok(Self {
            source: source.to_string(),
            kind,
            times,
            inputs,
            measured,
        })
    }

    /// The log's rows up to `t_end` (at least its first two).
    pub fn until(&self, t_end: f64) -> BenchLog {
        let rows = self.times.partition_point(|&t| t <= t_end).max(2);
        BenchLog {
            source: self.source.clone(),
            kind: self.kind,
            times: self.times[..rows].to_vec(),
            inputs: self.inputs.clone(),
            measured: self
                .measured
                .iter()
                .map(|m| Measured {
                    values: m.values[..rows].to_vec(),
                    ..m.clone()
                })
                .collect(),
        }
    }

    /// The number of measured values (rows times measured columns).
    pub fn values(&self) -> usize {
        self.times.len() * self.measured.len()
    }

    /// The log as CSV text: `t`, the input columns (the ports of the system with a table), then
    /// the measured columns, numbers in shortest round-trip form (reads back equal).
    pub fn to_csv(&self) -> String {
        let ports: Vec<(Port, &Signal)> = self
            .kind
            .ports()
            .iter()
            .map(|&p| (p, self.inputs.signal(p)))
            .filter(|(_, s)| !matches!(s, Signal::Zero))
            .collect();
        let mut out = String::from(TIME_COLUMN);
        for (p, _) in &ports {
            let _ = write!(out, ",{}", p.symbol());
        }
        for m in &self.measured {
            let _ = write!(out, ",{}", m.name);
        }
        out.push('\n');
        let mut number = NumberText::new();
        for (k, &t) in self.times.iter().enumerate() {
            out.push_str(number.format(t));
            for (_, s) in &ports {
                out.push(',');
                out.push_str(number.format(s.value(t)));
            }
            for m in &self.measured {
                out.push(',');
                out.push_str(number.format(m.values[k]));
            }
            out.push('\n');
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_log_reads_its_inputs_and_outputs_by_name() {
        let text = "t,T_em,theta_sw,torsion_bar_torque\n0,0,0,0\n0.001,1,0.5,0.1\n";
        let log = BenchLog::parse(SystemKind::Hwa, text, "a.csv").unwrap();
        assert_eq!(log.times, vec![0.0, 0.001]);
        assert_eq!(log.inputs.motor_torque.value(0.0005), 0.5);
        assert_eq!(log.measured.len(), 2);
        assert_eq!(log.measured[0].output, Output::State(0));
        assert_eq!(log.measured[1].output, Output::TorsionBarTorque);
        let again = BenchLog::parse(SystemKind::Hwa, &log.to_csv(), "a.csv").unwrap();
        assert_eq!(again, log);
    }

    #[test]
    fn bad_logs_name_the_file_the_line_and_the_column() {
        let cases = [
            ("T_em,theta_sw\n0,0\n1,1\n", "no time column"),
            ("t,theta_sw\n0,0\n0,1\n", "line 3: column `t`"),
            ("t,x_r\n0,0\n1,1\n", "column `x_r`"),
            (
                "t,F_r,theta_sw\n0,0,0\n1,1,1\n",
                "column `F_r`: an input the HWA does not have",
            ),
            ("t,T_em\n0,0\n1,1\n", "no measured column"),
            ("t,theta_sw\n0,0\n1,nan\n", "line 3"),
            ("t,theta_sw,theta_sw\n0,0,0\n1,1,1\n", "given twice"),
        ];
        for (text, expected) in cases {
            let e = BenchLog::parse(SystemKind::Hwa, text, "b.csv").unwrap_err().to_string();
            assert!(e.contains("b.csv") && e.contains(expected), "{e}");
        }
    }
}
