//! PNG figures: line and point series on linear or logarithmic axes, one or more panels side by
//! side. Text uses a system TrueType font (DejaVu Sans, or `GRAINS_FONT`); without one the
//! figure is drawn without labels and a warning says so.

use anyhow::Context;
use plotters::prelude::*;
use std::path::Path;
use std::sync::OnceLock;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mark {
    /// A solid line.
    Line,
    /// A dashed line.
    Dashed,
    /// Filled circles at the points.
    Points,
    /// Open circles at the points (a second set beside filled ones).
    Hollow,
}

/// One series.
pub struct Series {
    /// Legend text.
    pub name: String,
    /// (x, y) points.
    pub points: Vec<(f64, f64)>,
    /// How to draw it.
    pub mark: Mark,
    /// Colour index into the palette.
    pub colour: usize,
}

/// One panel.
pub struct Panel {
    /// Title above it.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// Logarithmic x and y.
    pub log: (bool, bool),
    /// Its series.
    pub series: Vec<Series>,
}

const PALETTE: [RGBColor; 6] = [
    RGBColor(0, 0, 0),
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
];

fn font_loaded() -> bool {
    static LOADED: OnceLock<bool> = OnceLock::new();
    *LOADED.get_or_init(|| {
        let candidates = [
            std::env::var("GRAINS_FONT").unwrap_or_default(),
            "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf".into(),
            "/usr/share/fonts/TTF/DejaVuSans.ttf".into(),
            "/usr/share/fonts/dejavu/DejaVuSans.ttf".into(),
        ];
        for c in candidates.iter().filter(|c| !c.is_empty()) {
            if let Ok(bytes) = std::fs::read(c) {
                let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                if plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_ok() {
                    return true;
                }
            }
        }
        tracing::warn!("no TrueType font found (install fonts-dejavu-core or set GRAINS_FONT); figures have no labels");
        false
    })
}

/// Tick text: plain for moderate magnitudes, scientific otherwise, never float noise.
fn tick(v: &f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if (0.01..1e4).contains(&a) {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{v:.1e}")
    }
}

fn range(v: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for x in v.filter(|x| x.is_finite() && (!log || *x > 0.0)) {
        lo = lo.min(x);
        hi = hi.max(x);
    }
    if !lo.is_finite() {
        return (if log { 0.1 } else { 0.0 }, 1.0);
    }
    if log {
        (lo / 1.2, hi * 1.2)
    } else {
        let pad = 0.05 * (hi - lo).max(1e-12);
        (lo - pad, hi + pad)
    }
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    p: &Panel,
    text: bool,
) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    let xs = range(
        p.series.iter().flat_map(|s| s.points.iter().map(|q| q.0)),
        p.log.0,
    );
    let ys = range(
        p.series.iter().flat_map(|s| s.points.iter().map(|q| q.1)),
        p.log.1,
    );
    let mut b = ChartBuilder::on(area);
    b.margin(15);
    if text {
        b.caption(&p.title, ("sans-serif", 22))
            .x_label_area_size(40)
            .y_label_area_size(60);
    } else {
        b.x_label_area_size(5).y_label_area_size(5);
    }
    macro_rules! body {
        ($chart:expr) => {{
            let mut chart = $chart;
            let mut mesh = chart.configure_mesh();
            if text {
                mesh.x_desc(&p.x_label)
                    .y_desc(&p.y_label)
                    .x_label_formatter(&tick)
                    .y_label_formatter(&tick);
            } else {
                mesh.disable_x_axis().disable_y_axis();
            }
            mesh.draw().map_err(|e| anyhow::anyhow!("{e:?}"))?;
            for s in &p.series {
                let c = PALETTE[s.colour % PALETTE.len()];
                let pts: Vec<(f64, f64)> = s
                    .points
                    .iter()
                    .copied()
                    .filter(|q| {
                        q.0.is_finite()
                            && q.1.is_finite()
                            && (!p.log.0 || q.0 > 0.0)
                            && (!p.log.1 || q.1 > 0.0)
                    })
                    .collect();
                let drawn = match s.mark {
                    Mark::Line => chart
                        .draw_series(LineSeries::new(pts, c.stroke_width(2)))
                        .map_err(|e| anyhow::anyhow!("{e:?}"))?,
                    Mark::Dashed => chart
                        .draw_series(DashedLineSeries::new(pts, 8, 5, c.stroke_width(2)))
                        .map_err(|e| anyhow::anyhow!("{e:?}"))?,
                    Mark::Points => chart
                        .draw_series(pts.into_iter().map(|q| Circle::new(q, 3, c.filled())))
                        .map_err(|e| anyhow::anyhow!("{e:?}"))?,
                    Mark::Hollow => chart
                        .draw_series(
                            pts.into_iter()
                                .map(|q| Circle::new(q, 4, c.stroke_width(2))),
                        )
                        .map_err(|e| anyhow::anyhow!("{e:?}"))?,
                };
                // A series without a name (one of many alike) stays out of the legend; marks
                // are shown as drawn, so filled and open circles tell two sets apart there.
                if text && !s.name.is_empty() {
                    let drawn = drawn.label(&s.name);
                    match s.mark {
                        Mark::Line | Mark::Dashed => drawn.legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                        }),
                        Mark::Points => {
                            drawn.legend(move |(x, y)| Circle::new((x + 10, y), 3, c.filled()))
                        }
                        Mark::Hollow => drawn
                            .legend(move |(x, y)| Circle::new((x + 10, y), 4, c.stroke_width(2))),
                    };
                }
            }
            if text {
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.8))
                    .border_style(BLACK)
                    .draw()
                    .map_err(|e| anyhow::anyhow!("{e:?}"))?;
            }
        }};
    }
    match p.log {
        (false, false) => body!(b
            .build_cartesian_2d(xs.0..xs.1, ys.0..ys.1)
            .map_err(|e| anyhow::anyhow!("{e:?}"))?),
        (false, true) => body!(b
            .build_cartesian_2d(xs.0..xs.1, (ys.0..ys.1).log_scale())
            .map_err(|e| anyhow::anyhow!("{e:?}"))?),
        (true, false) => body!(b
            .build_cartesian_2d((xs.0..xs.1).log_scale(), ys.0..ys.1)
            .map_err(|e| anyhow::anyhow!("{e:?}"))?),
        (true, true) => body!(b
            .build_cartesian_2d((xs.0..xs.1).log_scale(), (ys.0..ys.1).log_scale())
            .map_err(|e| anyhow::anyhow!("{e:?}"))?),
    }
    Ok(())
}

/// Draws `panels` side by side into a PNG at `path`.
pub fn png(path: &Path, panels: &[Panel]) -> anyhow::Result<()> {
    let text = font_loaded();
    let w = 700 * panels.len().max(1) as u32;
    let root = BitMapBackend::new(path, (w, 520)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| anyhow::anyhow!("{e:?}"))?;
    let areas = root.split_evenly((1, panels.len().max(1)));
    for (a, p) in areas.iter().zip(panels) {
        draw_panel(a, p, text).with_context(|| format!("drawing panel '{}'", p.title))?;
    }
    root.present()
        .map_err(|e| anyhow::anyhow!("{e:?}"))
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}
