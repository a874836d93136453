//! `grains validate cooling`: runs cooling-gas scenes on the bus with `grains-analyze cooling,
//! clusters` attached (lossless, so no frame is skipped), then prints the DEM curves beside
//! Haff's law, eq. 3.6, eq. 3.7 and the eq. 3.8 coordination number as a table and draws
//! T/T0 and ⟨Z⟩ against t/τ_Haff as a PNG (ch3 §2.6, §5).

use crate::cli::{ValidateArgs, ValidateCase};
use crate::cmd::analyzed::{read_columns, AnalyzedRun};
use crate::plot::{png, Mark, Panel, Series};
use crate::runner::stop_flag;
use anyhow::Context;
use grains_stream::schema::run_end::Status;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

const DEFAULT_SCENES: [&str; 4] = [
    "cooling-md-eps0.7-small",
    "cooling-md-eps0-small",
    "cooling-md-eps0.7-ha0.24-small",
    "cooling-md-eps0.7-ha2.4-small",
];

fn col<'a>(c: &'a HashMap<String, Vec<f64>>, name: &str) -> anyhow::Result<&'a [f64]> {
    c.get(name)
        .map(Vec::as_slice)
        .with_context(|| format!("analyzer output has no column {name}"))
}

/// First s where `y` reaches `level` (linear interpolation), if it does.
fn crossing(s: &[f64], y: &[f64], level: f64) -> Option<f64> {
    (1..s.len()).find_map(|k| {
        (y[k - 1] < level && y[k] >= level)
            .then(|| s[k - 1] + (level - y[k - 1]) / (y[k] - y[k - 1]) * (s[k] - s[k - 1]))
    })
}

/// The scenes named with `--scene`, else `defaults` (their full-size versions with `--full`).
pub(super) fn scene_list(a: &ValidateArgs, defaults: &[&str]) -> Vec<PathBuf> {
    if !a.scenes.is_empty() {
        return a.scenes.clone();
    }
    defaults
        .iter()
        .map(|n| {
            PathBuf::from(if a.full {
                n.trim_end_matches("-small")
            } else {
                n
            })
        })
        .collect()
}

