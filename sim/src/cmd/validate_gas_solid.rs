//! `grains validate gas-solid`: the homogeneously cooling gas-solid flow (ch8 Table 8.1, elastic
//! and ε = 0.8) over independent seeds, each run on the bus with `grains-analyze gas_solid,fluid`
//! attached; prints T/T0 at fixed t* = t√T0/D per seed, their mean and spread beside the
//! mean-field ODE (ch8 eq. 8.2), the largest energy-budget residual of the two phases, and draws
//! T/T0 against t* as a PNG (ch8 §4.1, §5.1).

use crate::cli::ValidateArgs;
use crate::cmd::analyzed::{read_columns, AnalyzedRun};
use crate::plot::{png, Mark, Panel, Series};
use crate::runner::stop_flag;
use anyhow::Context;
use grains_stream::schema::run_end::Status;
use std::path::PathBuf;
use std::process::ExitCode;

const SCENES: [&str; 2] = ["hcgsf-small", "hcgsf-eps0.8-small"];
const TIMES: [f64; 5] = [2.0, 5.0, 10.0, 15.0, 20.0];

/// y at x (linear interpolation; NaN outside).
fn at(x: &[f64], y: &[f64], t: f64) -> f64 {
    (1..x.len())
        .find(|&k| x[k - 1] <= t && t <= x[k])
        .map_or(f64::NAN, |k| {
            y[k - 1] + (t - x[k - 1]) / (x[k] - x[k - 1]) * (y[k] - y[k - 1])
        })
}

/// One seed's curves: t*, T/T0, the ODE, and the largest |budget residual| relative to the
/// largest dissipation rate (slip or collisional).
struct Curve {
    t: Vec<f64>,
    temp: Vec<f64>,
    ode: Vec<f64>,
    budget: f64,
}

/// Runs the validation.
pub fn exec(a: ValidateArgs) -> anyhow::Result<ExitCode> {
    anyhow::ensure!(
        a.seeds >= 1,
        "--seeds {} is out of range; allowed: >= 1",
        a.seeds
    );
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("validation/gas-solid"));
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let tables = out.join("tables");
    let runner = AnalyzedRun {
        args: &a.run,
        analyzers: "gas_solid,fluid",
        options: &[],
        tables: &tables,
        stop: stop_flag(),
    };
    let names = super::validate::scene_list(&a, &SCENES);
    let mut panels = Vec::new();
    for path in names {
        let mut scene = match super::load_scene(Some(&path)) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("error: {e}");
                return Ok(ExitCode::from(2));
            }
        };
        let base = scene.file.seed.unwrap_or(1);
        let mut curves = Vec::new();
        let mut name = String::new();
        for k in 0..a.seeds {
            scene.file.seed = Some(base + k);
            let (n, run_id, status) = runner
                .run(&scene)
                .with_context(|| format!("{}", path.display()))?;
            name = n;
            if status != Status::Completed {
                eprintln!("{name}: run ended {}", status.name());
                return Ok(ExitCode::from(status.exit_code()));
            }
            let dir = tables.join(&run_id);
            let g = read_columns(&dir.join("analysis_gas_solid.arrow"))?;
            let f = read_columns(&dir.join("analysis_fluid.arrow"))?;
            let get = |m: &std::collections::HashMap<String, Vec<f64>>, c: &str| {
                m.get(c)
                    .cloned()
                    .with_context(|| format!("analyzer output has no column {c}"))
            };
            let res = get(&f, "budget_residual")?;
            let slip = get(&f, "slip_dissipation")?;
            let coll = get(&f, "collisional_dissipation")?;
            let worst = res.iter().skip(1).fold(0.0f64, |m, r| m.max(r.abs()));
            let scale = slip
                .iter()
                .chain(&coll)
                .skip(1)
                .filter(|r| r.is_finite())
                .fold(0.0f64, |m, r| m.max(r.abs()));
            curves.push(Curve {
                t: get(&g, "t_star")?,
                temp: get(&g, "T_over_T0")?,
                ode: get(&g, "T_ode_over_T0")?,
                budget: worst / scale,
            });
        }
        println!(
            "\n{name}: T/T0 over {} seeds (mean ± standard deviation, range) against ch8 eq. 8.2",
            curves.len()
        );
        println!(
            "{:>6} {:>10} {:>10} {:>22} {:>10} {:>9}",
            "t*", "mean", "sd", "range", "ODE", "ODE/mean"
        );
        for &t in &TIMES {
            let v: Vec<f64> = curves
                .iter()
                .map(|c| at(&c.t, &c.temp, t))
                .filter(|x| x.is_finite())
                .collect();
            if v.is_empty() {
                continue;
            }
            let m = v.iter().sum::<f64>() / v.len() as f64;
            let sd = (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len().max(2) - 1) as f64)
                .sqrt();
            let (lo, hi) = v
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                    (a.min(x), b.max(x))
                });
            let ode = at(&curves[0].t, &curves[0].ode, t);
            println!(
                "{t:>6.1} {m:>10.5} {sd:>10.2e} {:>22} {ode:>10.5} {:>9.4}",
                format!("[{lo:.5}, {hi:.5}]"),
                ode / m
            );
        }
        let budget = curves.iter().fold(0.0f64, |m, c| m.max(c.budget));
        println!(
            "largest energy-budget residual / largest dissipation rate over the seeds: {budget:.2e}"
        );
        let mut series: Vec<Series> = curves
            .iter()
            .enumerate()
            .map(|(k, c)| Series {
                name: if k == 0 {
                    "point-particle model, each seed".into()
                } else {
                    String::new()
                },
                points: c.t.iter().copied().zip(c.temp.iter().copied()).collect(),
                mark: Mark::Line,
                colour: 1,
            })
            .collect();
        series.push(Series {
            name: "mean-field ODE, ch8 eq. 8.2".into(),
            points: curves[0]
                .t
                .iter()
                .copied()
                .zip(curves[0].ode.iter().copied())
                .collect(),
            mark: Mark::Dashed,
            colour: 2,
        });
        panels.push(Panel {
            title: name.clone(),
            x_label: "t sqrt(T0)/D".into(),
            y_label: "T/T0".into(),
            log: (false, true),
            series,
        });
    }
    let file = out.join("gas-solid.png");
    png(&file, &panels)?;
    println!("figure {}", file.display());
    Ok(ExitCode::SUCCESS)
}
