//! `--params FILE`: the parameter set of every command (one declaration, flattened into each),
//! `--car FILE`: the car file of `steerfeel feel`, and `steerfeel params`, which prints either.

use std::path::PathBuf;

use anyhow::Result;
use steerfeel::{CarParams, Parameters};

/// The `--params` option.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct ParamsArg {
    /// Parameter file (default: the embedded params/paper.toml).
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
}

/// The parameter file the command loaded ([`ParamsArg::load`]), for [`name_the_file`].
static LOADED: std::sync::OnceLock<String> = std::sync::OnceLock::new();

impl ParamsArg {
    /// Loads and validates `--params FILE`, or the embedded default set.
    pub fn load(&self) -> Result<Parameters> {
        let _ = LOADED.set(self.source());
        Ok(match &self.params {
            Some(path) => Parameters::from_file(path)?,
            None => Parameters::embedded(),
        })
    }

    /// Where the parameters come from: the file as given, or the embedded set's name.
    pub fn source(&self) -> String {
        self.params
            .as_ref()
            .map_or(steerfeel::EMBEDDED_NAME.to_string(), |p| p.display().to_string())
    }
}

/// `err` with the parameter file it is about in front, when its library error is a check of a
/// parameter's value made after reading (`invalid setting `excitation.duration` = 4072`, from
/// the search's horizon) and the command loaded a parameter file: such checks know the key, not
/// the file. Every error goes through here once, in `main`, so no command can skip it.
pub fn name_the_file(err: anyhow::Error) -> anyhow::Error {
    let about_a_key = err.chain().any(|cause| {
        matches!(
            cause.downcast_ref::<steerfeel::Error>().map(steerfeel::Error::root),
            Some(steerfeel::Error::InvalidSetting { name, .. }) if Parameters::spec(name).is_ok()
        )
    });
    match LOADED.get() {
        Some(file) if about_a_key && !format!("{err:#}").contains(file.as_str()) => err.context(file.clone()),
        _ => err,
    }
}

/// The `--car` option: the closed-loop cars' file.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct CarArg {
    /// Car file: the EPS's assist, the road, the SBW's ratio, bus and controllers (default: the
    /// embedded params/car.toml; `steerfeel params --car` prints it).
    #[arg(long, value_name = "FILE")]
    pub car: Option<PathBuf>,
}

impl CarArg {
    /// Loads and validates `--car FILE`, or the embedded default car.
    pub fn load(&self) -> Result<CarParams> {
        Ok(match &self.car {
            Some(path) => steerfeel::read_car_params(path)?,
            None => steerfeel::embedded_car_params(),
        })
    }

    /// Where the car comes from: the file as given, or the embedded file's name.
    pub fn source(&self) -> String {
        self.car
            .as_ref()
            .map_or(steerfeel::EMBEDDED_CAR_NAME.to_string(), |p| p.display().to_string())
    }
}

/// Options of `steerfeel params`.
#[derive(Debug, clap::Args)]
pub struct ParamsArgs {
    /// The parameter set to print: the embedded one as shipped, or a file loaded, validated and
    /// printed in full.
    #[command(flatten)]
    pub params: ParamsArg,
    /// Print the car file of `steerfeel feel` instead: the embedded params/car.toml as shipped,
    /// or FILE loaded, validated and printed in full.
    #[arg(long, value_name = "FILE", num_args = 0..=1, conflicts_with = "params")]
    pub car: Option<Option<PathBuf>>,
}

/// Runs `steerfeel params`: the embedded file verbatim, or the loaded set as documented TOML (the
/// parameter set, or with `--car` the car file).
pub fn run(args: &ParamsArgs) -> Result<()> {
    match (&args.car, &args.params.params) {
        (Some(None), _) => crate::output::out!("{}", steerfeel::EMBEDDED_CAR_TOML)?,
        (Some(Some(path)), _) => {
            crate::output::out!("{}", steerfeel::car_params_toml(&steerfeel::read_car_params(path)?))?
        }
        (None, None) => crate::output::out!("{}", steerfeel::EMBEDDED_TOML)?,
        (None, Some(_)) => crate::output::out!("{}", args.params.load()?.to_documented_toml())?,
    }
    Ok(())
}
