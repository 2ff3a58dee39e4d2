//! Shared by the benches and the tests: the 12-mode suspension bridge with its deck mesh
//! refined r times (r − 1 nodes inserted between neighbours, coordinates and mode shapes
//! interpolated linearly: 71, 141, 281, 561 nodes for r = 1, 2, 4, 8), and a synthetic
//! cambered deck of any size and mode count.
#![allow(dead_code)]

use spanwind::case::{self, Case};
use std::path::Path;

/// The bundled 12-mode case `name` (e.g. "uniform.toml") with its deck refined `r` times,
/// written into `dir` and loaded as a user's case would be. The output node stays the
/// midspan node.
pub fn refined_12_mode(dir: &Path, name: &str, r: usize) -> Case {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/suspension-12-modes");
    let text = std::fs::read_to_string(src.join("mode_shapes.csv")).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().to_string();
    let rows: Vec<Vec<f64>> = lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split(',').map(|v| v.trim().parse().unwrap_or(0.0)).collect())
        .collect();
    let mut out = vec![header];
    let mut id = 1;
    for k in 0..rows.len() {
        let steps = if k + 1 < rows.len() { r } else { 1 };
        for s in 0..steps {
            let t = s as f64 / r as f64;
            let a = &rows[k];
            let vals: Vec<String> = (1..a.len())
                .map(|c| {
                    let b = rows.get(k + 1).map_or(a[c], |n| n[c]);
                    format!("{}", a[c] + t * (b - a[c]))
                })
                .collect();
            out.push(format!("{id},{}", vals.join(",")));
            id += 1;
        }
    }
    let n = id - 1;
    std::fs::write(dir.join("mode_shapes.csv"), out.join("\n") + "\n").unwrap();
    for f in ["modes.csv", "flutter_derivatives.csv"] {
        std::fs::copy(src.join(f), dir.join(f)).unwrap();
    }
    let mid = 1 + 35 * r;
    let case_text = std::fs::read_to_string(src.join(name))
        .unwrap()
        .replace("node_range = [1, 71]", &format!("node_range = [1, {n}]"))
        .replace("output_nodes = [36]", &format!("output_nodes = [{mid}]"));
    std::fs::write(dir.join(name), case_text).unwrap();
    case::load(&dir.join(name)).unwrap()
}
