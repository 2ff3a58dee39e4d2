//! The measuring chain of thesis §4.1.2: two accelerometers near the edge beams at mid-span,
//! averaging of adjacent readings, sampling, 16-bit quantisation over a stated range, additive
//! noise at a given signal-to-noise ratio and a gain error per channel.

use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

/// The instruments. Channel 1 is at x = −offset (windward), channel 2 at +offset (leeward);
/// each reads the vertical acceleration (down positive) η̈ + x θ̈.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Instruments {
    pub offset_m: f64,
    /// Readings averaged per sample (100 in the thesis).
    pub averaging: usize,
    /// Sampling rate after averaging, Hz (300 in the thesis).
    pub sample_rate_hz: f64,
    /// Converter resolution in bits (16); 0: no quantisation.
    pub bits: u32,
    /// Full range ± this, m/s²; `None`: 1.25 × the larger channel's peak, rounded up to 1, 2 or 5
    /// × 10^k (the value used is in the record's metadata).
    pub range_m_s2: Option<f64>,
    /// Signal-to-noise ratio of the additive white noise, dB (RMS of each channel's clean
    /// record against the noise's); `None`: no noise.
    pub snr_db: Option<f64>,
    /// Relative gain error per channel (0.01 = reads 1 % high).
    pub gain_error: [f64; 2],
}

impl Default for Instruments {
    fn default() -> Self {
        Instruments {
            offset_m: 0.22,
            averaging: 100,
            sample_rate_hz: 300.0,
            bits: 16,
            range_m_s2: None,
            snr_db: None,
            gain_error: [0.0; 2],
        }
    }
}

impl Instruments {
    /// The internal (reading) time step, s.
    pub fn reading_dt_s(&self) -> f64 {
        1.0 / (self.sample_rate_hz * self.averaging.max(1) as f64)
    }

    /// Measures the accelerations (η̈, θ̈) given at the reading rate: returns the two channels at
    /// the sampling rate and the range used.
    pub fn measure(&self, accel: &[[f64; 2]], seed: u64) -> (Vec<[f64; 2]>, f64) {
        let n = self.averaging.max(1);
        let e = self.offset_m;
        let mut out: Vec<[f64; 2]> = accel
            .chunks_exact(n)
            .map(|c| {
                let mut s = [0.0; 2];
                for a in c {
                    s[0] += a[0] - e * a[1];
                    s[1] += a[0] + e * a[1];
                }
                [s[0] / n as f64, s[1] / n as f64]
            })
            .collect();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0x6e6f_6973_65);
        if let Some(snr) = self.snr_db {
            for ch in 0..2 {
                let rms = (out.iter().map(|v| v[ch] * v[ch]).sum::<f64>()
                    / out.len().max(1) as f64)
                    .sqrt();
                let sd = rms * 10f64.powf(-snr / 20.0);
                for v in out.iter_mut() {
                    let g: f64 = StandardNormal.sample(&mut rng);
                    v[ch] += sd * g;
                }
            }
        }
        for v in out.iter_mut() {
            for ch in 0..2 {
                v[ch] *= 1.0 + self.gain_error[ch];
            }
        }
        let peak = out
            .iter()
            .flat_map(|v| v.iter().map(|x| x.abs()))
            .fold(0.0, f64::max);
        let range = self.range_m_s2.unwrap_or_else(|| nice_up(1.25 * peak));
        if self.bits > 0 {
            let lsb = 2.0 * range / 2f64.powi(self.bits as i32);
            for v in out.iter_mut() {
                for x in v.iter_mut() {
                    *x = ((x.clamp(-range, range - lsb)) / lsb).round() * lsb;
                }
            }
        }
        (out, range)
    }
}

/// The smallest 1, 2 or 5 × 10^k not below `x` (> 0).
fn nice_up(x: f64) -> f64 {
    if !(x > 0.0) {
        return 1.0;
    }
    let p = 10f64.powf(x.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * p)
        .find(|v| *v >= x)
        .unwrap_or(10.0 * p)
}
