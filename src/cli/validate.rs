//! `spanwind validate`: recompute the validation campaigns and give their verdicts.

use super::progress::Progress;
use super::CliError;
use clap::Args;
use spanwind::campaign::{all, run as run_campaign, Campaign};
use spanwind::report::write_atomic;
use std::path::PathBuf;

/// Recompute the validation campaigns of validation/ (each folder's README says what is
/// compared, the source of every reference value, the tolerance and why) and print every check
/// with its verdict. With no NAME, the quick campaigns run; --all adds the slow ones. Run it
/// from the repository root (or give --root): the campaigns read the bundled cases in data/.
///
/// Exits 1 if a check fails, 2 on bad input (an unknown campaign, a missing case).
#[derive(Args, Debug)]
pub struct ValidateArgs {
    /// Campaigns to run (names of validation/ folders); see --list.
    names: Vec<String>,
    /// Run every campaign, the slow ones too.
    #[arg(long)]
    all: bool,
    /// List the campaigns and exit.
    #[arg(long)]
    list: bool,
    /// The repository root holding data/.
    #[arg(long, default_value = ".")]
    root: PathBuf,
    /// Also write DIR/validate.json and DIR/validate.md.
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn run(a: ValidateArgs) -> Result<i32, CliError> {
    let entries = all();
    if a.list {
        let mut s = String::new();
        for e in &entries {
            s += &format!(
                "{:<26} {}{}\n",
                e.name,
                e.title,
                if e.slow { " [slow: --all]" } else { "" }
            );
        }
        super::print_stdout(&s);
        return Ok(0);
    }
    let names: Vec<String> = if !a.names.is_empty() {
        for n in &a.names {
            if !entries.iter().any(|e| e.name == n) {
                return Err(CliError::Input(format!(
                    "unknown campaign '{n}'; expected one of: {}",
                    entries
                        .iter()
                        .map(|e| e.name)
                        .collect::<Vec<_>>()
                        .join(", ")
                )));
            }
        }
        a.names.clone()
    } else {
        entries
            .iter()
            .filter(|e| a.all || !e.slow)
            .map(|e| e.name.to_string())
            .collect()
    };
    let mut bar = Progress::new();
    let mut results: Vec<Campaign> = Vec::new();
    for (i, n) in names.iter().enumerate() {
        bar.set(n, i, names.len());
        let c =
            run_campaign(n, &a.root).map_err(|e| CliError::Input(format!("campaign {n}: {e}")))?;
        results.push(c);
    }
    bar.finish();
    let mut md = String::from("| campaign | check | computed | reference | tolerance | verdict |\n|---|---|---|---|---|---|\n");
    let mut text = String::new();
    for c in &results {
        text += &format!(
            "{} — {}: {}\n",
            c.name,
            c.title,
            if c.pass() { "pass" } else { "FAIL" }
        );
        for k in &c.checks {
            let v = if k.pass { "pass" } else { "FAIL" };
            text += &format!(
                "  {:<58} {:>12.5} vs {:>12.5}  ({})  {v}\n",
                k.quantity, k.computed, k.reference, k.tolerance
            );
            md += &format!(
                "| {} | {} | {:.5} | {:.5} ({}) | {} | {v} |\n",
                c.name, k.quantity, k.computed, k.reference, k.source, k.tolerance
            );
        }
        for n in &c.notes {
            text += &format!("  note: {n}\n");
        }
    }
    let pass = results.iter().all(|c| c.pass());
    text += &format!("overall: {}\n", if pass { "pass" } else { "FAIL" });
    super::print_stdout(&text);
    if let Some(out) = &a.out {
        std::fs::create_dir_all(out).map_err(|e| {
            CliError::Input(format!(
                "{}: cannot create the output folder ({e})",
                out.display()
            ))
        })?;
        let io = |e: spanwind::report::ReportError| CliError::Input(e.to_string());
        write_atomic(
            &out.join("validate.json"),
            serde_json::to_string_pretty(&results)
                .unwrap_or_default()
                .as_bytes(),
        )
        .map_err(io)?;
        write_atomic(&out.join("validate.md"), md.as_bytes()).map_err(io)?;
    }
    Ok(if pass { 0 } else { 1 })
}
