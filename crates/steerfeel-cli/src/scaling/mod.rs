//! `steerfeel scaling`: the study of Eq. 5.3, s* = T_em'Amp / T_max as a function of the
//! HWA/EPS parameter ratios and the EPS-side factors (the library's [`steerfeel::scaling`]):
//! `sweep` (one factor at a time), `design` (Saltelli's design and the Sobol' indices), `eval`
//! (points given in a CSV file, e.g. SALib's), `merge` (shards into the whole study) and
//! `indices` (the indices of a study folder again).
//!
//! Every run writes into `--out DIR`: `points.csv` ([`points`]), `study.json` (the study,
//! the library's [`steerfeel::scaling::Study`], and its summary, [`report`]); a whole sweep also `scaling_sweep.{svg,png}`, a
//! whole design `indices.csv`, `indices.json` and `sobol_indices.{svg,png}`. Every input is
//! checked before the first simulation (exit code 2).

mod page;
mod points;
mod predict;
mod report;

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use steerfeel::scaling::{
    merge_shards, parse_study_json, run_design, study_indices, study_json, Bootstrap, Design, Factor, Range, Shard,
    SobolIndices, Study, StudyKind, STUDY_JSON,
};
use steerfeel::{Parameters, ScalingConfig};

use crate::output::{OutputPlan, OwnFiles, Transaction};
use crate::params::ParamsArg;
use crate::progress::{GlobalOptions, StudyBar};
use crate::search::SearchArgs;
use crate::solver::divergence_hint;
use crate::{figures, plot, BadInput};

/// Options of `steerfeel scaling`.
#[derive(Debug, clap::Args)]
pub struct ScalingArgs {
    /// What to run.
    #[command(subcommand)]
    pub command: ScalingCommand,
}

/// The subcommands of `steerfeel scaling`.
#[derive(Debug, clap::Subcommand)]
pub enum ScalingCommand {
    /// s* with one factor at a time over its range (log-spaced), the others at their base values.
    Sweep(SweepArgs),
    /// s* over Saltelli's design (Sobol' points) and its first-order and total Sobol' indices.
    Design(DesignArgs),
    /// s* at points given in a CSV file (a header of factor names, one row per point), e.g.
    /// SALib's samples; the indices too when the points have Saltelli's layout.
    Eval(EvalArgs),
    /// Merge the folders of the shards of one study into the whole study's outputs.
    Merge(MergeArgs),
    /// Compute the Sobol' indices of a whole design's folder (again, e.g. with other bootstrap settings).
    Indices(IndicesArgs),
    /// The predicted s* of one parameter set (reduced models and the fitted correction; about 5 ms),
    /// with `--verify` beside the searched one.
    Predict(predict::PredictArgs),
}

/// The factors and their range.
#[derive(Debug, Clone, clap::Args)]
pub struct FactorArgs {
    /// Factors, comma separated, by symbol or name: the ratios J_em, J_wg, J_ww, J_sw, k_ms, k_tb,
    /// c_em, c_ms, c_sw (HWA value / EPS value), and T_max (the EPS reference amplitude, for
    /// Eq. 5.3's T_em'/T_em), m_r, k_r, c_r (the EPS rack), as multiples of the base value
    /// [default: the nine ratios and T_max].
    #[arg(long, value_name = "A,B,...")]
    pub factors: Option<String>,
    /// The range of every factor, LOWER,UPPER, both > 0 (spread on a log scale).
    #[arg(
        long,
        value_name = "LOWER,UPPER",
        default_value = "0.25,4",
        allow_hyphen_values = true
    )]
    pub range: String,
}

impl FactorArgs {
    /// The factors with their range.
    fn factors(&self) -> Result<Vec<(Factor, Range)>> {
        let factors = match &self.factors {
            Some(list) => Factor::parse_list(list).with_context(|| format!("--factors {list}"))?,
            None => Factor::EQ_5_3.to_vec(),
        };
        let range = parse_range(&self.range)?;
        Ok(factors.into_iter().map(|f| (f, range)).collect())
    }
}

