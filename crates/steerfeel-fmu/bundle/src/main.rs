//! `steerfeel-fmu --system eps|hwa|rwa|sbw-car|hwa-controller [--fmi-version 3|2] --out FILE.fmu`:
//! builds the FMU of one steering model, of the SBW car or of the HWA's controller, FMI 3.0 (the
//! default) or FMI 2.0.
//!
//! cargo-fmi's `bundle` (run in-process, release profile) builds the model's shared library
//! (`fmus/<system>`) and packs it with the modelDescription.xml it derives from the library's
//! variables; this command then completes that description with what cargo-fmi 0.3.0 cannot write
//! (units, log categories, the absent capabilities declared `false`: see
//! `steerfeel_fmu::description::complete`), drops the generation date, and writes the FMU with
//! fixed zip timestamps, so the same sources and toolchain give the same file. Written to a
//! temporary file beside `--out`, then renamed. Exit codes: 0 done, 1 failed, 2 bad usage.
//!
//! `--fmi-version 2`: the same build, then an FMI 2.0 FMU of the same shared library (it exports
//! the `fmi2*` functions beside the `fmi3*` ones): `binaries/linux64/<modelIdentifier>.so` (FMI
//! 2.0's platform folder names) and the FMI 2.0 modelDescription.xml that
//! `steerfeel_fmu::fmi2::description` generates from the same variable table, with the 3.0
//! description's DefaultExperiment (the `fmus/` crate's `package.metadata.fmu`).

use std::fs::File;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use clap::Parser;
use fmi::schema::fmi3::Fmi3ModelDescription;
use steerfeel_fmu::description::complete;
use steerfeel_fmu::{Layout, Subject, SystemKind};
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipArchive, ZipWriter};

/// The systems, as `steerfeel simulate --system` names them.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
enum System {
    /// Column EPS, 5 DOF.
    Eps,
    /// SBW hand wheel actuator (HWA), 4 DOF.
    Hwa,
    /// SBW road wheel actuator (RWA), 4 DOF.
    Rwa,
    /// The SBW car's closed loop (HWA, RWA, bus, controllers, road), co-simulation.
    SbwCar,
    /// The SBW HWA's controller alone (beside a real HWA), co-simulation.
    HwaController,
}

impl System {
    fn subject(self) -> Subject {
        match self {
            System::Eps => Subject::Model(SystemKind::Eps),
            System::Hwa => Subject::Model(SystemKind::Hwa),
            System::Rwa => Subject::Model(SystemKind::Rwa),
            System::SbwCar => Subject::SbwCar,
            System::HwaController => Subject::HwaController,
        }
    }
}

/// The FMI versions an FMU can be built for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum FmiVersion {
    /// FMI 3.0.
    #[value(name = "3")]
    V3,
    /// FMI 2.0.
    #[value(name = "2")]
    V2,
}

/// Builds the FMI 3.0 or FMI 2.0 FMU (co-simulation and model exchange) of one steerfeel model.
#[derive(Debug, Parser)]
#[command(name = "steerfeel-fmu", version)]
struct Args {
    /// Which model.
    #[arg(long, value_enum)]
    system: System,
    /// The FMI version of the FMU.
    #[arg(long, value_enum, default_value = "3")]
    fmi_version: FmiVersion,
    /// The FMU file to write (e.g. eps.fmu).
    #[arg(long, value_name = "FILE.fmu")]
    out: PathBuf,
}

fn main() -> ExitCode {
    let args = Args::parse();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("steerfeel-fmu: error: {e:#}");
            ExitCode::from(1)
        }
    }
}

/// The workspace of the FMU crates (this package's parent).
fn workspace_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn run(args: &Args) -> Result<()> {
    let subject = args.system.subject();
    let package = format!("steerfeel-fmu-{}", subject.name().replace('_', "-"));
    // Absolute before entering the FMU workspace (cargo-fmi works in the current directory).
    let out = std::path::absolute(&args.out).with_context(|| format!("{}: not a usable path", args.out.display()))?;
    let workspace = workspace_dir();
    std::env::set_current_dir(&workspace)
        .with_context(|| format!("{}: cannot enter the FMU workspace", workspace.display()))?;
    let metadata = cargo_metadata::MetadataCommand::new()
        .no_deps()
        .exec()
        .context("cargo metadata of the FMU workspace")?;
    let built = metadata
        .target_directory
        .as_std_path()
        .join("fmu")
        .join(format!("steerfeel_{}.fmu", subject.name()));
    cargo_fmi::entrypoint_from(["cargo-fmi", "bundle", "--package", package.as_str(), "--release"])
        .with_context(|| format!("cargo fmi bundle --package {package} --release"))?;
    let (fmu, version) = match args.fmi_version {
        FmiVersion::V3 => (
            rewrite(&built, Layout::of(subject)).with_context(|| format!("{}: completing the FMU", built.display()))?,
            "3.0",
        ),
        FmiVersion::V2 => (
            fmi2_fmu(&built, subject)
                .with_context(|| format!("{}: the FMI 2.0 FMU of its library", built.display()))?,
            "2.0",
        ),
    };
    write_whole(&out, &fmu)?;
    let interfaces = if subject.model_exchange() {
        "co-simulation and model exchange"
    } else {
        "co-simulation"
    };
    println!(
        "{}: {} FMU (FMI {version}, {interfaces})",
        args.out.display(),
        subject.title()
    );
    Ok(())
}

