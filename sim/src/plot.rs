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

/// The corner of the panel where the legend hides the fewest points: each point's place in the
/// axes, scaled to [0, 1] (on logarithmic axes in log), counted in the four corner boxes of 45 %
/// of either side; ties keep the first of upper right, upper left, lower right, lower left.
fn quietest_corner(
    points: impl Iterator<Item = (f64, f64)>,
    xs: (f64, f64),
    ys: (f64, f64),
    log: (bool, bool),
) -> SeriesLabelPosition {
    let unit = |v: f64, (lo, hi): (f64, f64), log: bool| {
        if log {
            (v.ln() - lo.ln()) / (hi.ln() - lo.ln())
        } else {
            (v - lo) / (hi - lo)
        }
    };
    // Upper right, upper left, lower right, lower left.
    let mut n = [0usize; 4];
    for (x, y) in points {
        let (u, w) = (unit(x, xs, log.0), unit(y, ys, log.1));
        if !(u.is_finite() && w.is_finite()) {
            continue;
        }
        let (right, left, upper, lower) = (u > 0.55, u < 0.45, w > 0.55, w < 0.45);
        n[0] += usize::from(right && upper);
        n[1] += usize::from(left && upper);
        n[2] += usize::from(right && lower);
        n[3] += usize::from(left && lower);
    }
    let best = (0..4).min_by_key(|&k| (n[k], k)).unwrap_or(0);
    [
        SeriesLabelPosition::UpperRight,
        SeriesLabelPosition::UpperLeft,
        SeriesLabelPosition::LowerRight,
        SeriesLabelPosition::LowerLeft,
    ][best]
        .clone()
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
                // The legend goes where it covers the fewest points (a falling σ* and a rising
                // µ leave a different corner free in every panel).
                let corner = quietest_corner(
                    p.series.iter().flat_map(|s| s.points.iter().copied()),
                    xs,
                    ys,
                    p.log,
                );
                chart
                    .configure_series_labels()
                    .position(corner)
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_legend_takes_the_corner_with_the_fewest_points() {
        // A falling σ* from the upper left to the lower right on log-log axes: the upper right
        // and lower left are free, and the upper right comes first.
        let falling = [(0.01, 3000.0), (0.1, 300.0), (1.0, 30.0), (10.0, 20.0)];
        let (xs, ys) = ((0.008, 12.0), (15.0, 3600.0));
        assert_eq!(
            quietest_corner(falling.into_iter(), xs, ys, (true, true)),
            SeriesLabelPosition::UpperRight
        );
        // A rising curve that fills the upper right and the lower left leaves the upper left.
        let rising = [
            (0.0, 0.0),
            (0.1, 0.05),
            (0.9, 0.95),
            (1.0, 1.0),
            (0.95, 0.9),
        ];
        assert_eq!(
            quietest_corner(rising.into_iter(), (0.0, 1.0), (0.0, 1.0), (false, false)),
            SeriesLabelPosition::UpperLeft
        );
        // Points outside a logarithmic axis (zero, negative) or NaN count nowhere.
        let bad = [(0.0, 1.0), (-1.0, 2.0), (f64::NAN, 1.0)];
        assert_eq!(
            quietest_corner(bad.into_iter(), (0.1, 10.0), (0.1, 10.0), (true, true)),
            SeriesLabelPosition::UpperRight
        );
    }
}
