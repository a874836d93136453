//! The table and figure of `grains sweep`: `sweep.csv` (one row a point, each average beside its
//! standard error), read back for `--compare`, and `sweep.png`, where the points of other sweeps
//! (a smaller box, another ε) are drawn as open circles beside this one's filled ones.

use crate::plot::{png, Mark, Panel, Series};
use anyhow::{bail, Context};
use std::fmt::Write as _;
use std::path::Path;

/// The steady-state averages of a point: (analyzer table, column).
pub(crate) const AVERAGED: [(&str, &str); 13] = [
    ("stress", "sigma_star"),
    ("stress", "mu"),
    ("stress", "I"),
    ("stress", "P"),
    ("temperature", "T_scaled"),
    ("temperature", "Ha_T"),
    ("clusters", "z_mean"),
    ("clusters", "xi_y"),
    ("clusters", "phi_loc"),
    ("clusters", "percolates_y"),
    ("stress", "tau_bagnold"),
    ("stress", "P_bagnold"),
    ("anisotropy", "u21_over_u00"),
];
/// Index of ⟨ξ_y⟩ in [`AVERAGED`].
pub(crate) const XI_Y: usize = 7;
/// Indices of the columns the figure draws.
const SIGMA: usize = 0;
const MU: usize = 1;
const HA_T: usize = 5;
const PHI_LOC: usize = 8;
const U21: usize = 12;

/// One point of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Point {
    pub value: f64,
    /// The run whose tables gave it (empty for a point read from a `sweep.csv`).
    pub run_id: String,
    pub ha_gamma: f64,
    pub steady_from: Option<f64>,
    /// Mean and standard error of each of [`AVERAGED`].
    pub cols: Vec<(f64, f64)>,
    /// ⟨ξ_y,0⟩ of the reference and ⟨ξ_y*⟩, each with its standard error.
    pub xi_star: Option<((f64, f64), (f64, f64))>,
    /// (ΔW − ΔD)/ΔW and (ΔH − ΔD)/ΔH over the averaging window (NaN without the counters).
    pub budget: (f64, f64),
}

impl Point {
    /// ⟨ξ_y*⟩ and its standard error (NaN without a reference).
    pub fn xi_star_y(&self) -> (f64, f64) {
        self.xi_star.map_or((f64::NAN, f64::NAN), |x| x.1)
    }
}

/// Columns after the averages.
const TAIL: [&str; 6] = [
    "xi_y0",
    "xi_y0_se",
    "xi_star_y",
    "xi_star_y_se",
    "work_minus_diss_over_work",
    "heating_minus_diss_over_heating",
];

/// `sweep.csv`: the swept key, Ha_γ̇, the steady start, every average and its error, ⟨ξ_y*⟩ and
/// the energy budget. Numbers are written in the shortest form that reads back to the same bits.
pub(crate) fn csv(key: &str, points: &[Point]) -> String {
    let mut csv = format!("{key},Ha_gamma,steady_from_strain");
    for (_, c) in AVERAGED {
        let _ = write!(csv, ",{c},{c}_se");
    }
    for c in TAIL {
        let _ = write!(csv, ",{c}");
    }
    csv.push('\n');
    for pt in points {
        let _ = write!(
            csv,
            "{:e},{:e},{}",
            pt.value,
            pt.ha_gamma,
            pt.steady_from.map_or("".into(), |s| format!("{s:e}"))
        );
        for (m, se) in &pt.cols {
            let _ = write!(csv, ",{m:e},{se:e}");
        }
        let ((x0, se0), (xs, xs_se)) = pt
            .xi_star
            .unwrap_or(((f64::NAN, f64::NAN), (f64::NAN, f64::NAN)));
        let (bw, bh) = pt.budget;
        let _ = writeln!(csv, ",{x0:e},{se0:e},{xs:e},{xs_se:e},{bw:e},{bh:e}");
    }
    csv
}

/// The points of a `sweep.csv` written by [`csv`] (`path` names it in errors). Columns are found
/// by their names, so tables with columns added later read as well, and a missing one is named.
pub(crate) fn read_csv(path: &Path) -> anyhow::Result<Vec<Point>> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("reading {} (a sweep's table)", path.display()))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines
        .next()
        .with_context(|| format!("{}: empty", path.display()))?
        .split(',')
        .collect();
    let at = |name: &str| -> anyhow::Result<usize> {
        header
            .iter()
            .position(|h| *h == name)
            .with_context(|| format!("{}: no column {name}", path.display()))
    };
    let ha = at("Ha_gamma")?;
    let steady = at("steady_from_strain")?;
    let cols: Vec<(usize, usize)> = AVERAGED
        .iter()
        .map(|(_, c)| Ok((at(c)?, at(&format!("{c}_se"))?)))
        .collect::<anyhow::Result<_>>()?;
    let tail: Vec<usize> = TAIL.iter().map(|c| at(c)).collect::<anyhow::Result<_>>()?;
    let mut points = Vec::new();
    for (k, line) in lines.enumerate() {
        let f: Vec<&str> = line.split(',').collect();
        let num = |i: usize| -> anyhow::Result<f64> {
            let s = f.get(i).copied().unwrap_or("");
            s.parse().map_err(|_| {
                anyhow::anyhow!(
                    "{}:{}: column {}: {s:?} is not a number",
                    path.display(),
                    k + 2,
                    header[i]
                )
            })
        };
        if f.len() != header.len() {
            bail!(
                "{}:{}: {} fields, the header has {}",
                path.display(),
                k + 2,
                f.len(),
                header.len()
            );
        }
        let t: Vec<f64> = tail
            .iter()
            .map(|&i| num(i))
            .collect::<anyhow::Result<_>>()?;
        points.push(Point {
            value: num(0)?,
            run_id: String::new(),
            ha_gamma: num(ha)?,
            steady_from: match f[steady] {
                "" => None,
                _ => Some(num(steady)?),
            },
            cols: cols
                .iter()
                .map(|&(m, se)| Ok((num(m)?, num(se)?)))
                .collect::<anyhow::Result<_>>()?,
            xi_star: (!(t[0].is_nan() && t[2].is_nan())).then_some(((t[0], t[1]), (t[2], t[3]))),
            budget: (t[4], t[5]),
        });
    }
    Ok(points)
}

