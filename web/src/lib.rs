//! The teaching page's WebAssembly interface: each lesson is one function taking its sliders
//! as JSON and returning its results as JSON (or an error naming the field, the value and the
//! range). The physics is the spanwind library's; this crate only writes the cases the sliders
//! describe and gathers the numbers the page draws.

pub mod cases;
pub mod lessons;

use wasm_bindgen::prelude::*;

fn run<P: serde::de::DeserializeOwned>(
    what: &str,
    params_json: &str,
    f: impl FnOnce(&P) -> Result<serde_json::Value, String>,
) -> Result<String, JsError> {
    let p: P =
        serde_json::from_str(params_json).map_err(|e| JsError::new(&format!("{what}: {e}")))?;
    f(&p)
        .map(|v| v.to_string())
        .map_err(|e| JsError::new(&format!("{what}: {e}")))
}

/// Flutter of a section: p-k branches, both onsets, Selberg's estimate.
#[wasm_bindgen]
pub fn flutter(params_json: &str) -> Result<String, JsError> {
    run("flutter", params_json, lessons::flutter)
}

/// Buffeting spectra and RMS of the deck segment at one speed.
#[wasm_bindgen]
pub fn buffeting(params_json: &str) -> Result<String, JsError> {
    run("buffeting", params_json, lessons::buffeting)
}

/// One synthesised time-domain record with its running RMS and the frequency-domain band.
#[wasm_bindgen]
pub fn record(params_json: &str) -> Result<String, JsError> {
    run("record", params_json, lessons::record)
}

/// The Kärkinen section's vortex-induced response against flow speed.
#[wasm_bindgen]
pub fn vortex(params_json: &str) -> Result<String, JsError> {
    run("vortex", params_json, lessons::vortex)
}

/// A rig record and its instrumental-variable identification.
#[wasm_bindgen]
pub fn identify(params_json: &str) -> Result<String, JsError> {
    run("identify", params_json, lessons::identify)
}

/// The library's version, shown on the page.
#[wasm_bindgen]
pub fn version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
}
