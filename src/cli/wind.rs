//! `spanwind wind`: the site's turbulence at one height (ESDU 85020, Eq. 22-23, 36-46).

use super::say;
use super::CliError;
use clap::Args;
use spanwind::wind::{CoherenceModel, Profile, Site, TurbulenceModel, UwModel};

/// Turbulence at one height by ESDU 85020: u*, boundary-layer height, intensities, length
/// scales and, at a frequency, the one-sided spectra S_uu, S_ww, S_uw (m²/s).
///
/// The mean speed is given at the same height (Eq. 22-23 give u* from it).
#[derive(Args, Debug)]
pub struct WindArgs {
    /// Surface roughness length z0 in m (open sea 0.003, open country 0.05).
    #[arg(long)]
    z0: f64,
    /// Height above ground in m.
    #[arg(long)]
    height: f64,
    /// Mean wind speed in m/s at that height.
    #[arg(long)]
    speed: f64,
    /// Latitude of the site in degrees (Coriolis parameter).
    #[arg(long)]
    latitude: f64,
    /// Frequency in Hz at which to print the spectra.
    #[arg(long)]
    frequency: Option<f64>,
    /// Print one JSON object (keys ustar, boundary_layer_height, iu, iw, xlu, xlw, ylu, zlu, ylw,
    /// zlw and with --frequency suu, sww, suw; SI units).
    #[arg(long)]
    json: bool,
}

pub fn run(a: WindArgs) -> Result<(), CliError> {
    let bad = |name: &str, v: f64, what: &str| {
        CliError::Input(format!("--{name}: {v} is out of range; expected {what}"))
    };
    if !(a.z0 > 0.0 && a.z0 < 5.0) {
        return Err(bad("z0", a.z0, "a roughness length in m between 0 and 5"));
    }
    if !(a.height > a.z0 && a.height < 1000.0) {
        return Err(bad(
            "height",
            a.height,
            "a height in m above z0 and below 1000",
        ));
    }
    if !(a.speed > 0.0 && a.speed < 200.0) {
        return Err(bad(
            "speed",
            a.speed,
            "a mean speed in m/s between 0 and 200",
        ));
    }
    if !(a.latitude.abs() >= 1.0 && a.latitude.abs() <= 90.0) {
        return Err(bad(
            "latitude",
            a.latitude,
            "degrees with 1 ≤ |latitude| ≤ 90, south negative (the Coriolis parameter vanishes at the equator)",
        ));
    }
    if let Some(n) = a.frequency {
        if !(n.is_finite() && (1e-6..=1e3).contains(&n)) {
            return Err(bad("frequency", n, "a frequency of 1e-6 to 1000 Hz"));
        }
    }
    let site = Site {
        latitude_deg: a.latitude,
        profile: Profile::Log { z0_m: a.z0 },
        reference_height_m: a.height,
        turbulence: TurbulenceModel::Esdu85020,
        coherence: CoherenceModel::Esdu86010,
        uw: UwModel::Kaimal,
        air_density: 1.25,
        ustar_override: None,
    };
    let p = site.point(a.height, a.speed);
    let ustar = p.ustar.unwrap_or(0.0);
    if ustar <= 0.0 {
        return Err(CliError::Input(format!(
            "--speed: {} m/s at {} m gives no positive friction velocity; expected a stronger wind",
            a.speed, a.height
        )));
    }
    let mut obj = serde_json::json!({
        "ustar": ustar,
        "boundary_layer_height": p.boundary_layer_height,
        "iu": p.iu(), "iw": p.iw(),
        "xlu": p.xlu, "xlw": p.xlw,
        "ylu": p.ylu, "zlu": p.zlu, "ylw": p.ylw, "zlw": p.zlw,
    });
    if let Some(n) = a.frequency {
        obj["frequency_hz"] = n.into();
        obj["suu"] = p.s_uu(n).into();
        obj["sww"] = p.s_ww(n).into();
        obj["suw"] = p.s_uw(n).into();
    }
    if a.json {
        say!("{obj}");
        return Ok(());
    }
    say!(
        "ESDU 85020 at z = {} m, U = {} m/s, z0 = {} m, latitude {}°",
        a.height,
        a.speed,
        a.z0,
        a.latitude
    );
    say!("  friction velocity u*       {:10.4} m/s", ustar);
    say!(
        "  boundary-layer height h    {:10.1} m",
        p.boundary_layer_height.unwrap_or(f64::NAN)
    );
    say!(
        "  intensity I_u, I_w         {:10.4} {:10.4}",
        p.iu(),
        p.iw()
    );
    say!(
        "  xL_u, xL_w                 {:10.2} {:10.2} m",
        p.xlu,
        p.xlw
    );
    say!(
        "  yL_u, zL_u                 {:10.2} {:10.2} m",
        p.ylu,
        p.zlu
    );
    say!(
        "  yL_w, zL_w                 {:10.2} {:10.2} m",
        p.ylw,
        p.zlw
    );
    if let Some(n) = a.frequency {
        say!(
            "  at n = {} Hz (one-sided):",
            spanwind::case::problems::fmt_value(n)
        );
        say!(
            "  S_uu, S_ww, S_uw           {:10.4e} {:10.4e} {:10.4e} m²/s",
            p.s_uu(n),
            p.s_ww(n),
            p.s_uw(n)
        );
    }
    Ok(())
}