/// The points of one sweep in the figure, under `label` (none: the plain quantity names).
pub(crate) struct Set<'a> {
    pub label: String,
    pub points: &'a [Point],
    pub mark: Mark,
}

/// `sweep.png`: σ* and μ against Ha_γ̇ and against Ha_T (ch4 Figs. 4.2–4.4), ⟨ξ_y*⟩ and
/// ⟨Φ_loc⟩/Φ_vdW (Figs. 4.5, 4.6) and u_2^1/u_0^0 (Fig. 4.8) against Ha_T, every set in the
/// same colours per quantity and its own mark.
pub(crate) fn figure(path: &Path, sets: &[Set]) -> anyhow::Result<()> {
    type Of = dyn Fn(&Point) -> f64;
    // Points that a panel's logarithmic axes cannot show (and NaN) are left out by `plot`.
    let series = |x: &Of, y: &Of, name: &str, colour: usize| -> Vec<Series> {
        sets.iter()
            .map(|s| Series {
                name: match s.label.as_str() {
                    "" => name.to_string(),
                    l => format!("{name} ({l})"),
                },
                points: s.points.iter().map(|pt| (x(pt), y(pt))).collect(),
                mark: s.mark,
                colour,
            })
            .collect()
    };
    let col = |i: usize| move |pt: &Point| pt.cols[i].0;
    let xi = |pt: &Point| pt.xi_star_y().0;
    let ha_gamma = |pt: &Point| pt.ha_gamma;
    let panel =
        |title: &str, x_label: &str, y_label: &str, log_y: bool, series: Vec<Series>| Panel {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            log: (true, log_y),
            series,
        };
    let two = |a: Vec<Series>, b: Vec<Series>| a.into_iter().chain(b).collect::<Vec<_>>();
    png(
        path,
        &[
            panel(
                "σ* and μ against Ha_γ̇",
                "Ha_γ̇",
                "σ*, μ",
                true,
                two(
                    series(&ha_gamma, &col(SIGMA), "σ*", 1),
                    series(&ha_gamma, &col(MU), "μ", 2),
                ),
            ),
            panel(
                "σ* and μ against Ha_T",
                "Ha_T",
                "σ*, μ",
                true,
                two(
                    series(&col(HA_T), &col(SIGMA), "σ*", 1),
                    series(&col(HA_T), &col(MU), "μ", 2),
                ),
            ),
            panel(
                "⟨ξ_y*⟩ (ch4 eq. 4.4) and ⟨Φ_loc⟩/Φ_vdW against Ha_T",
                "Ha_T",
                "⟨ξ_y*⟩, ⟨Φ_loc⟩/Φ_vdW",
                true,
                two(
                    series(&col(HA_T), &xi, "⟨ξ_y*⟩", 1),
                    series(&col(HA_T), &col(PHI_LOC), "⟨Φ_loc⟩/Φ_vdW", 2),
                ),
            ),
            panel(
                "contact anisotropy u_2^1/u_0^0 = −√15 F_xy against Ha_T",
                "Ha_T",
                "u_2^1/u_0^0",
                false,
                series(&col(HA_T), &col(U21), "u_2^1/u_0^0", 1),
            ),
        ],
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(v: f64, steady: Option<f64>, xi: bool) -> Point {
        Point {
            value: v,
            run_id: String::new(),
            ha_gamma: 10.0 / (v * v),
            steady_from: steady,
            cols: (0..AVERAGED.len())
                .map(|i| (0.1 * i as f64 + 1.0 / 3.0 * v, f64::NAN))
                .collect(),
            xi_star: xi.then_some(((1.0 / 7.0, 0.01), (-2e-3, f64::INFINITY))),
            budget: (1.5e-3, f64::NAN),
        }
    }

    #[test]
    fn the_table_reads_back_bit_for_bit() {
        let dir = std::env::temp_dir().join(format!("grains-sweep-table-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("sweep.csv");
        let points = vec![
            point(31.6, Some(0.75), true),
            point(1.7780658755402796, None, false),
        ];
        std::fs::write(&path, csv("shear.rate", &points)).unwrap();
        let back = read_csv(&path).unwrap();
        // NaN is not equal to itself: compare the printed values (shortest round-trip form).
        assert_eq!(format!("{back:?}"), format!("{points:?}"));
        assert_eq!(back[1].xi_star, None);
        // A damaged row names the file, the line and the column.
        let text = csv("shear.rate", &points).replace("3.16e1,", "3.16e1x,");
        std::fs::write(&path, text).unwrap();
        let e = read_csv(&path).unwrap_err().to_string();
        assert!(
            e.contains("sweep.csv:2") && e.contains("shear.rate") && e.contains("3.16e1x"),
            "{e}"
        );
        // A table without a column the figure needs says which.
        let text = csv("shear.rate", &points).replace("u21_over_u00_se", "other");
        std::fs::write(&path, text).unwrap();
        let e = read_csv(&path).unwrap_err().to_string();
        assert!(e.contains("no column u21_over_u00_se"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
