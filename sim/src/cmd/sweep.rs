//! `grains sweep SCENE --param KEY=LO..HI:N`: runs the scene at N values of one scene key
//! (geometric spacing when both ends are positive, else linear; `--linear` forces linear; or the
//! values listed, `KEY=V1,V2,...`), each
//! on the bus with `grains-analyze stress,temperature,clusters,anisotropy` attached, and collects the
//! steady-state averages into one table (CSV), printed, and a PNG: σ* and μ against Ha_γ̇ and
//! against Ha_T (ch4 §2, Figs. 4.2–4.4), and ⟨ξ_y*⟩ and ⟨Φ_loc⟩/Φ_vdW against Ha_T (Figs. 4.5,
//! 4.6), and the contact anisotropy u_2^1/u_0^0 against Ha_T (Fig. 4.8). ⟨ξ_y*⟩ = 2(⟨ξ_y⟩ − ⟨ξ_y,0⟩)/L_y (ch4 eq. 4.4, §2.5) takes ⟨ξ_y,0⟩ from the equivalent
//! non-cohesive run: the point's scene without `[effects.cohesion]`, run once per distinct
//! reference, its clusters counted with the same contact tolerance (the cohesive point's d0).
//! y is the gradient axis, the one that crosses the sliding boundary. The averages run from the
//! end of the start-up transient of T/(γ̇D)², by the marginal standard error rule (MSER-5), to
//! the end of the run (the second half when MSER finds no end in the first half, with an empty
//! `steady_from_strain`), with the standard error of 5 blocks. Over the same window the energy
//! budget (ch4 §1.5): (ΔW − ΔD)/ΔW with the boundary work W, and (ΔH − ΔD)/ΔH with the viscous
//! heating H = ∫τ_yxγ̇V dt, D the dashpot and frictional dissipation (see `EnergyCounters`).
//! `--set KEY=VALUE` changes the scene for every run (e.g. a shorter strain); `--jobs J` runs J
//! points at once, each on its own thread pool, with the same results as one at a time.

use crate::cli::SweepArgs;
use crate::cmd::analyzed::{read_columns, AnalyzedRun};
use crate::cmd::sweep_table::{self, Point, Set, AVERAGED, XI_Y};
use crate::plot::Mark;
use crate::runner::stop_flag;
use anyhow::{bail, Context};
use grains_core::scene::Scene;
use grains_core::stats::mser_truncation;
use grains_stream::schema::run_end::Status;
use std::collections::HashMap;
use std::fmt::Write as _;
use std::process::ExitCode;

/// A parsed `KEY=LO..HI:N`.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepParam {
    /// Dotted scene key (`effects.cohesion.ha0`).
    pub key: String,
    /// The values, in order.
    pub values: Vec<f64>,
}

/// Parses `KEY=LO..HI:N` (N ≥ 2; geometric when LO, HI > 0 unless `linear`) or a list of
/// values, `KEY=V1,V2,...` (one or more, in that order).
pub fn parse_param(s: &str, linear: bool) -> anyhow::Result<SweepParam> {
    let bad = || {
        anyhow::anyhow!(
            "--param {s}: expected KEY=LO..HI:N or KEY=V1,V2,..., e.g. effects.cohesion.ha0=1e-2..1e2:9"
        )
    };
    let (key, range) = s.split_once('=').ok_or_else(bad)?;
    if key.trim().is_empty() {
        return Err(bad());
    }
    if !range.contains("..") {
        let values = range
            .split(',')
            .map(|v| v.trim().parse::<f64>().ok().filter(|v| v.is_finite()))
            .collect::<Option<Vec<f64>>>()
            .ok_or_else(bad)?;
        return Ok(SweepParam {
            key: key.trim().to_string(),
            values,
        });
    }
    let (span, n) = range.split_once(':').ok_or_else(bad)?;
    let (lo, hi) = span.split_once("..").ok_or_else(bad)?;
    let (lo, hi): (f64, f64) = (
        lo.trim().parse().map_err(|_| bad())?,
        hi.trim().parse().map_err(|_| bad())?,
    );
    let n: usize = n.trim().parse().map_err(|_| bad())?;
    if n < 2 || !lo.is_finite() || !hi.is_finite() || key.trim().is_empty() {
        bail!("--param {s}: N must be ≥ 2 and LO, HI finite");
    }
    let geometric = !linear && lo > 0.0 && hi > 0.0;
    let values = (0..n)
        .map(|i| {
            let f = i as f64 / (n - 1) as f64;
            if geometric {
                lo * (hi / lo).powf(f)
            } else {
                lo + (hi - lo) * f
            }
        })
        .collect();
    Ok(SweepParam {
        key: key.trim().to_string(),
        values,
    })
}