/// `LOWER,UPPER` as a checked range.
fn parse_range(text: &str) -> Result<Range> {
    let bad = |why: &str| BadInput(format!("--range {text}: {why}"));
    let bounds: Vec<&str> = text.split(',').map(str::trim).collect();
    let [lo, hi] = bounds.as_slice() else {
        return Err(bad("expected two bounds LOWER,UPPER").into());
    };
    let number = |s: &str| s.parse::<f64>().map_err(|_| bad(&format!("`{s}` is not a number")));
    let (lo, hi) = (number(lo)?, number(hi)?);
    Range::new(lo, hi).with_context(|| format!("--range {text}"))
}

/// The options of every run: parameters, solver and search settings, outputs, shard.
#[derive(Debug, Clone, clap::Args)]
pub struct RunArgs {
    /// The base parameter set.
    #[command(flatten)]
    pub params: ParamsArg,
    /// The search's solver and settings.
    #[command(flatten)]
    pub search: SearchArgs,
    /// Write points.csv, study.json and the figures (and a design's indices) into DIR.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Evaluate only shard K of N: the points i with i % N = K - 1 (needs --out; `merge` joins
    /// the shards' folders).
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Print the summary as one JSON object on stdout instead of text.
    #[arg(long)]
    pub json: bool,
}

impl RunArgs {
    fn config(&self) -> Result<ScalingConfig> {
        Ok(ScalingConfig::from(&self.search.experiment_config(Vec::new())?))
    }

    fn shard(&self) -> Result<Shard> {
        match &self.shard {
            None => Ok(Shard::WHOLE),
            Some(text) => {
                let shard = Shard::parse(text).with_context(|| format!("--shard {text}"))?;
                if self.out.is_none() {
                    return Err(BadInput(format!("--shard {text} needs --out DIR (merge reads the folders)")).into());
                }
                Ok(shard)
            }
        }
    }
}

/// The bootstrap of the indices' confidence intervals (`merge` and `indices` default to the
/// study's own).
#[derive(Debug, Clone, clap::Args)]
pub struct BootstrapArgs {
    /// Bootstrap resamples of the confidence intervals [default: 1000].
    #[arg(long)]
    pub resamples: Option<usize>,
    /// Confidence level of the intervals, strictly between 0 and 1 [default: 0.95].
    #[arg(long)]
    pub confidence: Option<f64>,
    /// Seed of the bootstrap resampling [default: 0].
    #[arg(long)]
    pub bootstrap_seed: Option<u64>,
}

impl BootstrapArgs {
    /// The bootstrap of `samples` base samples: the options given, the others from
    /// `defaults`, checked before any work ([`Bootstrap::check`]; the message names the option).
    fn bootstrap(&self, defaults: Bootstrap, samples: usize) -> Result<Bootstrap> {
        let b = Bootstrap {
            resamples: self.resamples.unwrap_or(defaults.resamples),
            confidence: self.confidence.unwrap_or(defaults.confidence),
            seed: self.bootstrap_seed.unwrap_or(defaults.seed),
        };
        b.check(samples)
            .with_context(|| match (self.resamples, self.confidence) {
                (Some(r), _) if r < 2 || b.confidence.is_finite() && b.confidence > 0.0 && b.confidence < 1.0 => {
                    format!("--resamples {r}")
                }
                (_, Some(c)) => format!("--confidence {}", steerfeel::Num(c)),
                _ => "the bootstrap".to_string(),
            })?;
        Ok(b)
    }
}

/// Options of `steerfeel scaling sweep`.
#[derive(Debug, clap::Args)]
pub struct SweepArgs {
    /// The factors and their range.
    #[command(flatten)]
    pub factors: FactorArgs,
    /// Values per factor, log-spaced over the range (1 is added when the range holds it and
    /// they miss it).
    #[arg(long, default_value_t = 9)]
    pub points: usize,
    /// Parameters, solver, outputs.
    #[command(flatten)]
    pub run: RunArgs,
}