/// FMI 2.0's platform folder (`binaries/<folder>/`) of an FMI 3.0 one (`<arch>-<os>`).
fn fmi2_platform(fmi3_folder: &str) -> Result<&'static str> {
    Ok(match fmi3_folder {
        "x86_64-linux" => "linux64",
        "x86-linux" => "linux32",
        "x86_64-windows" => "win64",
        "x86-windows" => "win32",
        "x86_64-darwin" | "aarch64-darwin" => "darwin64",
        other => {
            bail!("binaries/{other}/: FMI 2.0 has no platform folder for it (linux64, linux32, win64, win32, darwin64)")
        }
    })
}

/// The FMI 2.0 FMU of the shared library in the FMI 3.0 FMU at `path`: that library under FMI
/// 2.0's platform folder, and the FMI 2.0 modelDescription.xml of `subject` with the 3.0 one's
/// DefaultExperiment; fixed zip timestamps, as for 3.0.
fn fmi2_fmu(path: &Path, subject: Subject) -> Result<Vec<u8>> {
    use steerfeel_fmu::fmi2::description::{DefaultExperiment, Description2};
    let mut archive = ZipArchive::new(File::open(path)?)?;
    let mut description = Description2::of(subject);
    let mut binaries = Vec::new();
    for i in 0..archive.len() {
        let mut entry = archive.by_index(i)?;
        let name = entry.name().to_string();
        if entry.is_dir() {
            continue;
        }
        let mut bytes = Vec::new();
        entry.read_to_end(&mut bytes)?;
        if name == "modelDescription.xml" {
            let xml = std::str::from_utf8(&bytes).context("modelDescription.xml is not UTF-8")?;
            let fmi3: Fmi3ModelDescription = fmi::schema::deserialize(xml).context("reading modelDescription.xml")?;
            description.default_experiment = fmi3.default_experiment.map(|e| DefaultExperiment {
                start_time: e.start_time,
                stop_time: e.stop_time,
                tolerance: e.tolerance,
                step_size: e.step_size,
            });
        } else if let Some(rest) = name.strip_prefix("binaries/") {
            let Some((folder, file)) = rest.split_once('/') else {
                continue;
            };
            if file.starts_with(description.model_identifier) {
                binaries.push((format!("binaries/{}/{file}", fmi2_platform(folder)?), bytes));
            }
        }
    }
    if binaries.is_empty() {
        bail!("no shared library {}.* under binaries/", description.model_identifier);
    }
    let options = SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .last_modified_time(DateTime::default());
    let mut out = ZipWriter::new(std::io::Cursor::new(Vec::new()));
    out.set_comment(concat!("steerfeel-fmu ", env!("CARGO_PKG_VERSION"), " (FMI 2.0)"))?;
    out.start_file("modelDescription.xml", options.unix_permissions(0o644))?;
    out.write_all(description.to_xml().as_bytes())?;
    for (name, bytes) in binaries {
        out.start_file(name, options.unix_permissions(0o755))?;
        out.write_all(&bytes)?;
    }
    Ok(out.finish()?.into_inner())
}

/// The FMU at `path` with its modelDescription.xml completed, every entry stored with the same
/// fixed timestamp (1980-01-01, zip's epoch).
fn rewrite(path: &Path, layout: &Layout) -> Result<Vec<u8>> {
    let mut archive = ZipArchive::new(File::open(path)?)?;
    let options = SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .last_modified_time(DateTime::default());
    let mut out = ZipWriter::new(std::io::Cursor::new(Vec::new()));
    out.set_comment("steerfeel-fmu (cargo-fmi 0.3.0, fmi-export 0.3.0)")?;
    let mut saw_description = false;
    for i in 0..archive.len() {
        let mut entry = archive.by_index(i)?;
        let name = entry.name().to_string();
        if entry.is_dir() {
            out.add_directory(name, options)?;
            continue;
        }
        let mut bytes = Vec::new();
        entry.read_to_end(&mut bytes)?;
        if name == "modelDescription.xml" {
            bytes = completed_description(&bytes, layout)?.into_bytes();
            saw_description = true;
        }
        let mode = entry.unix_mode().unwrap_or(0o644);
        out.start_file(name, options.unix_permissions(mode))?;
        out.write_all(&bytes)?;
    }
    if !saw_description {
        bail!("no modelDescription.xml in the FMU");
    }
    Ok(out.finish()?.into_inner())
}

fn completed_description(xml: &[u8], layout: &Layout) -> Result<String> {
    let xml = std::str::from_utf8(xml).context("modelDescription.xml is not UTF-8")?;
    let mut description: Fmi3ModelDescription =
        fmi::schema::deserialize(xml).context("reading modelDescription.xml")?;
    complete(&mut description, layout)?;
    // The date cargo-fmi writes would make every build differ; the version says what it is.
    description.generation_date_and_time = None;
    description.generation_tool = Some("steerfeel-fmu (cargo-fmi 0.3.0, fmi-export 0.3.0)".to_string());
    Ok(fmi::schema::serialize(&description, false)?)
}

/// Writes `bytes` to `path` whole or not at all (a temporary file beside it, then a rename).
fn write_whole(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let file_name = path
        .file_name()
        .with_context(|| format!("{}: not a file name", path.display()))?;
    let tmp = dir.join(format!(".{}.tmp", file_name.to_string_lossy()));
    std::fs::write(&tmp, bytes).with_context(|| format!("{}: cannot write", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("{}: cannot rename to {}", tmp.display(), path.display()))?;
    Ok(())
}