/// Runs one scene with the analyzers; returns the run id and its status.
fn report(name: &str, dir: &Path, out: &Path) -> anyhow::Result<()> {
    let c = read_columns(&dir.join("analysis_cooling.arrow"))?;
    let k = read_columns(&dir.join("analysis_clusters.arrow"))?;
    let s = col(&c, "s")?;
    let theta = col(&c, "theta")?;
    let (haff, pres, mull) = (
        col(&c, "theta_haff")?,
        col(&c, "theta_present")?,
        col(&c, "theta_muller")?,
    );
    let (z_ode, c_new, c_th) = (
        col(&c, "z_present")?,
        col(&c, "collisions_new")?,
        col(&c, "c_present")?,
    );
    let (omega, omega_e, time) = (
        col(&c, "omega")?,
        col(&c, "omega_enskog")?,
        col(&c, "time")?,
    );
    let z = col(&k, "z_mean")?;
    let z_stick = col(&c, "z_sticking")?;
    let ha = col(&c, "ha_t0")?.first().copied().unwrap_or(0.0);
    let cohesive = ha > 0.0;
    println!(
        "{:>7} {:>9} {:>9} {:>9} {:>9} {:>8} {:>8} {:>7} {:>7} {:>7} {:>7} {:>7}",
        "t/tau",
        "T/T0",
        "Haff",
        "eq.3.6",
        "eq.3.7",
        "vs Haff",
        "vs 3.6",
        "<Z>",
        "Z stick",
        "Z ODE",
        "C",
        "C th"
    );
    let marks = [0.05, 0.1, 0.2, 0.3, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0];
    let mut rows: Vec<usize> = marks
        .iter()
        .filter_map(|m| s.iter().position(|x| *x >= m - 1e-9))
        .collect();
    rows.push(s.len() - 1);
    rows.dedup();
    for &i in &rows {
        println!(
            "{:>7.3} {:>9.5} {:>9.5} {:>9.5} {:>9.5} {:>+7.2}% {:>+7.2}% {:>7.3} {:>7.3} {:>7.3} {:>7.2} {:>7.2}",
            s[i],
            theta[i],
            haff[i],
            pres[i],
            mull[i],
            100.0 * (theta[i] / haff[i] - 1.0),
            100.0 * (theta[i] / pres[i] - 1.0),
            z[i],
            z_stick[i],
            z_ode[i],
            c_new[i],
            c_th[i]
        );
    }
    // Collision frequency against Enskog's, over the whole run (ch3 §2.1).
    let (mut num, mut den) = (0.0, 0.0);
    for i in 1..time.len() {
        if omega[i].is_finite() {
            num += omega[i] * (time[i] - time[i - 1]);
            den += omega_e[i] * (time[i] - time[i - 1]);
        }
    }
    let upto = |lim: f64, th: &[f64]| {
        s.iter()
            .zip(theta.iter().zip(th))
            .filter(|(x, _)| **x <= lim + 1e-9)
            .map(|(_, (a, b))| (a / b - 1.0).abs())
            .fold(0.0, f64::max)
    };
    println!(
        "{name}: collision frequency / Enskog = {:.4}; max |T/T_Haff - 1| up to t/tau = 1: {:.2}%",
        num / den.max(1e-300),
        100.0 * upto(1.0, haff)
    );
    if cohesive {
        let (zd, zs, zo) = (
            crossing(s, z, 1.0),
            crossing(s, z_stick, 1.0),
            crossing(s, z_ode, 1.0),
        );
        println!(
            "{name}: |Ha(T0)| = {ha:.4} (shifted well); max |T/T_3.6 - 1| up to C = 3: {:.2}%; <Z> = 1 at t/tau = {} (DEM contacts), {} (DEM sticking collisions) vs {} (eq. 3.8)",
            100.0 * {
                let lim = c_new.iter().position(|c| *c > 3.0).map_or(f64::INFINITY, |k| s[k]);
                upto(lim, pres)
            },
            zd.map_or("-".into(), |v| format!("{v:.4}")),
            zs.map_or("-".into(), |v| format!("{v:.4}")),
            zo.map_or("-".into(), |v| format!("{v:.4}")),
        );
    }
    let pts = |y: &[f64]| s.iter().copied().zip(y.iter().copied()).collect::<Vec<_>>();
    let mut panels = vec![Panel {
        title: format!("{name}: T/T0"),
        x_label: "t / tau_Haff".into(),
        y_label: "T / T0".into(),
        log: (false, true),
        series: vec![
            Series {
                name: "DEM".into(),
                points: pts(theta),
                mark: Mark::Points,
                colour: 0,
            },
            Series {
                name: "Haff".into(),
                points: pts(haff),
                mark: Mark::Dashed,
                colour: 1,
            },
        ],
    }];
    if cohesive {
        panels[0].series.extend([
            Series {
                name: "eq. 3.6".into(),
                points: pts(pres),
                mark: Mark::Line,
                colour: 2,
            },
            Series {
                name: "eq. 3.7 (Mueller-Luding)".into(),
                points: pts(mull),
                mark: Mark::Line,
                colour: 3,
            },
        ]);
        panels.push(Panel {
            title: format!("{name}: coordination number"),
            x_label: "t / tau_Haff".into(),
            y_label: "<Z>".into(),
            log: (false, false),
            series: vec![
                Series {
                    name: "DEM contacts".into(),
                    points: pts(z),
                    mark: Mark::Points,
                    colour: 0,
                },
                Series {
                    name: "DEM sticking collisions (cumulative)".into(),
                    points: pts(z_stick),
                    mark: Mark::Dashed,
                    colour: 4,
                },
                Series {
                    name: "eq. 3.8".into(),
                    points: pts(z_ode),
                    mark: Mark::Line,
                    colour: 2,
                },
            ],
        });
    }
    let file = out.join(format!("{name}.png"));
    png(&file, &panels)?;
    println!("{name}: figure {}", file.display());
    Ok(())
}

/// Runs the validation.
pub fn exec(a: ValidateArgs) -> anyhow::Result<ExitCode> {
    if a.case == ValidateCase::GasSolid {
        return super::validate_gas_solid::exec(a);
    }
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("validation/cooling"));
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let tables = out.join("tables");
    let mut worst = ExitCode::SUCCESS;
    let runner = AnalyzedRun {
        args: &a.run,
        analyzers: "cooling,clusters",
        options: &[],
        tables: &tables,
        stop: stop_flag(),
    };
    for path in scene_list(&a, &DEFAULT_SCENES) {
        let scene = match super::load_scene(Some(&path)) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("error: {e}");
                return Ok(ExitCode::from(2));
            }
        };
        let (name, run_id, status) = match runner.run(&scene) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("error: {}: {e:#}", path.display());
                return Ok(ExitCode::from(2));
            }
        };
        if status != Status::Completed {
            eprintln!("{name}: run ended {}", status.name());
            worst = ExitCode::from(status.exit_code());
            if status == Status::Interrupted {
                break;
            }
            continue;
        }
        report(&name, &tables.join(&run_id), &out)?;
        println!("{name}: tables in {}", tables.join(&run_id).display());
    }
    Ok(worst)
}
