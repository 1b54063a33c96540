//! `--params FILE`: the parameter set of every command (one declaration, flattened into each),
//! and `steerfeel params`, which prints it.

use std::path::PathBuf;

use anyhow::Result;
use steerfeel::Parameters;

/// The `--params` option.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct ParamsArg {
    /// Parameter file (default: the embedded params/paper.toml).
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
}

impl ParamsArg {
    /// Loads and validates `--params FILE`, or the embedded default set.
    pub fn load(&self) -> Result<Parameters> {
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

/// Options of `steerfeel params`.
#[derive(Debug, clap::Args)]
pub struct ParamsArgs {
    /// The parameter set to print: the embedded one as shipped, or a file loaded, validated and
    /// printed in full.
    #[command(flatten)]
    pub params: ParamsArg,
}

/// Runs `steerfeel params`: the embedded file verbatim, or the loaded set as documented TOML.
pub fn run(args: &ParamsArgs) -> Result<()> {
    match &args.params.params {
        None => crate::output::out!("{}", steerfeel::EMBEDDED_TOML)?,
        Some(_) => crate::output::out!("{}", args.params.load()?.to_documented_toml())?,
    }
    Ok(())
}
