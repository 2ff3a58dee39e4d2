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
        .map(|l| {
            l.split(',')
                .map(|v| v.trim().parse().unwrap_or(0.0))
                .collect()
        })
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

/// A synthetic cambered deck with `n_modes` sine modes (lateral, vertical, torsion in turn,
/// one more half-wave every three modes; 0.05 Hz + 0.02 Hz per mode) on the 12-mode bridge's
/// deck line and camber refined `r` times, with that case's wind, sections and derivatives
/// (`uniform.toml`): the mode count is the only difference from [`refined_12_mode`].
pub fn synthetic_modes(dir: &Path, n_modes: usize, r: usize) -> Case {
    let base = refined_12_mode(dir, "uniform.toml", r);
    let pts: Vec<[f64; 3]> = base.model.nodes.iter().map(|n| n.position).collect();
    let (x0, x1) = (pts[0][0], pts[pts.len() - 1][0]);
    let len = x1 - x0;
    let mut header = vec!["node".to_string(), "x".into(), "y".into(), "z".into()];
    for i in 1..=n_modes {
        for d in ["uy", "uz", "rx"] {
            header.push(format!("mode{i}_{d}"));
        }
    }
    let mut out = vec![header.join(",")];
    for (k, p) in pts.iter().enumerate() {
        let mut row = vec![
            format!("{}", k + 1),
            format!("{}", p[0]),
            format!("{}", p[1]),
            format!("{}", p[2]),
        ];
        for i in 0..n_modes {
            let (dof, hw) = (i % 3, i / 3 + 1);
            let s = (std::f64::consts::PI * hw as f64 * (p[0] - x0) / len).sin();
            for d in 0..3 {
                row.push(format!("{}", if d == dof { s } else { 0.0 }));
            }
        }
        out.push(row.join(","));
    }
    std::fs::write(dir.join("mode_shapes.csv"), out.join("\n") + "\n").unwrap();
    let mut modes = vec!["mode,frequency_hz,modal_mass,dominant".to_string()];
    for i in 0..n_modes {
        let (dof, name) = match i % 3 {
            0 => (2.0e4, "lateral"),
            1 => (2.0e4, "vertical"),
            _ => (4.0e6, "torsion"),
        };
        modes.push(format!(
            "{},{},{},{name}",
            i + 1,
            0.05 + 0.02 * i as f64,
            dof * len / 2.0
        ));
    }
    std::fs::write(dir.join("modes.csv"), modes.join("\n") + "\n").unwrap();
    case::load(&dir.join("uniform.toml")).unwrap()
}
