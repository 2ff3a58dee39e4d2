//! PNG line charts (plotters, with an embedded font so that text renders on any machine).

use super::ReportError;
use plotters::prelude::*;
#[cfg(not(target_arch = "wasm32"))]
use std::io::Write as _;
use std::path::Path;
use std::sync::Once;

static FONT: Once = Once::new();

#[cfg(not(target_arch = "wasm32"))]
fn register_font() {
    FONT.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, bytes);
    });
}

/// One line of a chart.
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
}

/// Axis scaling.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    Linear,
    Log,
}

/// A chart: title, axis labels and scales, lines.
pub struct Chart<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub x_scale: Scale,
    pub y_scale: Scale,
    pub series: Vec<Series>,
}

const COLOURS: [RGBColor; 14] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
    RGBColor(0, 0, 0),
    RGBColor(188, 189, 34),
    RGBColor(127, 127, 127),
    RGBColor(0, 0, 139),
    RGBColor(139, 0, 0),
    RGBColor(0, 100, 0),
];

/// A tick label: plain for moderate magnitudes, scientific otherwise, never round-off noise.
fn tick(v: f64) -> String {
    let a = v.abs();
    if a < 1e-12 {
        "0".into()
    } else if (1e-3..1e4).contains(&a) {
        let s = format!("{v:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{v:.1e}")
    }
}

/// The WebAssembly build has no files and no bitmap backend: the browser page draws its
/// charts from the same series itself, so a PNG chart is an error there.
#[cfg(target_arch = "wasm32")]
pub fn line_chart(path: &Path, _chart: &Chart) -> Result<(), ReportError> {
    let _ = (&FONT, COLOURS, tick as fn(f64) -> String);
    Err(ReportError::Plot {
        path: path.display().to_string(),
        message: "PNG charts are not drawn in the WebAssembly build".into(),
    })
}

/// Draws the chart to a PNG at `path` (written to a temporary name, then renamed). Points that
/// are not finite, or not positive on a log axis, are left out. A chart with nothing to draw
/// (one speed, every speed past flutter) is skipped with a note on stderr, and a chart of an
/// earlier run at `path` is removed, so that a folder never mixes new tables with old charts.
#[cfg(not(target_arch = "wasm32"))]
pub fn line_chart(path: &Path, chart: &Chart) -> Result<(), ReportError> {
    register_font();
    // This process's own temporary name (the bitmap backend picks the format by extension).
    let tmp = super::temporary_beside(path).with_extension("tmp.png");
    let perr = |e: String| ReportError::Plot {
        path: path.display().to_string(),
        message: e,
    };
    let keep = |x: f64, s: Scale| x.is_finite() && (s == Scale::Linear || x > 0.0);
    let pts: Vec<(f64, f64)> = chart
        .series
        .iter()
        .flat_map(|s| s.points.iter().copied())
        .filter(|(x, y)| keep(*x, chart.x_scale) && keep(*y, chart.y_scale))
        .collect();
    let drawable = pts.len() >= 2 || chart.series.iter().any(|s| s.points.len() == 1);
    if pts.is_empty() || !drawable {
        if path.exists() {
            std::fs::remove_file(path).map_err(|e| ReportError::Io {
                path: path.display().to_string(),
                source: e,
            })?;
        }
        // A note, never a panic where stderr cannot be written.
        let _ = writeln!(
            std::io::stderr(),
            "note: {}: nothing to draw ({}: no finite points); chart skipped",
            path.display(),
            chart.title
        );
        return Ok(());
    }
    let range = |v: Vec<f64>, s: Scale| {
        let (lo, hi) = v
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(*x), b.max(*x))
            });
        match s {
            Scale::Log => {
                let (lo, hi) = if hi <= lo {
                    (lo / 2.0, hi * 2.0)
                } else {
                    (lo, hi)
                };
                (lo / 1.2, hi * 1.2)
            }
            Scale::Linear => {
                let pad = if hi > lo {
                    0.05 * (hi - lo)
                } else {
                    0.5 * lo.abs().max(1e-12)
                };
                (lo - pad, hi + pad)
            }
        }
    };
    let (x0, x1) = range(pts.iter().map(|p| p.0).collect(), chart.x_scale);
    let (y0, y1) = range(pts.iter().map(|p| p.1).collect(), chart.y_scale);
    {
        let root = BitMapBackend::new(&tmp, (1000, 650)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| perr(e.to_string()))?;
        macro_rules! draw {
            ($xs:expr, $ys:expr) => {{
                let mut c = ChartBuilder::on(&root)
                    .caption(chart.title, ("sans-serif", 24))
                    .margin(15)
                    .x_label_area_size(50)
                    .y_label_area_size(80)
                    .build_cartesian_2d($xs, $ys)
                    .map_err(|e| perr(e.to_string()))?;
                c.configure_mesh()
                    .x_label_formatter(&|v| tick(*v))
                    .y_label_formatter(&|v| tick(*v))
                    .x_desc(chart.x_label)
                    .y_desc(chart.y_label)
                    .label_style(("sans-serif", 15))
                    .draw()
                    .map_err(|e| perr(e.to_string()))?;
                for (i, s) in chart.series.iter().enumerate() {
                    let col = COLOURS[i % COLOURS.len()];
                    let p: Vec<(f64, f64)> = s
                        .points
                        .iter()
                        .copied()
                        .filter(|(x, y)| keep(*x, chart.x_scale) && keep(*y, chart.y_scale))
                        .collect();
                    c.draw_series(LineSeries::new(p, col.stroke_width(2)))
                        .map_err(|e| perr(e.to_string()))?
                        .label(s.label.clone())
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2))
                        });
                }
                c.configure_series_labels()
                    .background_style(WHITE.mix(0.8))
                    .border_style(BLACK)
                    .label_font(("sans-serif", 14))
                    .draw()
                    .map_err(|e| perr(e.to_string()))?;
            }};
        }
        match (chart.x_scale, chart.y_scale) {
            (Scale::Linear, Scale::Linear) => draw!(x0..x1, y0..y1),
            (Scale::Log, Scale::Linear) => draw!((x0..x1).log_scale(), y0..y1),
            (Scale::Linear, Scale::Log) => draw!(x0..x1, (y0..y1).log_scale()),
            (Scale::Log, Scale::Log) => draw!((x0..x1).log_scale(), (y0..y1).log_scale()),
        }
        root.present().map_err(|e| perr(e.to_string()))?;
    }
    if !matches!(
        super::path_kind(path),
        super::PathKind::Missing | super::PathKind::File
    ) {
        let _ = std::fs::remove_file(&tmp);
        return Err(ReportError::Target {
            path: path.display().to_string(),
            what: "is not a regular file".into(),
            expected: "a chart file name (PNG) to write".into(),
        });
    }
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        ReportError::Io {
            path: path.display().to_string(),
            source: e,
        }
    })
}
