//! Writes the 12-mode benchmark (`data/suspension-12-modes/uniform.toml`) with its deck mesh
//! refined R times (coordinates and mode shapes interpolated linearly; R = 4: 281 nodes) into
//! DIR, as a user's case: the mesh check of `validation/timedomain-12-modes-uniform`.
//!
//! `cargo run --release --example refine_12_mode -- DIR [R] [CASE]` (CASE `uniform.toml`, the
//! default, or `case.toml`: the ESDU 86010 wind of the bundled case), then
//! `spanwind verify DIR/uniform.toml --speeds 30 --seeds 4 --checks buffeting --out OUT`.

#[path = "../benches/common/mod.rs"]
mod common;

fn main() {
    let mut args = std::env::args().skip(1);
    let Some(dir) = args.next().map(std::path::PathBuf::from) else {
        eprintln!("usage: refine_12_mode DIR [R] [CASE]");
        std::process::exit(2);
    };
    let r: usize = match args.next().map(|s| s.parse()) {
        None => 4,
        Some(Ok(r)) if (1..=64).contains(&r) => r,
        Some(_) => {
            eprintln!("R: expected an integer 1 to 64");
            std::process::exit(2);
        }
    };
    let name = args.next().unwrap_or_else(|| "uniform.toml".into());
    if name != "uniform.toml" && name != "case.toml" {
        eprintln!("CASE: {name}; expected uniform.toml or case.toml");
        std::process::exit(2);
    }
    if let Err(e) = std::fs::create_dir_all(&dir) {
        eprintln!("{}: cannot create the folder ({e})", dir.display());
        std::process::exit(2);
    }
    common::refined_12_mode(&dir, &name, r);
    println!("{}", dir.join(&name).display());
}