/// Options of `steerfeel scaling design`.
#[derive(Debug, clap::Args)]
pub struct DesignArgs {
    /// The factors and their range.
    #[command(flatten)]
    pub factors: FactorArgs,
    /// Base samples N of Saltelli's design (N (k + 2) points for k factors; a power of 2 keeps
    /// the Sobol' points balanced).
    #[arg(long, default_value_t = 64)]
    pub samples: usize,
    /// Seed of the Sobol' sequence's Owen scrambling.
    #[arg(long, default_value_t = 0)]
    pub seed: u32,
    /// The confidence intervals.
    #[command(flatten)]
    pub bootstrap: BootstrapArgs,
    /// Parameters, solver, outputs.
    #[command(flatten)]
    pub run: RunArgs,
}

/// Options of `steerfeel scaling eval`.
#[derive(Debug, clap::Args)]
pub struct EvalArgs {
    /// The points: a CSV file with a header of factor names (as --factors takes them) and one
    /// row of values per point.
    #[arg(long, value_name = "FILE.csv")]
    pub points: PathBuf,
    /// The confidence intervals (when the points have Saltelli's layout).
    #[command(flatten)]
    pub bootstrap: BootstrapArgs,
    /// Parameters, solver, outputs.
    #[command(flatten)]
    pub run: RunArgs,
}

/// Options of `steerfeel scaling merge`.
#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// Where to write the whole study's outputs.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// The shards' --out folders, every shard of the study once, in any order.
    #[arg(value_name = "SHARD_DIR", required = true)]
    pub shards: Vec<PathBuf>,
    /// The confidence intervals (designs).
    #[command(flatten)]
    pub bootstrap: BootstrapArgs,
    /// Print the summary as one JSON object on stdout instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Options of `steerfeel scaling indices`.
#[derive(Debug, clap::Args)]
pub struct IndicesArgs {
    /// A whole design's folder (a run without --shard, or merge's --out).
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,
    /// Where to write indices.csv, indices.json and the figure [default: DIR].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// The confidence intervals.
    #[command(flatten)]
    pub bootstrap: BootstrapArgs,
    /// Print the indices as one JSON object on stdout instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Runs `steerfeel scaling`.
pub fn run(args: &ScalingArgs, global: GlobalOptions) -> Result<()> {
    match &args.command {
        ScalingCommand::Sweep(a) => {
            let (base, config, shard) = prepare(&a.run)?;
            let design = Design::sweep(&base, &a.factors.factors()?, a.points)
                .with_context(|| format!("--points {}", a.points))?;
            let tx = begin(&a.run, OutputPlan::new())?;
            evaluate(&design, &base, &config, shard, &a.run, None, tx, global)
        }
        ScalingCommand::Design(a) => {
            let (base, config, shard) = prepare(&a.run)?;
            let bootstrap = a.bootstrap.bootstrap(Bootstrap::default(), a.samples)?;
            let design = Design::saltelli(&base, &a.factors.factors()?, a.samples, a.seed)
                .with_context(|| format!("--samples {}", a.samples))?;
            let tx = begin(&a.run, OutputPlan::new())?;
            evaluate(&design, &base, &config, shard, &a.run, Some(bootstrap), tx, global)
        }
        ScalingCommand::Eval(a) => {
            let (base, config, shard) = prepare(&a.run)?;
            let tx = begin(&a.run, OutputPlan::new().input("--points", &a.points))?;
            let design = given_design(&a.points, &base)?;
            let samples = design.saltelli_samples().unwrap_or(0);
            let bootstrap = a.bootstrap.bootstrap(Bootstrap::default(), samples)?;
            evaluate(&design, &base, &config, shard, &a.run, Some(bootstrap), tx, global)
        }
        ScalingCommand::Merge(a) => merge(a),
        ScalingCommand::Indices(a) => indices(a),
        ScalingCommand::Predict(a) => predict::run(a, global),
    }
}

/// The base set, the search settings and the shard, all checked.
fn prepare(run: &RunArgs) -> Result<(Parameters, ScalingConfig, Shard)> {
    let shard = run.shard()?;
    let config = run.config()?;
    // Any friction law: s* is searched on the full models of the set's laws, study.json records
    // the laws, and a LuGre point's `s_predicted` is empty (the closed form is the tanh law's).
    let params = run.params.load()?;
    Ok((params, config, shard))
}

/// A design of the points in a CSV file (header: factor names).
fn given_design(path: &Path, base: &Parameters) -> Result<Design> {
    let text = std::fs::read(path).map_err(|e| BadInput(format!("{}: cannot read: {e}", path.display())))?;
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text.as_slice());
    let header = reader
        .headers()
        .map_err(|e| BadInput(format!("{}: no CSV header ({e})", path.display())))?
        .clone();
    let factors = header
        .iter()
        .map(|name| name.parse::<Factor>())
        .collect::<steerfeel::Result<Vec<Factor>>>()
        .with_context(|| format!("{}: header", path.display()))?;
    let mut values = Vec::new();
    for (line, record) in reader.records().enumerate() {
        // A short or long row is the file's fault (exit 2), as in `merge`.
        let record = record.map_err(|e| BadInput(format!("{}: row {}: {e}", path.display(), line + 1)))?;
        let row = record
            .iter()
            .map(|v| {
                v.parse::<f64>()
                    .map_err(|_| BadInput(format!("{}: row {}: `{v}` is not a number", path.display(), line + 1)))
            })
            .collect::<std::result::Result<Vec<f64>, BadInput>>()?;
        values.push(row);
    }
    Design::given(base, &factors, values).with_context(|| path.display().to_string())
}