/// The scene text with `key` set to `value`; the tables on the way must exist (the error names
/// the file and the key).
pub fn with_value(file: &str, text: &str, key: &str, value: f64) -> anyhow::Result<String> {
    with_toml_value(file, text, key, toml::Value::Float(value))
}

/// [`with_value`] for any TOML value. Numbers follow the key's type in the scene: an integer key
/// (a count) takes a whole float as an integer, a float key takes an integer as a float.
pub fn with_toml_value(
    file: &str,
    text: &str,
    key: &str,
    value: toml::Value,
) -> anyhow::Result<String> {
    let mut doc: toml::Table = text.parse().with_context(|| format!("{file}: not TOML"))?;
    let parts: Vec<&str> = key.split('.').collect();
    let (last, path) = parts.split_last().context("empty key")?;
    let mut t = &mut doc;
    for (i, p) in path.iter().enumerate() {
        t = t
            .get_mut(*p)
            .and_then(toml::Value::as_table_mut)
            .with_context(|| {
                format!(
                    "{file}: the sweep key {key} needs the table [{}], which the scene does not have",
                    parts[..=i].join(".")
                )
            })?;
    }
    let v = match (t.get(*last), value) {
        (Some(toml::Value::Integer(_)), toml::Value::Float(x)) if x.fract() == 0.0 => {
            toml::Value::Integer(x as i64)
        }
        (Some(toml::Value::Float(_)), toml::Value::Integer(n)) => toml::Value::Float(n as f64),
        (_, v) => v,
    };
    t.insert((*last).to_string(), v);
    Ok(toml::to_string(&doc)?)
}

/// Parses a `--set KEY=VALUE`; VALUE is TOML (a number, a quoted string, true/false).
pub fn parse_set(s: &str) -> anyhow::Result<(String, toml::Value)> {
    let bad = || anyhow::anyhow!("--set {s}: expected KEY=VALUE, e.g. shear.strain=6");
    let (key, value) = s.split_once('=').ok_or_else(bad)?;
    let key = key.trim();
    if key.is_empty() {
        return Err(bad());
    }
    let doc: toml::Table = format!("v = {}", value.trim()).parse().map_err(|_| {
        anyhow::anyhow!(
            "--set {s}: {} is not a TOML value (quote strings)",
            value.trim()
        )
    })?;
    let v = doc.get("v").cloned().ok_or_else(bad)?;
    Ok((key.to_string(), v))
}

/// Mean and standard error (5 blocks) of `x` from index `from`.
pub(crate) fn block_mean(x: &[f64], from: usize) -> (f64, f64) {
    let v: Vec<f64> = x[from.min(x.len())..]
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .collect();
    if v.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    let se = five_block_error(v.len(), |r| {
        let size = r.len() as f64;
        v[r].iter().sum::<f64>() / size
    });
    (mean, se)
}

/// Standard error from 5 equal blocks of `n` rows: the sample spread of `block(rows)`, one
/// value per block, over √5 (NaN with fewer than 2 blocks).
fn five_block_error(n: usize, block: impl Fn(std::ops::Range<usize>) -> f64) -> f64 {
    let nb = 5.min(n);
    let size = n / nb.max(1);
    if nb < 2 || size == 0 {
        return f64::NAN;
    }
    let b: Vec<f64> = (0..nb).map(|k| block(k * size..(k + 1) * size)).collect();
    let bm = b.iter().sum::<f64>() / nb as f64;
    let var = b.iter().map(|x| (x - bm).powi(2)).sum::<f64>() / (nb - 1) as f64;
    (var / nb as f64).sqrt()
}

