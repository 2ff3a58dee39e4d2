//! The flutter report of `spanwind flutter` (and `Case.flutter()` in Python): one JSON object
//! and the plain-text table.

use crate::case::Case;
use crate::freq::flutter::PkSweep;
use crate::freq::sweep::FlutterSummary;
use std::fmt::Write as _;

macro_rules! outln {
    ($o:expr) => {{ let _ = writeln!($o); }};
    ($o:expr, $($t:tt)*) => {{ let _ = writeln!($o, $($t)*); }};
}
macro_rules! out {
    ($o:expr, $($t:tt)*) => {{ let _ = write!($o, $($t)*); }};
}

/// The flutter result as one JSON object: title, speed_m_s, frequency_hz, mode (1-based),
/// method (both onsets), agreement_percent, searched_to_m_s, warnings and modes (per mode the still-air
/// frequency, the in-wind frequency and damping ratio at each speed, and where its p-k branch
/// ended).
pub fn json(c: &Case, pk: &PkSweep, fl: &FlutterSummary) -> serde_json::Value {
    let m = c.model.modes.len();
    let modes: Vec<serde_json::Value> = (0..m)
        .map(|i| {
            serde_json::json!({
                "mode": i + 1,
                "still_air_frequency_hz": c.model.modes.frequencies_hz[i],
                "speeds_m_s": pk.speeds_m_s,
                "frequency_hz": pk.frequency_hz.iter().map(|r| r[i]).collect::<Vec<_>>(),
                "damping_ratio": pk.damping.iter().map(|r| r[i]).collect::<Vec<_>>(),
                "branch_ended_m_s": pk.branch_ended_m_s.get(i).copied().flatten(),
            })
        })
        .collect();
    serde_json::json!({
        "title": c.title,
        "speed_m_s": fl.speed_m_s,
        "frequency_hz": fl.frequency_hz,
        "mode": fl.mode,
        "method": fl.method,
        "agreement_percent": fl.agreement_percent,
        "searched_to_m_s": fl.searched_to_m_s,
        "warnings": fl.warnings,
        "modes": modes,
    })
}

/// The flutter result as the plain-text table `spanwind flutter` prints.
pub fn text(c: &Case, pk: &PkSweep, fl: &FlutterSummary) -> String {
    let m = c.model.modes.len();
    let mut o = String::new();
    outln!(o, "{}", c.title);
    match (fl.speed_m_s, fl.frequency_hz, fl.mode) {
        (Some(u), Some(f), Some(md)) => {
            outln!(
                o,
                "  flutter onset: U = {u:.3} m/s, n = {f:.4} Hz, mode {md}"
            )
        }
        _ => outln!(
            o,
            "  no flutter below {:.1} m/s",
            fl.searched_to_m_s.unwrap_or(0.0)
        ),
    }
    for (name, onset) in [
        ("spectral peak (a)", fl.method.spectral_peak),
        ("p-k eigenvalue (b)", fl.method.pk_eigen),
    ] {
        match onset {
            Some(x) => outln!(
                o,
                "    {name:<20} U = {:.3} m/s, n = {:.4} Hz, mode {}",
                x.speed_m_s,
                x.frequency_hz,
                x.mode
            ),
            None => outln!(
                o,
                "    {name:<20} none below {:.1} m/s",
                fl.searched_to_m_s.unwrap_or(0.0)
            ),
        }
    }
    for (i, u) in pk.branch_ended_m_s.iter().enumerate() {
        if let Some(u) = u {
            outln!(o, "  the p-k branch of mode {} ends at {u:.2} m/s (no root of its own: it became non-oscillatory or met another branch's root)", i + 1);
        }
    }
    if let Some(p) = fl.agreement_percent {
        outln!(o, "    agreement {p:.2e} %");
    }
    for w in &fl.warnings {
        outln!(o, "  warning: {w}");
    }
    outln!(o, "  in-wind frequency (Hz) / damping ratio:");
    out!(o, "    {:>7}", "U m/s");
    for i in 0..m {
        out!(o, " {:>16}", format!("mode {}", i + 1));
    }
    outln!(o);
    for (s, u) in pk.speeds_m_s.iter().enumerate() {
        out!(o, "    {u:>7.2}");
        for i in 0..m {
            let (f, z) = (pk.frequency_hz[s][i], pk.damping[s][i]);
            if f.is_finite() && z.is_finite() {
                out!(o, " {f:>8.4}/{z:<7.4}");
            } else {
                out!(o, " {:>16}", "ended");
            }
        }
        outln!(o);
    }
    o
}