/// The files a study writes into its folder, any study ([`OwnFiles`]).
fn own_files() -> OwnFiles {
    OwnFiles::new(
        &["points.csv", STUDY_JSON, "indices.csv", "indices.json", "report.html"],
        &figures::scaling::STEMS,
    )
}

/// The files `scaling indices` adds to a study's folder ([`OwnFiles`]; never its points or
/// study).
fn page_files() -> OwnFiles {
    OwnFiles::new(
        &["indices.csv", "indices.json", "report.html"],
        &figures::scaling::STEMS,
    )
}

/// The output transaction of a run: `inputs` (the command's own, `eval --points`), the
/// parameter file and the `--out` folder, checked before any work.
fn begin(run: &RunArgs, inputs: OutputPlan) -> Result<Transaction> {
    let mut plan = inputs.input_if("--params", run.params.params.as_deref());
    if let Some(dir) = &run.out {
        plan = plan.folder("--out", dir, own_files());
    }
    plan.begin()
}

/// Evaluates the design's points of `shard` and writes the outputs through `tx` (from
/// [`begin`]), then prints the summary.
#[allow(clippy::too_many_arguments)]
fn evaluate(
    design: &Design,
    base: &Parameters,
    config: &ScalingConfig,
    shard: Shard,
    run: &RunArgs,
    bootstrap: Option<Bootstrap>,
    mut tx: Transaction,
    global: GlobalOptions,
) -> Result<()> {
    let bar = StudyBar::new(global);
    let results = run_design(base, design, config, shard, &bar)?;
    bar.finish();
    let study = Study::new(design, base, &run.params.source(), config, bootstrap, shard);
    let indices = match bootstrap {
        Some(b) if shard.is_whole() && design.saltelli_samples().is_some() => {
            Some(study_indices(design, &results, &b).map_err(anyhow::Error::from))
        }
        _ => None,
    };
    if let Some(dir) = &run.out {
        write_outputs(dir, &study, design, &results, indices.as_ref(), &mut tx)?;
    }
    tx.commit()?;
    print_summary(&study, design, &results, indices.as_ref(), run.json)?;
    let diverged = results.iter().any(|r| match &r.outcome {
        steerfeel::scaling::Outcome::Failed(reason) => reason.contains("diverged"),
        _ => false,
    });
    if diverged {
        eprintln!("steerfeel: some points diverged; {}", divergence_hint(&config.solver));
    }
    Ok(())
}

/// Writes `points.csv`, `study.json`, and for a whole study its pages ([`write_pages`]).
fn write_outputs(
    dir: &Path,
    study: &Study,
    design: &Design,
    results: &[steerfeel::scaling::PointResult],
    indices: Option<&Result<SobolIndices>>,
    tx: &mut Transaction,
) -> Result<()> {
    tx.write(
        &dir.join("points.csv"),
        &steerfeel::scaling::points_csv(design, results)?,
    )?;
    let text = study_json(study, &report::summary_json(design, results, indices))?;
    tx.write(&dir.join(STUDY_JSON), text.as_bytes())?;
    if study.shard != Shard::WHOLE {
        return Ok(());
    }
    write_pages(dir, study, design, results, indices, tx)
}

