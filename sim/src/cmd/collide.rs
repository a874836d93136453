//! `grains collide`: one head-on collision or a sweep, each row DEM beside the exact value.

use crate::cli::CollideArgs;
use anyhow::{bail, Context};
use grains_core::collision::driver::{collide, CollisionReport, CollisionSpec};
use grains_core::collision::fit;
use grains_core::step::DashpotVelocity;
use std::fmt::Write as _;
use std::process::ExitCode;

fn spec(a: &CollideArgs) -> CollisionSpec {
    CollisionSpec {
        model: a.model.clone(),
        restitution: a.restitution,
        k_star: a.k_star,
        bond: a.bond,
        ha0: a.ha0,
        d0_ratio: a.d0_ratio,
        well: a.well.clone(),
        cutoff: a.cutoff,
        dt: a.dt,
        steps_per_contact: a.steps_per_contact,
        steps_per_well: a.steps_per_well,
        max_contacts: 50,
        dashpot: if a.half_step_dashpot {
            DashpotVelocity::HalfStep
        } else {
            DashpotVelocity::Predicted
        },
    }
}

/// Parses `NAME=LO..HI:N` into the name and the values.
fn parse_sweep(s: &str) -> anyhow::Result<(String, Vec<f64>)> {
    let (name, range) = s.split_once('=').context("--sweep takes NAME=LO..HI:N")?;
    let (lohi, n) = range
        .split_once(':')
        .context("--sweep takes NAME=LO..HI:N (missing :N)")?;
    let (lo, hi) = lohi
        .split_once("..")
        .context("--sweep takes NAME=LO..HI:N (missing ..)")?;
    let lo: f64 = lo
        .trim()
        .parse()
        .with_context(|| format!("--sweep: LO '{lo}' is not a number"))?;
    let hi: f64 = hi
        .trim()
        .parse()
        .with_context(|| format!("--sweep: HI '{hi}' is not a number"))?;
    let n: usize = n
        .trim()
        .parse()
        .with_context(|| format!("--sweep: N '{n}' is not a count"))?;
    if n == 0 || n > 10_000 {
        bail!("--sweep: N = {n} is out of range; allowed: 1..=10000");
    }
    let log = lo > 0.0 && hi > 0.0 && hi / lo > 10.0;
    let vals = (0..n)
        .map(|k| {
            let f = if n == 1 {
                0.0
            } else {
                k as f64 / (n - 1) as f64
            };
            if log {
                (lo.ln() + f * (hi.ln() - lo.ln())).exp()
            } else {
                lo + f * (hi - lo)
            }
        })
        .collect();
    Ok((name.trim().to_string(), vals))
}

fn set(s: &mut CollisionSpec, name: &str, v: f64) -> anyhow::Result<()> {
    match name {
        "restitution" => s.restitution = v,
        "ha0" => s.ha0 = v,
        "bond" => s.bond = Some(v),
        "k_star" => s.k_star = Some(v),
        "dt" => s.dt = Some(v),
        "steps_per_contact" => s.steps_per_contact = v,
        "d0_ratio" => s.d0_ratio = v,
        other => bail!("--sweep: unknown parameter '{other}'; known: restitution, ha0, bond, k_star, dt, steps_per_contact, d0_ratio"),
    }
    Ok(())
}

const HEADER: [&str; 15] = [
    "param",
    "value",
    "Pi",
    "Pi/Pi_crit",
    "eps_c",
    "eps_c_exact",
    "eps_c_fit",
    "err_c",
    "eps_eff",
    "eps_eff_exact",
    "err_eff",
    "contacts",
    "stuck",
    "steps_per_tc",
    "limited_by",
];

fn row(name: &str, v: f64, s: &CollisionSpec, r: &CollisionReport) -> Vec<String> {
    let e = &r.exact;
    let fitp = if s.model == "lsd" { fit::LSD } else { fit::KK };
    let fit_eps = fitp.eps_c(s.restitution, e.pi);
    let rel = |a: f64, b: f64| {
        if b > 0.0 {
            format!("{:+.2e}", (a - b) / b)
        } else {
            "-".into()
        }
    };
    vec![
        name.into(),
        if v.is_nan() {
            "-".into()
        } else {
            format!("{v:.4e}")
        },
        format!("{:.4e}", e.pi),
        format!("{:.4}", e.pi / e.pi_crit),
        r.eps_c.map_or("stuck".into(), |x| format!("{x:.5}")),
        format!("{:.5}", e.eps_c),
        format!("{fit_eps:.5}"),
        r.eps_c.map_or("-".into(), |x| rel(x, e.eps_c)),
        format!("{:.5}", r.eps_eff),
        format!("{:.5}", e.eps_eff),
        rel(r.eps_eff, e.eps_eff),
        r.contacts.to_string(),
        r.sticking
            .map_or("no".into(), |k| format!("{k:?}").to_lowercase()),
        format!("{:.1}", r.steps_per_contact),
        r.limited_by.into(),
    ]
}

/// Runs one collision or a sweep.
pub fn exec(a: CollideArgs) -> anyhow::Result<ExitCode> {
    if !(0.0..=1.0).contains(&a.restitution) {
        eprintln!(
            "error: --restitution {} is out of range; allowed: [0, 1]",
            a.restitution
        );
        return Ok(ExitCode::from(2));
    }
    let base = spec(&a);
    let points: Vec<(String, f64)> = match &a.sweep {
        None => vec![("-".into(), f64::NAN)],
        Some(s) => {
            let (name, vals) = parse_sweep(s)?;
            vals.into_iter().map(|v| (name.clone(), v)).collect()
        }
    };
    let mut rows = Vec::new();
    for (name, v) in &points {
        let mut s = base.clone();
        if name != "-" {
            set(&mut s, name, *v)?;
        }
        match collide(&s) {
            Ok(r) => {
                if a.sweep.is_none() {
                    let e = &r.exact;
                    println!("model {} eps {} Ha0 {} (cut well Ha_eff {:.4e}) k* {:.4e} Pi {:.4e} Pi_crit {:.4e}", s.model, s.restitution, s.ha0, e.ha_eff, e.k_star, e.pi, e.pi_crit);
                    println!(
                        "dt {:.4e} l_ref/v_f ({:.1} steps per contact, limited by {}), {} steps",
                        r.dt, r.steps_per_contact, r.limited_by, r.steps
                    );
                    println!(
                        "t_c       DEM {:>12}  exact {:.6e}",
                        r.t_c.map_or("never".into(), |x| format!("{x:.6e}")),
                        e.t_c
                    );
                    println!(
                        "energy error through the well before contact: {:.3e}",
                        r.well_energy_error
                    );
                }
                rows.push(row(name, *v, &s, &r));
            }
            Err(e) => {
                eprintln!("error: {name} = {v}: {e}");
                return Ok(ExitCode::from(2));
            }
        }
    }
    let widths: Vec<usize> = (0..HEADER.len())
        .map(|c| {
            rows.iter()
                .map(|r| r[c].len())
                .chain([HEADER[c].len()])
                .max()
                .unwrap_or(0)
        })
        .collect();
    let line = |cells: &[String]| {
        cells
            .iter()
            .zip(&widths)
            .map(|(c, w)| format!("{c:>w$}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    println!("{}", line(&HEADER.map(String::from)));
    for r in &rows {
        println!("{}", line(r));
    }
    if let Some(path) = &a.csv {
        let mut out = HEADER.join(",") + "\n";
        for r in &rows {
            let _ = writeln!(out, "{}", r.join(","));
        }
        std::fs::write(path, out).with_context(|| format!("writing {}", path.display()))?;
        println!("wrote {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}