/// Ratio of the means of `num` and `den` from index `from` (rows where both are finite), with
/// its standard error from 5 blocks (the ratio estimator: the spread of the blocks'
/// a_b − R b_b over the mean of `den`). µ = τ/P taken this way stays finite where the pressure
/// of some intervals crosses zero, which a mean of each interval's τ/P does not.
pub(crate) fn block_ratio(num: &[f64], den: &[f64], from: usize) -> (f64, f64) {
    let pairs: Vec<(f64, f64)> = num
        .iter()
        .zip(den)
        .skip(from)
        .map(|(&a, &b)| (a, b))
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .collect();
    if pairs.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let mean = |v: &[(f64, f64)]| {
        let n = v.len() as f64;
        let (a, b) = v.iter().fold((0.0, 0.0), |s, p| (s.0 + p.0, s.1 + p.1));
        (a / n, b / n)
    };
    let (a, b) = mean(&pairs);
    let ratio = a / b;
    let se = five_block_error(pairs.len(), |r| {
        let (ab, bb) = mean(&pairs[r]);
        ab - ratio * bb
    });
    (ratio, se / b.abs())
}

/// (ΔW − ΔD)/ΔW and (ΔH − ΔD)/ΔH between row `from` and the last row of the stress table; H is
/// NaN in tables made before the step integrated it.
fn budget(stress: &HashMap<String, Vec<f64>>, from: usize) -> (f64, f64) {
    let delta = |c: &str| {
        stress.get(c).and_then(|x| match (x.get(from), x.last()) {
            (Some(a), Some(b)) => Some(b - a),
            _ => None,
        })
    };
    let d = match (delta("dissipated_dashpot"), delta("dissipated_friction")) {
        (Some(a), Some(b)) => a + b,
        _ => return (f64::NAN, f64::NAN),
    };
    let rel = |x: Option<f64>| x.map_or(f64::NAN, |x| (x - d) / x);
    (rel(delta("shear_work")), rel(delta("viscous_heating")))
}

/// The stress columns for which the `stress` analyzer also gives every-step means between
/// frames (from the step's stress impulse); the sweep averages those where the tables have
/// them: a frame's own value is one state's, which in a stiff cohesive packing swings by tens of
/// times the mean. Tables from before the impulse fall back to the frames' values.
const INTERVAL: [&str; 5] = ["sigma_star", "tau", "P", "tau_bagnold", "P_bagnold"];

/// The every-step means of column `c` between frames, when `c` has them and the table holds
/// any finite one.
fn averaged_column(t: &HashMap<String, Vec<f64>>, c: &str) -> Option<Vec<f64>> {
    if !INTERVAL.contains(&c) {
        return None;
    }
    let x = t.get(&format!("{c}_interval"))?;
    x.iter().any(|v| v.is_finite()).then(|| x.clone())
}

/// The analyzers every point runs with.
const ANALYZERS: &str = "stress,temperature,clusters,anisotropy";

fn collect(tables_dir: &std::path::Path, run_id: &str, value: f64) -> anyhow::Result<Point> {
    let dir = tables_dir.join(run_id);
    let dir = dir.as_path();
    let tables: HashMap<&str, HashMap<String, Vec<f64>>> = ANALYZERS
        .split(',')
        .map(|t| Ok((t, read_columns(&dir.join(format!("analysis_{t}.arrow")))?)))
        .collect::<anyhow::Result<_>>()?;
    let te = &tables["temperature"];
    let get = |t: &HashMap<String, Vec<f64>>, c: &str| -> anyhow::Result<Vec<f64>> {
        t.get(c)
            .cloned()
            .with_context(|| format!("{}: no column {c}", dir.display()))
    };
    // The averages start where MSER-5 puts the end of the start-up transient of T/(γ̇D)²
    // (grains_core::stats); when it finds none in the first half: the second half of the run,
    // and the table says so.
    let t_scaled = get(te, "T_scaled")?;
    let strain = get(te, "strain")?;
    let from = mser_truncation(&t_scaled);
    let start = from.unwrap_or(t_scaled.len() / 2);
    let mut cols = Vec::new();
    for (table, c) in AVERAGED {
        let t = &tables[table];
        if c == "mu" {
            // µ of the window's mean stresses (the interval means where the table has them).
            let tau = averaged_column(t, "tau").map_or_else(|| get(t, "tau"), Ok)?;
            let p = averaged_column(t, "P").map_or_else(|| get(t, "P"), Ok)?;
            // As the analyzer's µ: none where the mean pressure is not positive (ch4 V9, the
            // metastable states).
            let positive = block_mean(&p, start).0 > 0.0;
            cols.push(if positive {
                block_ratio(&tau, &p, start)
            } else {
                (f64::NAN, f64::NAN)
            });
            continue;
        }
        let x = averaged_column(t, c).map_or_else(|| get(t, c), Ok)?;
        cols.push(block_mean(&x, start));
    }
    Ok(Point {
        value,
        run_id: run_id.to_string(),
        ha_gamma: get(te, "Ha_gamma")?.first().copied().unwrap_or(f64::NAN),
        steady_from: from.map(|i| strain[i]),
        cols,
        xi_star: None,
        budget: budget(&tables["stress"], start),
    })
}

