//! `spanwind demo`: serves the teaching page (built by `web/build.sh`) on localhost.

use super::to_stderr;
use super::CliError;
use clap::Args;
use std::path::{Path, PathBuf};

/// Serves the teaching page on http://localhost:PORT: five lessons (flutter of a section,
/// buffeting spectra, a time-domain record, vortex lock-in, derivative identification), each
/// computed by this library compiled to WebAssembly in the browser. Build the page first with
/// `web/build.sh` (it needs rustup's wasm32 target, wasm-bindgen from crates.io and npm).
/// Stop with Ctrl-C.
#[derive(Args, Debug)]
pub struct DemoArgs {
    /// The built page (the folder with index.html and pkg/).
    #[arg(long, default_value = "web/dist")]
    dir: PathBuf,
    /// Port on 127.0.0.1 (1024-65535).
    #[arg(long, default_value_t = 8000)]
    port: u16,
}

fn content_type(p: &Path) -> &'static str {
    match p.extension().and_then(|e| e.to_str()) {
        Some("html") => "text/html; charset=utf-8",
        Some("js") => "text/javascript",
        Some("css") => "text/css",
        Some("wasm") => "application/wasm",
        Some("json") => "application/json",
        Some("png") => "image/png",
        _ => "application/octet-stream",
    }
}

pub fn run(a: DemoArgs) -> Result<(), CliError> {
    if a.port < 1024 {
        return Err(CliError::Input(format!(
            "--port: {} is out of range; expected 1024 to 65535",
            a.port
        )));
    }
    if !a.dir.join("index.html").is_file() || !a.dir.join("pkg").is_dir() {
        return Err(CliError::Input(format!(
            "--dir: {}: no built page (index.html and pkg/); expected the output of web/build.sh",
            a.dir.display()
        )));
    }
    let root = a
        .dir
        .canonicalize()
        .map_err(|e| CliError::Input(format!("--dir: {}: {e}", a.dir.display())))?;
    let server = tiny_http::Server::http(("127.0.0.1", a.port)).map_err(|e| {
        CliError::Input(format!(
            "--port: {}: cannot listen ({e}); expected a free port",
            a.port
        ))
    })?;
    to_stderr!(
        "serving {} on http://localhost:{}/ (Ctrl-C stops)",
        root.display(),
        a.port
    );
    for req in server.incoming_requests() {
        let url = req.url().split('?').next().unwrap_or("/").to_string();
        let rel = url.trim_start_matches('/');
        let rel = if rel.is_empty() || rel.ends_with('/') {
            format!("{rel}index.html")
        } else {
            rel.to_string()
        };
        let file = root.join(&rel);
        // Only files inside the page's folder.
        let inside = file
            .canonicalize()
            .map(|f| f.starts_with(&root) && f.is_file())
            .unwrap_or(false);
        let resp = if inside {
            match std::fs::read(&file) {
                Ok(bytes) => {
                    let h = tiny_http::Header::from_bytes("Content-Type", content_type(&file))
                        .expect("a valid header");
                    req.respond(tiny_http::Response::from_data(bytes).with_header(h))
                }
                Err(_) => req.respond(tiny_http::Response::empty(500)),
            }
        } else {
            req.respond(tiny_http::Response::empty(404))
        };
        let _ = resp;
    }
    Ok(())
}