/// Writes a whole study's figures (`scaling_sweep` for a sweep, `sobol_indices` with
/// `indices.csv` and `indices.json` for a design, `scaling_prediction` for either, each as SVG
/// and PNG) and `report.html` into `dir`, a folder of the transaction `tx`.
fn write_pages(
    dir: &Path,
    study: &Study,
    design: &Design,
    results: &[steerfeel::scaling::PointResult],
    indices: Option<&Result<SobolIndices>>,
    tx: &mut Transaction,
) -> Result<()> {
    let mut figures = Vec::new();
    if matches!(design.kind, steerfeel::scaling::DesignKind::Sweep { .. }) {
        figures.push(figures::scaling::sweep_figure(design, results));
    }
    if let Some(Ok(i)) = indices {
        tx.write(&dir.join("indices.csv"), &report::indices_csv(design, i)?)?;
        tx.write(
            &dir.join("indices.json"),
            serde_json::to_string_pretty(&steerfeel::scaling::indices_json(design, i))?.as_bytes(),
        )?;
        figures.push(figures::scaling::indices_figure(design, i));
    }
    figures.extend(figures::scaling::prediction_figure(results));
    let mut drawn = Vec::new();
    for fig in figures {
        let svg = plot::stage_figure(&fig, dir, tx)?;
        drawn.push((fig, svg));
    }
    let html = page::study_html(&page::StudyPage {
        study,
        design,
        results,
        indices,
        base: &study.base()?,
        command_line: &crate::html::command_line(std::env::args()),
        figures: &drawn,
    });
    tx.write(&dir.join("report.html"), html.as_bytes())
}

/// Prints the summary: text, or with `json` the study (without its parameter list) and summary.
fn print_summary(
    study: &Study,
    design: &Design,
    results: &[steerfeel::scaling::PointResult],
    indices: Option<&Result<SobolIndices>>,
    json: bool,
) -> Result<()> {
    if json {
        let mut s = serde_json::to_value(study)?;
        if let Some(o) = s.as_object_mut() {
            o.remove("params");
        }
        let doc = serde_json::json!({"study": s, "summary": report::summary_json(design, results, indices)});
        crate::output::out!("{}\n", serde_json::to_string_pretty(&doc)?)?;
    } else {
        crate::output::out!("{}", report::text(design, results, indices))?;
    }
    Ok(())
}

/// A study folder read back: its study, design and results.
struct Folder {
    study: Study,
    design: Design,
    results: Vec<steerfeel::scaling::PointResult>,
}

/// Reads `dir/study.json`.
fn read_study(dir: &Path) -> Result<Study> {
    let path = dir.join(STUDY_JSON);
    let text = std::fs::read_to_string(&path).map_err(|e| {
        BadInput(format!(
            "{}: cannot read ({e}); is {} the --out of a scaling run?",
            path.display(),
            dir.display()
        ))
    })?;
    Ok(parse_study_json(&text, &path.display().to_string())?)
}

/// The base samples of a study's Saltelli design (its points over k + 2), 0 for a sweep.
fn base_samples(study: &Study) -> usize {
    match study.kind {
        StudyKind::Sweep => 0,
        _ => study.design_points / (study.factors.len() + 2),
    }
}