/// The equivalent non-cohesive scene of ch4 eq. 4.4: `text` without `[effects.cohesion]`
/// (None when the scene has no cohesion).
pub fn without_cohesion(file: &str, text: &str) -> anyhow::Result<Option<String>> {
    let mut doc: toml::Table = text.parse().with_context(|| format!("{file}: not TOML"))?;
    let Some(effects) = doc.get_mut("effects").and_then(toml::Value::as_table_mut) else {
        return Ok(None);
    };
    if effects.remove("cohesion").is_none() {
        return Ok(None);
    }
    if let Some(toml::Value::String(name)) = doc.get_mut("name") {
        name.push_str("-reference");
    }
    Ok(Some(toml::to_string(&doc)?))
}

/// A point to run: its value, scene, contact tolerance (in D) and reference (index into the
/// distinct reference scenes).
struct Planned {
    value: f64,
    scene: Scene,
    tol_d: Option<f64>,
    l_y: f64,
    reference: Option<usize>,
}

/// Runs `f` on every item, `jobs` at a time, each worker on its own rayon pool of
/// max(1, T / jobs) threads (T the pool size of the caller, `--threads`). The results keep the
/// order of `items`; the first error is returned once every started run has ended.
fn run_jobs<I: Sync, R: Send>(
    items: &[I],
    jobs: usize,
    f: impl Fn(&I) -> anyhow::Result<R> + Sync,
) -> anyhow::Result<Vec<R>> {
    if jobs <= 1 {
        return items.iter().map(&f).collect();
    }
    let threads = (rayon::current_num_threads() / jobs).max(1);
    let next = std::sync::atomic::AtomicUsize::new(0);
    let slots: Vec<std::sync::Mutex<Option<anyhow::Result<R>>>> =
        items.iter().map(|_| std::sync::Mutex::new(None)).collect();
    std::thread::scope(|s| -> anyhow::Result<()> {
        let mut workers = Vec::new();
        for _ in 0..jobs.min(items.len()) {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .context("building a worker pool for --jobs")?;
            let (next, slots, f) = (&next, &slots, &f);
            workers.push(s.spawn(move || loop {
                let k = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let Some(item) = items.get(k) else { break };
                let r = pool.install(|| f(item));
                let failed = r.is_err();
                if let Ok(mut slot) = slots[k].lock() {
                    *slot = Some(r);
                }
                if failed {
                    // Start nothing new after a failure; the runs under way finish.
                    next.store(items.len(), std::sync::atomic::Ordering::Relaxed);
                }
            }));
        }
        for w in workers {
            if w.join().is_err() {
                bail!("a sweep worker panicked");
            }
        }
        Ok(())
    })?;
    slots
        .into_iter()
        .map(|m| {
            m.into_inner()
                .ok()
                .flatten()
                .unwrap_or_else(|| Err(anyhow::anyhow!("not run: an earlier point failed")))
        })
        .collect()
}

/// The points of an earlier sweep from its `runs.csv` (kind, value or reference index, run id)
/// and tables, in the order of the jobs: references, then the planned points (matched by value).
fn recollect(
    runs_csv: &std::path::Path,
    tables: &std::path::Path,
    references: usize,
    planned: &[Planned],
) -> anyhow::Result<Vec<Option<Point>>> {
    let text = std::fs::read_to_string(runs_csv).with_context(|| {
        format!(
            "--recollect needs {} from an earlier sweep into this --out",
            runs_csv.display()
        )
    })?;
    let mut rows = Vec::new();
    for (k, line) in text.lines().enumerate().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let v: Option<f64> = f.get(1).and_then(|v| v.parse().ok());
        match (f.as_slice(), v) {
            ([kind @ ("reference" | "point"), _, id], Some(v)) => rows.push((*kind, v, *id)),
            _ => bail!(
                "{}:{}: expected kind,value,run_id with kind reference or point",
                runs_csv.display(),
                k + 1
            ),
        }
    }
    let find = |kind: &str, v: f64| rows.iter().find(|r| r.0 == kind && r.1 == v).map(|r| r.2);
    let mut out = Vec::new();
    for r in 0..references {
        out.push(match find("reference", r as f64) {
            Some(id) => Some(collect(tables, id, f64::NAN)?),
            None => None,
        });
    }
    for pl in planned {
        out.push(match find("point", pl.value) {
            Some(id) => Some(collect(tables, id, pl.value)?),
            None => {
                eprintln!(
                    "{}: no run for the value {:e}",
                    runs_csv.display(),
                    pl.value
                );
                None
            }
        });
    }
    Ok(out)
}

