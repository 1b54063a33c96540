//! The `study.json` format of a scaling study's folder: its `study` object, everything that
//! defines the study (design, settings, the base parameter set) and which shard the folder holds,
//! beside the run's `summary`. Two shards fit together when their studies are equal but for the
//! shard ([`Study::same_study`]); the design is rebuilt from it on merge. [`study_json`] writes
//! the file's text and [`parse_study_json`] reads it back.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::io::Parameters;
use crate::study::scaling::{Bootstrap, Design, DesignKind, Factor, Range, ScalingConfig, Shard};
use steerfeel_core::{FrictionLaw, SolverConfig, SystemKind};

use crate::io::law_path;

/// The format tag of `study.json`.
pub const FORMAT: &str = "steerfeel-scaling-study/2";

/// The file's name in a study's folder.
pub const STUDY_JSON: &str = "study.json";

/// An error in a `study.json` (`file`: where it was read, or the file's name).
fn malformed(file: &str, message: String) -> Error {
    Error::Malformed {
        file: file.into(),
        message,
    }
}

/// The search settings of a study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// `rk4`, `dopri5` or `rodas4`.
    pub solver: String,
    /// RK4 step [s].
    pub dt: Option<f64>,
    /// Relative tolerance of an adaptive solver.
    pub rtol: Option<f64>,
    /// Absolute tolerance of an adaptive solver.
    pub atol: Option<f64>,
    /// Sample interval of Eq. 4.4 [s].
    pub sample: f64,
    /// Fraction defining tau_HWA.
    pub tau_fraction: f64,
    /// Accuracy of the best amplitude [N m].
    pub refine_tol: f64,
    /// Initial run length [s].
    pub horizon: f64,
    /// The criterion of Eq. 4.1 [%].
    pub criterion_pct: f64,
}

impl Settings {
    /// The settings of a search configuration.
    pub fn of(config: &ScalingConfig) -> Self {
        let tol = config.solver.tolerances();
        Self {
            solver: config.solver.name().into(),
            dt: config.solver.dt(),
            rtol: tol.map(|t| t.rtol),
            atol: tol.map(|t| t.atol),
            sample: config.sample_interval,
            tau_fraction: config.tau_fraction,
            refine_tol: config.tolerance,
            horizon: config.horizon,
            criterion_pct: config.criterion_pct,
        }
    }

    /// The solver these settings name.
    pub fn solver(&self) -> Result<SolverConfig> {
        crate::run::solver_from_options(Some(&self.solver), self.dt, self.rtol, self.atol, "")
    }

    /// The search configuration these settings record.
    pub fn config(&self) -> Result<ScalingConfig> {
        Ok(ScalingConfig {
            solver: self.solver()?,
            sample_interval: self.sample,
            tau_fraction: self.tau_fraction,
            tolerance: self.refine_tol,
            horizon: self.horizon,
            criterion_pct: self.criterion_pct,
        })
    }
}

/// The bootstrap of a study's confidence intervals.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BootstrapSettings {
    /// Resamples.
    pub resamples: usize,
    /// Confidence level.
    pub confidence: f64,
    /// Seed.
    pub seed: u64,
}

impl From<Bootstrap> for BootstrapSettings {
    fn from(b: Bootstrap) -> Self {
        Self {
            resamples: b.resamples,
            confidence: b.confidence,
            seed: b.seed,
        }
    }
}

impl From<BootstrapSettings> for Bootstrap {
    fn from(b: BootstrapSettings) -> Self {
        Self {
            resamples: b.resamples,
            confidence: b.confidence,
            seed: b.seed,
        }
    }
}

/// The kind of a study's design, as `study.json` names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum StudyKind {
    /// A one-at-a-time sweep (`sweep`).
    Sweep,
    /// A Saltelli design (`design`).
    Design,
    /// Points given in a file (`given`).
    Given,
}

impl StudyKind {
    /// The kind's name in `study.json`.
    pub fn name(self) -> &'static str {
        match self {
            StudyKind::Sweep => "sweep",
            StudyKind::Design => "design",
            StudyKind::Given => "given",
        }
    }
}

/// A [`Shard`] in `study.json`: its text `K/N`.
mod shard_text {
    use serde::{Deserialize, Deserializer, Serializer};

    use crate::study::scaling::Shard;