/// Runs `steerfeel scaling merge`.
fn merge(args: &MergeArgs) -> Result<()> {
    // Before any reading: the output is none of the shards (`--out A A B` once overwrote A).
    let mut plan = OutputPlan::new();
    for dir in &args.shards {
        plan = plan.input("SHARD_DIR", dir);
    }
    let mut tx = plan.folder("--out", &args.out, own_files()).begin()?;
    let mut studies = Vec::new();
    for dir in &args.shards {
        let study = read_study(dir)?;
        let rows = points::read(&dir.join("points.csv"), &study.factors)?;
        studies.push((dir, study, rows));
    }
    let first = studies[0].1.clone();
    for (dir, study, _) in &studies[1..] {
        if !study.same_study(&first) {
            return Err(BadInput(format!(
                "{} and {} hold shards of different studies (design, ranges, settings or parameters differ)",
                args.shards[0].display(),
                dir.display()
            ))
            .into());
        }
    }
    let bootstrap = args.bootstrap.bootstrap(
        first.bootstrap.map_or(Bootstrap::default(), Into::into),
        base_samples(&first),
    )?;
    let base = first.base()?;
    let mut shards = Vec::new();
    let mut given: Vec<Option<Vec<f64>>> = vec![None; first.design_points];
    for (dir, study, rows) in &studies {
        let shard = study.shard;
        for row in rows {
            if let Some(slot) = given.get_mut(row.index) {
                *slot = Some(row.values.clone());
            }
        }
        shards.push((shard, dir, rows));
    }
    let parts = shards
        .iter()
        .map(|(shard, _, rows)| (*shard, rows.iter().map(|r| r.result.clone()).collect()))
        .collect();
    let results = merge_shards(first.design_points, parts).context("merge")?;
    let values = (first.kind == StudyKind::Given).then(|| given.into_iter().flatten().collect());
    let design = first.design(&base, values)?;
    for (_, dir, rows) in &shards {
        points::check_against(rows, &design, &dir.join("points.csv"))?;
    }
    let rebuilt = Study {
        shard: Shard::WHOLE,
        bootstrap: first.bootstrap.map(|_| bootstrap.into()),
        ..first.clone()
    };
    let described = Study::new(&design, &base, "", &first.settings.config()?, None, Shard::WHOLE);
    let same = Study {
        bootstrap: rebuilt.bootstrap,
        ..described
    };
    if !rebuilt.same_study(&same) {
        return Err(BadInput("the shards' study.json does not describe their points".into()).into());
    }
    let folder = Folder {
        study: rebuilt,
        design,
        results,
    };
    let indices = folder
        .design
        .saltelli_samples()
        .map(|_| study_indices(&folder.design, &folder.results, &bootstrap).map_err(anyhow::Error::from));
    write_outputs(
        &args.out,
        &folder.study,
        &folder.design,
        &folder.results,
        indices.as_ref(),
        &mut tx,
    )?;
    tx.commit()?;
    print_summary(
        &folder.study,
        &folder.design,
        &folder.results,
        indices.as_ref(),
        args.json,
    )
}

/// Runs `steerfeel scaling indices`.
fn indices(args: &IndicesArgs) -> Result<()> {
    // Before any work: into DIR itself its pages are added (its points and study kept), into
    // another folder they replace it.
    let out = args.out.as_deref().unwrap_or(&args.dir);
    let in_place = std::fs::canonicalize(out).ok() == std::fs::canonicalize(&args.dir).ok();
    let plan = OutputPlan::new().input("DIR", &args.dir);
    let mut tx = if in_place {
        plan.folder_update("--out", out, page_files())
    } else {
        plan.folder("--out", out, page_files())
    }
    .begin()?;
    let study = read_study(&args.dir)?;
    let bootstrap = args.bootstrap.bootstrap(
        study.bootstrap.map_or(Bootstrap::default(), Into::into),
        base_samples(&study),
    )?;
    if study.shard != Shard::WHOLE {
        return Err(BadInput(format!(
            "{} holds shard {} only: merge the shards first",
            args.dir.display(),
            study.shard
        ))
        .into());
    }
    let path = args.dir.join("points.csv");
    let rows = points::read(&path, &study.factors)?;
    let base = study.base()?;
    let values = (study.kind == StudyKind::Given).then(|| rows.iter().map(|r| r.values.clone()).collect());
    let design = study.design(&base, values)?;
    points::check_against(&rows, &design, &path)?;
    let results: Vec<_> = rows.into_iter().map(|r| r.result).collect();
    let indices: Result<SobolIndices> = Ok(study_indices(&design, &results, &bootstrap)?);
    write_pages(out, &study, &design, &results, Some(&indices), &mut tx)?;
    tx.commit()?;
    match (&indices, args.json) {
        (Ok(i), true) => crate::output::out!(
            "{}\n",
            serde_json::to_string_pretty(&steerfeel::scaling::indices_json(&design, i))?
        )?,
        _ => crate::output::out!("{}", report::text(&design, &results, Some(&indices)))?,
    }
    Ok(())
}