/// A sweep's name in the figure's legend: its directory's last component.
fn dir_name(d: &std::path::Path) -> String {
    d.file_name().map_or_else(
        || d.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}

/// `grains sweep`.
pub fn exec(a: SweepArgs) -> anyhow::Result<ExitCode> {
    let mut base = super::load_scene(Some(&a.scene)).map_err(|e| anyhow::anyhow!("{e}"))?;
    let p = parse_param(&a.param, a.linear)?;
    if a.jobs == 0 {
        bail!("--jobs 0: at least one point must run at a time");
    }
    if a.jobs > 1 && a.run.bus.bus.contains("zenoh") {
        bail!(
            "--jobs {} with --bus {}: runs at once need the iox2 bus (each zenoh run would listen on the same endpoint)",
            a.jobs,
            a.run.bus.bus
        );
    }
    for s in &a.set {
        let (key, value) = parse_set(s)?;
        base.text = with_toml_value(&base.path, &base.text, &key, value)?;
    }
    if !a.set.is_empty() {
        base.path = format!("{} ({})", base.path, a.set.join(", "));
    }
    // Other sweeps drawn beside this one are read before any point runs: a bad table fails now,
    // not hours later.
    let compared: Vec<(String, Vec<Point>)> = a
        .compare
        .iter()
        .map(|d| Ok((dir_name(d), sweep_table::read_csv(&d.join("sweep.csv"))?)))
        .collect::<anyhow::Result<_>>()?;
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let tables = a.out.join("tables");
    // Every point, and its non-cohesive reference, is built (and validated) before the first
    // one runs.
    let mut planned = Vec::new();
    let mut references: Vec<(String, Option<f64>, Scene)> = Vec::new();
    for &v in &p.values {
        let text = with_value(&base.path, &base.text, &p.key, v)?;
        let label = format!("{} ({} = {v:.4e})", base.path, p.key);
        let scene = Scene::parse(&label, &text).map_err(|e| anyhow::anyhow!("{e}"))?;
        let b = scene.resolve().map_err(|e| anyhow::anyhow!("{e}"))?;
        let diameter = b.table.get("D").or(b.table.get("l_ref")).unwrap_or(1.0);
        let tol_d = b.table.get("d0").map(|d0| d0 / diameter);
        let reference = match without_cohesion(&label, &text)? {
            _ if a.no_reference => None,
            None => None,
            Some(rt) => Some(
                match references
                    .iter()
                    .position(|(t, k, _)| *t == rt && *k == tol_d)
                {
                    Some(i) => i,
                    None => {
                        let rl = format!("{label}, without [effects.cohesion]");
                        let rs = Scene::parse(&rl, &rt).map_err(|e| anyhow::anyhow!("{e}"))?;
                        rs.resolve().map_err(|e| anyhow::anyhow!("{e}"))?;
                        references.push((rt, tol_d, rs));
                        references.len() - 1
                    }
                },
            ),
        };
        planned.push(Planned {
            value: v,
            scene,
            tol_d,
            l_y: b.world.domain.lengths().y,
            reference,
        });
    }
    let stop = stop_flag();
    let run_point =
        |scene: &Scene, tol_d: Option<f64>, value: f64| -> anyhow::Result<Option<Point>> {
            let options: Vec<String> = tol_d
                .map(|t| vec!["--contact-tol".into(), format!("{t:e}")])
                .unwrap_or_default();
            let runner = AnalyzedRun {
                args: &a.run,
                analyzers: ANALYZERS,
                options: &options,
                tables: &tables,
                stop: stop.clone(),
            };
            let (name, run_id, status) = runner.run(scene)?;
            match status {
                Status::Completed => Ok(Some(collect(&tables, &run_id, value)?)),
                Status::Interrupted => bail!("{name}: interrupted"),
                other => {
                    eprintln!("{name} at {} = {value}: run ended {}", p.key, other.name());
                    Ok(None)
                }
            }
        };
    // The references run first (one at a time they finish before the points that need them;
    // with --jobs the pairing happens after all runs).
    let jobs: Vec<(&Scene, Option<f64>, f64)> = references
        .iter()
        .map(|(_, tol_d, rs)| (rs, *tol_d, f64::NAN))
        .chain(planned.iter().map(|pl| (&pl.scene, pl.tol_d, pl.value)))
        .collect();
    let runs_csv = a.out.join("runs.csv");
    let results = if a.recollect {
        recollect(&runs_csv, &tables, references.len(), &planned)?
    } else {
        let results = run_jobs(&jobs, a.jobs, |&(scene, tol_d, value)| {
            if value.is_nan() {
                println!("\n-- non-cohesive reference for <xi_y*> (ch4 eq. 4.4)");
            }
            run_point(scene, tol_d, value)
        })?;
        // Which run gave each point, so that `--recollect` can average the tables again.
        let mut list = String::from("kind,value,run_id\n");
        for (k, pt) in results.iter().enumerate() {
            if let Some(pt) = pt {
                let _ = match k.checked_sub(references.len()) {
                    None => writeln!(list, "reference,{k},{}", pt.run_id),
                    Some(_) => writeln!(list, "point,{:e},{}", pt.value, pt.run_id),
                };
            }
        }
        std::fs::write(&runs_csv, list)
            .with_context(|| format!("writing {}", runs_csv.display()))?;
        results
    };
    let mut results = results.into_iter();
    let reference_xi: Vec<Option<(f64, f64)>> = results
        .by_ref()
        .take(references.len())
        .map(|pt| pt.map(|pt| pt.cols[XI_Y]))
        .collect();
    let mut points = Vec::new();
    for (pl, pt) in planned.iter().zip(results) {
        if let Some(mut pt) = pt {
            if let Some(Some((x0, se0))) = pl.reference.map(|r| reference_xi[r]) {
                let (x, se) = pt.cols[XI_Y];
                pt.xi_star = Some((
                    (x0, se0),
                    (
                        2.0 * (x - x0) / pl.l_y,
                        2.0 * (se * se + se0 * se0).sqrt() / pl.l_y,
                    ),
                ));
            }
            points.push(pt);
        }
    }
    println!(
        "\n{:>12} {:>10} {:>8} {:>22} {:>22} {:>10} {:>10} {:>7} {:>20} {:>8} {:>6} {:>20} {:>20} {:>20} {:>9} {:>9}",
        p.key,
        "Ha_gamma",
        "steady@",
        "sigma*",
        "mu",
        "T/(gD)^2",
        "Ha_T",
        "<Z>",
        "<xi_y*>",
        "Phi_loc",
        "perc_y",
        "tau/(rho D^2 g^2)",
        "P/(rho D^2 g^2)",
        "u21/u00",
        "(W-D)/W",
        "(H-D)/H"
    );
    for pt in &points {
        let (xs, xs_se) = pt.xi_star_y();
        let (bw, bh) = pt.budget;
        let c = &pt.cols;
        println!(
            "{:>12.4e} {:>10.4e} {:>8} {:>12.4e} ± {:<8.2e} {:>12.4e} ± {:<8.2e} {:>10.4e} {:>10.4e} {:>7.3} {:>10.3e} ± {:<7.1e} {:>8.3} {:>6.2} {:>10.4e} ± {:<7.1e} {:>10.4e} ± {:<7.1e} {:>10.3e} ± {:<7.1e} {:>+9.4} {:>+9.4}",
            pt.value,
            pt.ha_gamma,
            pt.steady_from.map_or("never".into(), |s| format!("{s:.2}")),
            c[0].0,
            c[0].1,
            c[1].0,
            c[1].1,
            c[4].0,
            c[5].0,
            c[6].0,
            xs,
            xs_se,
            c[8].0,
            c[9].0,
            c[10].0,
            c[10].1,
            c[11].0,
            c[11].1,
            c[12].0,
            c[12].1,
            bw,
            bh
        );
        if pt.steady_from.is_none() {
            println!("             (never steady: averaged over the second half; lengthen [shear] strain)");
        }
    }
    let csv_path = a.out.join("sweep.csv");
    std::fs::write(&csv_path, sweep_table::csv(&p.key, &points))
        .with_context(|| format!("writing {}", csv_path.display()))?;
    let png_path = a.out.join("sweep.png");
    let mut sets = vec![Set {
        label: if compared.is_empty() {
            String::new()
        } else {
            a.label.clone().unwrap_or_else(|| dir_name(&a.out))
        },
        points: &points,
        mark: Mark::Points,
    }];
    sets.extend(compared.iter().map(|(label, pts)| Set {
        label: label.clone(),
        points: pts,
        mark: Mark::Hollow,
    }));
    sweep_table::figure(&png_path, &sets)?;
    println!(
        "\ntable {}, figure {}",
        csv_path.display(),
        png_path.display()
    );
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_geometric_and_linear_ranges() {
        let p = parse_param("effects.cohesion.ha0=1e-2..1e2:5", false).unwrap();
        assert_eq!(p.key, "effects.cohesion.ha0");
        let want = [1e-2, 1e-1, 1.0, 10.0, 100.0];
        for (a, b) in p.values.iter().zip(want) {
            assert!((a / b - 1.0).abs() < 1e-12, "{a} vs {b}");
        }
        let l = parse_param("shear.rate=0..1:3", false).unwrap();
        assert_eq!(l.values, vec![0.0, 0.5, 1.0]);
        assert!(parse_param("x=1..2", false).is_err());
        assert!(parse_param("x=1..2:1", false).is_err());
        // A list: the values as given, one or more, all finite.
        let v = parse_param("shear.rate=31.6, 1.0,0.5623413251903491", false).unwrap();
        assert_eq!(v.values, vec![31.6, 1.0, 0.5623413251903491]);
        assert_eq!(parse_param("x=2", false).unwrap().values, vec![2.0]);
        assert!(parse_param("x=1,nan", false).is_err());
        assert!(parse_param("x=1,,2", false).is_err());
        assert!(parse_param("=1,2", false).is_err());
    }

    #[test]
    fn sets_a_key_and_names_a_missing_table() {
        let t = "[effects.cohesion]\nha0 = 1.0\n[particles]\ncount = 500\n";
        let s = with_value("s.toml", t, "effects.cohesion.ha0", 0.25).unwrap();
        assert!(s.contains("ha0 = 0.25"), "{s}");
        let s = with_value("s.toml", t, "particles.count", 800.0).unwrap();
        assert!(s.contains("count = 800"), "{s}");
        let e = with_value("s.toml", t, "effects.friction.mu", 0.1)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("s.toml") && e.contains("[effects.friction]"),
            "{e}"
        );
    }

    #[test]
    fn set_reads_toml_values_and_keeps_the_key_type() {
        let t = "[shear]\nstrain = 20.0\n[particles]\ncount = 500\n";
        let (k, v) = parse_set("shear.strain=6").unwrap();
        let s = with_toml_value("s.toml", t, &k, v).unwrap();
        assert!(s.contains("strain = 6.0"), "{s}");
        let (k, v) = parse_set("particles.count=800.0").unwrap();
        assert!(with_toml_value("s.toml", t, &k, v)
            .unwrap()
            .contains("count = 800\n"));
        let (k, v) = parse_set("shear.label = \"a b\"").unwrap();
        assert!(with_toml_value("s.toml", t, &k, v)
            .unwrap()
            .contains("label = \"a b\""));
        let e = parse_set("shear.label=a b").unwrap_err().to_string();
        assert!(e.contains("not a TOML value"), "{e}");
        assert!(parse_set("=3").is_err() && parse_set("strain").is_err());
    }

    #[test]
    fn jobs_keep_the_order_and_report_the_failure() {
        let items: Vec<u64> = (1..=7).collect();
        // Later items finish first: the results still come back in the items' order.
        let slow_first = |&x: &u64| {
            std::thread::sleep(std::time::Duration::from_millis(8 * (8 - x)));
            Ok(x * x)
        };
        let want: Vec<u64> = items.iter().map(|x| x * x).collect();
        assert_eq!(run_jobs(&items, 3, slow_first).unwrap(), want);
        assert_eq!(run_jobs(&items, 1, slow_first).unwrap(), want);
        let e = run_jobs(&items, 2, |&x: &u64| {
            if x == 3 {
                bail!("point 3 failed")
            }
            Ok(x)
        })
        .unwrap_err();
        assert_eq!(e.to_string(), "point 3 failed");
    }

    #[test]
    fn budget_over_the_window_and_without_the_heating_counter() {
        let col = |v: &[f64]| v.to_vec();
        let mut t: HashMap<String, Vec<f64>> = HashMap::new();
        t.insert("shear_work".into(), col(&[0.0, 10.0, 110.0]));
        t.insert("dissipated_dashpot".into(), col(&[0.0, 5.0, 95.0]));
        t.insert("dissipated_friction".into(), col(&[0.0, 1.0, 6.0]));
        t.insert("viscous_heating".into(), col(&[0.0, 9.0, 104.0]));
        // From row 1: W 100, D 95, H 95.
        let (w, h) = budget(&t, 1);
        assert!((w - 0.05).abs() < 1e-12 && h.abs() < 1e-12, "{w} {h}");
        t.remove("viscous_heating");
        let (w, h) = budget(&t, 1);
        assert!((w - 0.05).abs() < 1e-12 && h.is_nan());
        t.remove("dissipated_friction");
        assert!(budget(&t, 1).0.is_nan());
    }

    #[test]
    fn the_stresses_are_averaged_from_the_interval_means_where_the_tables_have_them() {
        let col = |v: &[f64]| v.to_vec();
        let mut t: HashMap<String, Vec<f64>> = HashMap::new();
        t.insert("P".into(), col(&[-9.0, 9.0, -9.0]));
        t.insert("P_interval".into(), col(&[f64::NAN, 1.0, 2.0]));
        t.insert("T_scaled_interval".into(), col(&[1.0, 1.0, 1.0]));
        assert_eq!(averaged_column(&t, "P").unwrap()[1..], [1.0, 2.0]);
        // Only the stress columns have interval means.
        assert_eq!(averaged_column(&t, "T_scaled"), None);
        // Older tables: the frames' own values.
        assert_eq!(averaged_column(&t, "tau"), None);
        t.insert("tau_interval".into(), col(&[f64::NAN; 3]));
        assert_eq!(averaged_column(&t, "tau"), None);
    }

    #[test]
    fn mu_is_the_ratio_of_the_window_means() {
        // A pressure that crosses zero in some intervals, τ = 0.5 P + 1 everywhere: the mean
        // of the intervals' τ/P is ruled by the intervals near P = 0, the ratio of the means
        // is (0.5 ⟨P⟩ + 1)/⟨P⟩.
        let p: Vec<f64> = (0..100)
            .map(|i| 4.0 + 5.0 * (0.7 * i as f64).sin())
            .collect();
        let tau: Vec<f64> = p.iter().map(|p| 0.5 * p + 1.0).collect();
        let mut with_nan = p.clone();
        with_nan[0] = f64::NAN;
        let (r, se) = block_ratio(&tau, &with_nan, 0);
        let mp = p[1..].iter().sum::<f64>() / 99.0;
        assert!((r - (0.5 * mp + 1.0) / mp).abs() < 1e-12, "{r}");
        assert!(se.is_finite() && se > 0.0 && se < 0.05, "{se}");
        let (m_of_ratios, _) = block_mean(
            &tau.iter().zip(&p).map(|(t, p)| t / p).collect::<Vec<_>>(),
            1,
        );
        assert!((m_of_ratios - r).abs() > 0.1, "{m_of_ratios} vs {r}");
        // Proportional columns: the ratio exactly, no spread.
        let twice: Vec<f64> = p.iter().map(|p| 2.0 * p).collect();
        assert_eq!(block_ratio(&twice, &p, 10), (2.0, 0.0));
        assert!(block_ratio(&[f64::NAN], &[1.0], 0).0.is_nan());
    }

    #[test]
    fn block_mean_from_the_steady_start() {
        let x: Vec<f64> = (0..20)
            .map(|i| if i < 10 { 100.0 } else { 1.0 + (i % 2) as f64 })
            .collect();
        let (m, se) = block_mean(&x, 10);
        assert!((m - 1.5).abs() < 1e-12);
        assert!(se.is_finite() && se < 0.5);
    }
}