    pub fn serialize<S: Serializer>(shard: &Shard, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(shard)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Shard, D::Error> {
        let text = String::deserialize(d)?;
        Shard::parse(&text).map_err(serde::de::Error::custom)
    }
}

/// What defines a study, and the shard a folder holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Study {
    /// [`FORMAT`].
    pub format: String,
    /// The design's kind.
    pub kind: StudyKind,
    /// The factors' symbols, in column order.
    pub factors: Vec<String>,
    /// Each factor's range `[lower, upper]`.
    pub ranges: Vec<[f64; 2]>,
    /// A sweep's points per factor.
    pub points_per_factor: Option<usize>,
    /// A Saltelli design's base samples N.
    pub samples: Option<usize>,
    /// A Saltelli design's Sobol' seed.
    pub seed: Option<u32>,
    /// Points in the whole design.
    pub design_points: usize,
    /// The shard this folder holds, `K/N` in the file (`1/1`: the whole study).
    #[serde(with = "shard_text")]
    pub shard: Shard,
    /// The search settings.
    pub settings: Settings,
    /// The bootstrap of the indices (designs and given points).
    pub bootstrap: Option<BootstrapSettings>,
    /// Where the base parameters came from (informative; not compared).
    pub params_source: String,
    /// Every base parameter, by path.
    pub params: BTreeMap<String, f64>,
    /// The base set's friction law of each system's worm contact, by path
    /// (`eps.worm_drive.friction_law` ...: `tanh` or `lugre`), when any is not tanh; absent (and
    /// not written) for a set with the tanh law everywhere, the studies before the key existed.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub friction_laws: BTreeMap<String, String>,
}

/// The friction laws of `base` as `study.json` records them ([`Study::friction_laws`]).
fn friction_laws(base: &Parameters) -> BTreeMap<String, String> {
    if SystemKind::ALL
        .iter()
        .all(|&k| base.friction_law(k) == FrictionLaw::Tanh)
    {
        return BTreeMap::new();
    }
    SystemKind::ALL
        .iter()
        .map(|&k| (law_path(k), base.friction_law(k).to_string()))
        .collect()
}

impl Study {
    /// The study of `design` on `base` with `config` (and the indices' `bootstrap`), for `shard`.
    pub fn new(
        design: &Design,
        base: &Parameters,
        source: &str,
        config: &ScalingConfig,
        bootstrap: Option<Bootstrap>,
        shard: Shard,
    ) -> Self {
        let (kind, points_per_factor, samples, seed) = match design.kind {
            DesignKind::Sweep { points } => (StudyKind::Sweep, Some(points), None, None),
            DesignKind::Saltelli { samples, seed } => (StudyKind::Design, None, Some(samples), Some(seed)),
            DesignKind::Given => (StudyKind::Given, None, None, None),
        };
        Self {
            format: FORMAT.into(),
            kind,
            factors: design.factors.iter().map(|f| f.symbol().to_string()).collect(),
            ranges: design.ranges.iter().map(|r| [r.lower, r.upper]).collect(),
            points_per_factor,
            samples,
            seed,
            design_points: design.len(),
            shard,
            settings: Settings::of(config),
            bootstrap: bootstrap.map(Into::into),
            params_source: source.into(),
            params: base.entries().into_iter().map(|(path, v, _)| (path, v)).collect(),
            friction_laws: friction_laws(base),
        }
    }

    /// The factors.
    pub fn factors(&self) -> Result<Vec<Factor>> {
        self.factors.iter().map(|f| f.parse::<Factor>()).collect()
    }

    /// Whether `other` is the same study but for the shard and the informative fields (where
    /// the parameters came from): what must agree for two shards to fit together.
    pub fn same_study(&self, other: &Study) -> bool {
        let aligned = Study {
            shard: other.shard,
            params_source: other.params_source.clone(),
            ..self.clone()
        };
        aligned == *other
    }

