//! The parsing shared by every input file of the case layer (case files, section-model files,
//! rig files): documents deserialised with their unknown keys collected and type errors located
//! by field path, and `FROM:TO:STEP` ranges.

/// Deserialises a document (TOML or JSON), collecting unknown keys into `unknown` and naming the field
/// path (`members[0].width_m`) of a type error.
pub(crate) fn deserialize_located<'de, D: serde::Deserializer<'de>, T: serde::Deserialize<'de>>(
    de: D,
    unknown: &mut Vec<String>,
) -> Result<T, (Option<String>, D::Error)> {
    let mut track = serde_path_to_error::Track::new();
    let mut note = |p: serde_ignored::Path| unknown.push(p.to_string());
    let inner = serde_ignored::Deserializer::new(de, &mut note);
    let tracked = serde_path_to_error::Deserializer::new(inner, &mut track);
    match T::deserialize(tracked) {
        Ok(v) => Ok(v),
        Err(e) => {
            let p = track.path().to_string();
            Err(((!p.is_empty() && p != ".").then_some(p), e))
        }
    }
}

/// "FROM:TO:STEP" → [FROM, FROM+STEP, …, ≤ TO].
pub(crate) fn parse_range(s: &str) -> Option<Vec<f64>> {
    let p: Vec<f64> = s
        .split(':')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .ok()?;
    let [a, b, st] = p[..] else { return None };
    if !(st > 0.0 && b >= a && a.is_finite() && b.is_finite()) || (b - a) / st > 1e5 {
        return None;
    }
    let n = ((b - a) / st + 1e-9).floor() as usize;
    Some((0..=n).map(|i| a + i as f64 * st).collect())
}
