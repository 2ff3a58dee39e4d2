//! `spanwind check`: validate a case and print its summary.

use super::say;
use super::to_stderr;
use super::CliError;
use clap::Args;
use spanwind::case;
use std::path::PathBuf;

/// Validate a case file and print its summary: site, members, nodes, and the modes with their
/// frequencies, damping and dominant components. Every problem is reported as
/// `file: field: what is wrong; what was expected`, and the exit code is 2.
#[derive(Args, Debug)]
pub struct CheckArgs {
    /// The case file (TOML).
    case: PathBuf,
}

pub fn run(a: CheckArgs) -> Result<(), CliError> {
    let c = case::load(&a.case)?;
    let m = &c.model;
    say!("{}", c.title);
    say!("  file: {}", c.path.display());
    let s = &c.site;
    say!(
        "  site: latitude {}°, {:?}, reference height {} m, ρ = {} kg/m³",
        s.latitude_deg,
        s.profile,
        s.reference_height_m,
        s.air_density
    );
    say!(
        "        turbulence {:?}; coherence {:?}; u-w {:?}",
        s.turbulence,
        s.coherence,
        s.uw
    );
    say!("  nodes: {} (loaded or reported)", m.nodes.len());
    say!("  members:");
    for mem in &m.members {
        say!(
            "    {:<12} {:<6} {:>4} nodes  B = {:>6.3} m  loaded length {:>9.2} m  derivatives {}",
            mem.name,
            mem.kind.name(),
            mem.nodes.len(),
            mem.aero.width_m,
            mem.interference_m.iter().sum::<f64>(),
            derivative_name(&mem.aero.derivatives)
        );
    }
    say!("  modes:");
    let weights = edge_weights(m);
    for i in 0..m.modes.len() {
        let dof = ["lateral (ξ)", "vertical (η)", "torsion (θ)"][m.modes.dominant_dof(i, &weights)];
        say!(
            "    {:>3}  {:>9.5} Hz  ζ = {:<7.4}  {}",
            i + 1,
            m.modes.frequencies_hz[i],
            m.modes.damping[i],
            dof
        );
    }
    let a = &c.analysis;
    say!(
        "  analysis: {} wind speeds, {}-{} Hz, step {} Hz ({} Hz at resonances), {} output nodes, T = {} s",
        a.wind_speeds_m_s.len(),
        a.frequency_min_hz,
        a.frequency_max_hz,
        a.frequency_step_hz,
        a.resonance_step_hz,
        a.output_nodes.len(),
        a.averaging_time_s
    );
    let warnings = case::warnings(&c);
    for w in &warnings {
        to_stderr!("warning: {w}");
    }
    say!("ok");
    Ok(())
}

fn derivative_name(d: &spanwind::aero::DerivativeSource) -> &'static str {
    use spanwind::aero::DerivativeSource::*;
    match d {
        None => "none",
        FlatPlate(_) => "flat plate",
        QuasiSteady(_) => "quasi-steady",
        Table(_) => "table",
        TableWithQuasiSteadyP1 { .. } => "table (P1* quasi-steady)",
        A2SignReversal { .. } => "constructed (A2* sign reversal)",
    }
}

/// Weights that compare DOFs by the displacement they cause: ξ and η as they are, θ times the
/// half-width of the member (the edge displacement).
fn edge_weights(m: &spanwind::structure::Model) -> Vec<f64> {
    let mut w = vec![1.0; 3 * m.nodes.len()];
    for mem in &m.members {
        for &k in &mem.nodes {
            w[3 * k + 2] = (0.5 * mem.aero.width_m).powi(2);
        }
    }
    w
}