    /// The base parameter set: the embedded set with every recorded value, `eps` and
    /// `excitation` first, then the `hwa`/`rwa` values that differ from what they inherit; the
    /// friction laws likewise.
    pub fn base(&self) -> Result<Parameters> {
        let mut p = Parameters::embedded();
        for kind in SystemKind::ALL {
            let path = law_path(kind);
            let Some(name) = self.friction_laws.get(&path) else {
                continue;
            };
            let law: FrictionLaw = name.parse().map_err(|_| {
                malformed(
                    STUDY_JSON,
                    format!("{path} = \"{name}\": expected \"tanh\" or \"lugre\""),
                )
            })?;
            if kind == SystemKind::Eps || p.friction_law(kind) != law {
                p.set_friction_law(kind, law);
            }
        }
        let mut later = Vec::new();
        for (path, &v) in &self.params {
            if path.starts_with("eps.") || path.starts_with("excitation.") {
                p.set(path, v).map_err(|e| bad_parameter(path, e))?;
            } else {
                later.push((path, v));
            }
        }
        for (path, v) in later {
            if p.get(path).map_err(|e| bad_parameter(path, e))? != v {
                p.set(path, v).map_err(|e| bad_parameter(path, e))?;
            }
        }
        Ok(p)
    }

    /// Rebuilds the design (sweeps and Saltelli designs; a given design needs its points).
    pub fn design(&self, base: &Parameters, given: Option<Vec<Vec<f64>>>) -> Result<Design> {
        let factors = self.factors()?;
        if factors.len() != self.ranges.len() {
            return Err(malformed(STUDY_JSON, "one range per factor expected".into()));
        }
        let with_ranges = || -> Result<Vec<(Factor, Range)>> {
            factors
                .iter()
                .zip(&self.ranges)
                .map(|(&f, r)| Ok((f, Range::new(r[0], r[1])?)))
                .collect()
        };
        let design = match (self.kind, self.points_per_factor, self.samples, self.seed) {
            (StudyKind::Sweep, Some(points), _, _) => Design::sweep(base, &with_ranges()?, points)?,
            (StudyKind::Design, _, Some(samples), Some(seed)) => {
                Design::saltelli(base, &with_ranges()?, samples, seed)?
            }
            (StudyKind::Given, _, _, _) => {
                let values = given.ok_or_else(|| malformed(STUDY_JSON, "a given design needs its points".into()))?;
                Design::given(base, &factors, values)?
            }
            (kind, ..) => return Err(malformed(STUDY_JSON, format!("an incomplete `{}` study", kind.name()))),
        };
        if design.len() != self.design_points {
            return Err(malformed(
                STUDY_JSON,
                format!(
                    "the design rebuilt has {} points, the file says {}",
                    design.len(),
                    self.design_points
                ),
            ));
        }
        Ok(design)
    }
}

/// A base parameter of `study.json` that the parameter set refuses.
fn bad_parameter(path: &str, e: Error) -> Error {
    malformed(STUDY_JSON, format!("parameter {path}: {e}"))
}

/// The text of `study.json`: `{"study": …, "summary": …}`, pretty-printed, the study's keys (and
/// every object's) in alphabetical order.
///
/// # Errors
///
/// [`Error::Malformed`] if `summary` cannot be written as JSON (a map with keys that are not
/// strings).
pub fn study_json(study: &Study, summary: &impl Serialize) -> Result<String> {
    let text = |e: serde_json::Error| malformed(STUDY_JSON, e.to_string());
    let doc = serde_json::json!({
        "study": serde_json::to_value(study).map_err(text)?,
        "summary": serde_json::to_value(summary).map_err(text)?,
    });
    serde_json::to_string_pretty(&doc).map_err(text)
}

