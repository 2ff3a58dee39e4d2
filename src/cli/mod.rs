//! Subcommands. Each one reads its inputs, calls the library and writes its outputs; all the
//! physics is in the library.

mod check;
mod demo;
mod flutter;
mod identify;
mod progress;
mod rig;
mod run;
mod synth;
mod validate;
mod verify;
mod viv;
mod wind;

use clap::{Parser, Subcommand};

/// `println!` that ends the process quietly (exit 0) when stdout is a closed pipe
/// (`spanwind check CASE | head -3`), as ripgrep does, instead of panicking.
macro_rules! say {
    () => {
        $crate::cli::say_line(format_args!(""))
    };
    ($($t:tt)*) => {
        $crate::cli::say_line(format_args!($($t)*))
    };
}
pub(crate) use say;

/// `eprintln!` that never panics: a message to an unwritable stderr is dropped (the exit code
/// still tells).
macro_rules! to_stderr {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($t)*);
    }};
}
pub(crate) use to_stderr;

/// One line to stdout; a closed pipe ends the process with exit code 0.
pub fn say_line(args: std::fmt::Arguments) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    if let Err(e) = writeln!(out, "{args}").and_then(|_| out.flush()) {
        stdout_failed(e);
    }
}

/// A write to stdout failed: a closed pipe (`spanwind … | head`) ends the process quietly with
/// exit 0, as ripgrep does; any other failure (a full disk, `> /dev/full`) is said on stderr
/// and ends it with exit 2, never as a success with nothing written.
fn stdout_failed(e: std::io::Error) -> ! {
    if e.kind() == std::io::ErrorKind::BrokenPipe {
        std::process::exit(0);
    }
    to_stderr!("stdout: cannot write the output ({e}); expected a writable standard output");
    std::process::exit(2);
}

/// Wind-induced vibration and aeroelastic stability of long-span bridges.
///
/// spanwind predicts buffeting, flutter onset, static divergence and vortex-induced response of
/// bridges from a modal model, section aerodynamics and a site's turbulence, after the
/// frequency-domain method of the doctoral thesis "Frequency-domain approach for calculating
/// wind-induced vibration and aeroelastic stability characteristics of long-span bridges"
/// (Laboratory of Bridge Engineering, Helsinki University of Technology); cross-checks it in the time domain
/// (synthesised turbulence, rational-function aeroelastic forces); simulates the thesis's
/// section-model rig and identifies flutter derivatives from its records; and recomputes its own
/// validation campaigns. Units are SI throughout.
#[derive(Parser, Debug)]
#[command(
    name = "spanwind",
    version,
    about,
    long_about,
    propagate_version = true
)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    Wind(wind::WindArgs),
    Check(check::CheckArgs),
    Run(run::RunArgs),
    Flutter(flutter::FlutterArgs),
    Viv(viv::VivArgs),
    Synth(synth::SynthArgs),
    Verify(verify::VerifyArgs),
    Rig(rig::RigArgs),
    Identify(identify::IdentifyArgs),
    Validate(validate::ValidateArgs),
    Demo(demo::DemoArgs),
}

/// Runs the command line; returns the process exit code (0 ok, 1 a failed check, 2 bad input).
pub fn run() -> i32 {
    use clap::{CommandFactory, FromArgMatches};
    // Negative numbers are values (`--latitude -33.9`), not flags.
    let cmd = Cli::command()
        .allow_negative_numbers(true)
        .mut_subcommands(|s| s.allow_negative_numbers(true));
    let parsed = cmd
        .try_get_matches()
        .and_then(|m| Cli::from_arg_matches(&m));
    let cli = match parsed {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return code;
        }
    };
    let result = match cli.command {
        Command::Wind(a) => wind::run(a),
        Command::Check(a) => check::run(a),
        Command::Flutter(a) => flutter::run(a),
        Command::Run(a) => run::run(a),
        Command::Viv(a) => viv::run(a),
        Command::Demo(a) => demo::run(a),
        Command::Rig(a) => rig::run(a),
        Command::Identify(a) => identify::run(a),
        Command::Verify(a) => match verify::run(a) {
            Ok(code) => return code,
            Err(e) => Err(e),
        },
        Command::Validate(a) => match validate::run(a) {
            Ok(code) => return code,
            Err(e) => Err(e),
        },
        Command::Synth(a) => match synth::run(a) {
            Ok(code) => return code,
            Err(e) => Err(e),
        },
    };
    match result {
        Ok(()) => 0,
        Err(e) => {
            to_stderr!("{e}");
            2
        }
    }
}

/// Errors the command line reports: the message is complete and located.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    #[error("{0}")]
    Case(#[from] spanwind::case::CaseError),
    #[error("{0}")]
    Input(String),
}

/// Writes to stdout; a closed pipe (`spanwind … | head`) ends the process quietly with exit 0.
pub fn print_stdout(text: &str) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        stdout_failed(e);
    }
}

/// A flag's value against its plausible range [lo, hi]:
/// `--flag: value is out of range; expected LO to HI what`.
pub fn flag_range(flag: &str, value: f64, lo: f64, hi: f64, what: &str) -> Result<(), CliError> {
    spanwind::request::in_range("flag", value, lo, hi, what)
        .map_err(|p| CliError::Input(p.message(&format!("--{flag}"))))
}

/// Loads a case and prints its warnings (`case::warnings`: the loader's stated choices and
/// data that contradict each other) to stderr.
pub fn load_case(path: &std::path::Path) -> Result<spanwind::case::Case, CliError> {
    let c = spanwind::case::load(path)?;
    for w in spanwind::case::warnings(&c) {
        to_stderr!("warning: {w}");
    }
    Ok(c)
}

/// Loads a case that must have wind speeds to sweep (`run`, `flutter`), printing its warnings.
pub fn load_with_speeds(path: &std::path::Path) -> Result<spanwind::case::Case, CliError> {
    let c = load_case(path)?;
    if c.analysis.wind_speeds_m_s.is_empty() {
        return Err(CliError::Input(format!(
            "{}: analysis.wind_speeds: empty; expected the speeds to sweep",
            path.display()
        )));
    }
    Ok(c)
}