/// The study of a `study.json`'s text (the summary is not read); `file` names it in errors.
///
/// # Errors
///
/// [`Error::Malformed`] when the text is not a scaling study's JSON or its format is not
/// [`FORMAT`].
pub fn parse_study_json(text: &str, file: &str) -> Result<Study> {
    #[derive(Deserialize)]
    struct Doc {
        study: Study,
    }
    let doc: Doc = serde_json::from_str(text).map_err(|e| malformed(file, format!("not a scaling study.json: {e}")))?;
    if doc.study.format != FORMAT {
        return Err(malformed(
            file,
            format!("format `{}`, expected `{FORMAT}`", doc.study.format),
        ));
    }
    Ok(doc.study)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::scaling::Factor;

    /// A sweep of two factors over three points on the embedded set, shard 2/3.
    fn sweep_study() -> (Study, Design, Parameters) {
        let base = Parameters::embedded();
        let ranges = [
            (Factor::ALL[0], Range::new(0.5, 2.0).unwrap()),
            (Factor::ALL[1], Range::new(0.8, 1.25).unwrap()),
        ];
        let design = Design::sweep(&base, &ranges, 3).unwrap();
        let shard = Shard::new(2, 3).unwrap();
        let study = Study::new(
            &design,
            &base,
            "params/paper.toml",
            &ScalingConfig::default(),
            Some(Bootstrap::default()),
            shard,
        );
        (study, design, base)
    }

    /// What `study_json` writes, `parse_study_json` reads back equal; the shard is its text
    /// `K/N`, the kind its name; and the design and the base set are rebuilt from it.
    #[test]
    fn a_study_reads_back_as_written_and_rebuilds_its_design() {
        let (study, design, base) = sweep_study();
        let text = study_json(&study, &serde_json::json!({"points": 6})).unwrap();
        assert!(
            text.contains("\"shard\": \"2/3\"") && text.contains("\"kind\": \"sweep\""),
            "{text}"
        );
        assert!(text.contains("\"summary\": {\n    \"points\": 6\n  }"), "{text}");
        let back = parse_study_json(&text, "a/study.json").unwrap();
        assert_eq!(back, study);
        assert_eq!(back.design(&back.base().unwrap(), None).unwrap().points, design.points);
        assert_eq!(back.base().unwrap(), base);
        assert_eq!(back.settings.config().unwrap(), ScalingConfig::default());
    }

    /// A LuGre base set's laws are recorded (each system's, so an hwa override of the eps law
    /// survives) and rebuilt; a tanh set records none, so its study.json is as before the key.
    #[test]
    fn the_friction_laws_of_the_base_set_are_recorded_and_rebuilt() {
        let (tanh_study, design, _) = sweep_study();
        assert!(tanh_study.friction_laws.is_empty());
        let text = study_json(&tanh_study, &serde_json::json!({})).unwrap();
        assert!(!text.contains("friction_law"), "{text}");
        let mut base = Parameters::embedded();
        base.set_friction_law(SystemKind::Eps, FrictionLaw::LuGre);
        base.set_friction_law(SystemKind::Hwa, FrictionLaw::Tanh);
        let study = Study::new(
            &design,
            &base,
            "lugre.toml",
            &ScalingConfig::default(),
            None,
            Shard::WHOLE,
        );
        let text = study_json(&study, &serde_json::json!({})).unwrap();
        let back = parse_study_json(&text, "study.json").unwrap();
        let rebuilt = back.base().unwrap();
        assert_eq!(rebuilt, base);
        assert_eq!(rebuilt.friction_law(SystemKind::Rwa), FrictionLaw::LuGre);
        assert_eq!(rebuilt.friction_law(SystemKind::Hwa), FrictionLaw::Tanh);
        assert!(!study.same_study(&tanh_study));
        let mut bad = back.clone();
        bad.friction_laws.insert(law_path(SystemKind::Eps), "coulomb".into());
        let e = bad.base().unwrap_err().to_string();
        assert!(
            e.contains("eps.worm_drive.friction_law") && e.contains("coulomb"),
            "{e}"
        );
    }

    /// Shards of one study agree but for the shard and where the parameters came from; a
    /// change of a setting makes another study.
    #[test]
    fn shards_are_the_same_study_and_a_setting_makes_another() {
        let (study, ..) = sweep_study();
        let other_shard = Study {
            shard: Shard::WHOLE,
            params_source: "elsewhere.toml".into(),
            ..study.clone()
        };
        assert!(study.same_study(&other_shard) && other_shard.same_study(&study));
        let mut other_settings = study.clone();
        other_settings.settings.criterion_pct *= 2.0;
        assert!(!study.same_study(&other_settings));
    }

    #[test]
    fn a_foreign_or_older_file_is_malformed() {
        let (study, ..) = sweep_study();
        let text = study_json(&study, &serde_json::Value::Null).unwrap();
        let older = text.replace(FORMAT, "steerfeel-scaling-study/1");
        let message = |t: &str| match parse_study_json(t, "d/study.json") {
            Err(e @ Error::Malformed { .. }) => e.to_string(),
            other => panic!("expected a malformed file, got {other:?}"),
        };
        assert_eq!(
            message(&older),
            "d/study.json: format `steerfeel-scaling-study/1`, expected `steerfeel-scaling-study/2`"
        );
        assert!(message("{}").starts_with("d/study.json: not a scaling study.json: missing field `study`"));
        let bad_shard = text.replace("\"2/3\"", "\"4/3\"");
        assert!(
            message(&bad_shard).contains("K/N with whole numbers 1 <= K <= N"),
            "{}",
            message(&bad_shard)
        );
    }
}
