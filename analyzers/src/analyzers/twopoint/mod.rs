//! `twopoint`: the exact two-point (pair) statistics of ch7 and their closed budgets, on the
//! fly. One pair loop per frame (cell lists bounded by r_max ≤ L/2, parallel, merged in index
//! order, so the tables do not depend on the thread count) feeds several accumulators:
//!
//! - sharp shells ([`shells`]): n⁽²⁾, g, ⟨w_r⟩, ⟨w_r²⟩, ⟨w_⊥²⟩, third moments, ⟨|w|²⟩, ⟨v⟩,
//!   and per acceleration channel ([`inputs::CHANNELS`]) ⟨A_r⟩, ⟨A_r w_r⟩, ⟨A_⊥·w_⊥⟩; with
//!   `--source-sink` the Heaviside split of eqs. 7.25–7.26 (a second pass);
//! - weak-form nodes ([`weak`]): B_k[Q] for Q = 1, w_r, w_r², w_⊥², |w|² and the rate of every
//!   right-hand-side term (flux, geometric, acceleration per channel), integrated in time over
//!   the frames of a window; the residual B(t) − B(t0) − Σ∫terms is the budget's closure, the
//!   time-integration error of the frame cadence (O(Δt²), ch7 §7.7);
//! - optional anisotropic bins ([`torus`]): Cartesian cells of the separation torus
//!   (`--torus-cells M`, all pairs) and cylindrical (r_∥, r_⊥) bins about `--axis`.
//!
//! Frames must carry per-kind forces and the contact list (the run publishes them when it
//! launches this analyzer, with `grains run --forces`, or `[output] forces = true`). In sheared
//! runs velocities are peculiar and separations use the Lees-Edwards images.
//!
//! Outputs: `twopoint` (one row per shell), `twopoint/budget` (one row per node and moment),
//! `twopoint/sharp` (the sharp-bin alternative, one row per shell and moment),
//! `twopoint/summary` (one row: T, dT/dt from Σu'·a, relative residual per moment of both
//! forms, frames in the window), `twopoint/torus`, `twopoint/axial` when asked for. Ensembles
//! pool their pair sums with [`pool`] (`grains-analyze --pool`).

pub mod inputs;
pub mod pool;
pub mod shells;
pub mod torus;
pub mod weak;

use crate::analyzer::{Analyzer, AnalyzerError, FrameCtx, Needs, Output, RunInfo};
use crate::table::Table;
use grains_core::neighbours::fold_pairs_within;
use grains_core::state::equal_mass_temperature;
use grains_core::Vec3;
use inputs::{PairInputs, CHANNELS, NC};
use shells::{ShellSums, Shells, SourceSink, NSUM};
use weak::{Budget, NodeSums, Nodes, MOMENTS, NQ, NT};

/// Settings of the analyzer.
#[derive(Debug, Clone, PartialEq)]
pub struct TwoPointOptions {
    /// Largest separation [D] (capped at half the shortest box side).
    pub r_max: f64,
    /// Shell width [D].
    pub dr: f64,
    /// Test-function half-width and node spacing [D].
    pub node_width: f64,
    /// Heaviside source/sink split (second pass).
    pub source_sink: bool,
    /// Cartesian torus cells per side (0: off).
    pub torus_cells: usize,
    /// Axis of the cylindrical bins (None: off).
    pub axis: Option<usize>,
    /// A channel the run does not measure, inferred as its integral plus the residual (ch8).
    pub infer: Option<usize>,
}

/// The analyzer.
pub struct TwoPoint {
    o: TwoPointOptions,
    m_r: f64,
    l_ref: f64,
    d: f64,
    budget: Option<(u64, Budget, Budget)>,
    frames_in_window: u64,
    windows: u64,
    last_rel: [f64; NQ],
}

/// Everything one pass over the pairs accumulates.
pub struct PairSums {
    /// Per shell.
    pub shells: Vec<ShellSums>,
    /// Per node.
    pub nodes: NodeSums,
}

/// One pass over the pairs within the reach of `shells` and `nodes`.
pub fn accumulate(
    inp: &PairInputs<'_>,
    domain: &grains_core::domain::PeriodicBox,
    sh: &Shells,
    nodes: &Nodes,
) -> PairSums {
    let r_top = sh.edges[sh.len()].max(nodes.r_top());
    let (ns, nn) = (sh.len(), nodes.centre.len());
    fold_pairs_within(
        inp.pos,
        domain,
        r_top,
        (
            || PairSums {
                shells: vec![[0.0; NSUM]; ns],
                nodes: vec![[[0.0; NT]; NQ]; nn],
            },
            |acc: &mut PairSums, i, j, d: Vec3| {
                let p = inp.pair(i, j, d);
                if let Some(k) = sh.of(p.r) {
                    shells::add_pair(&mut acc.shells[k], &p);
                }
                weak::add_pair(nodes, &mut acc.nodes, &p);
            },
            |mut a, b| {
                for (x, y) in a.shells.iter_mut().zip(&b.shells) {
                    for k in 0..NSUM {
                        x[k] += y[k];
                    }
                }
                for (x, y) in a.nodes.iter_mut().zip(&b.nodes) {
                    for m in 0..NQ {
                        for t in 0..NT {
                            x[m][t] += y[m][t];
                        }
                    }
                }
                a
            },
        ),
    )
}

/// The source/sink pass: per shell Σ(A'_r w'_r)^±, Σ(A_⊥·w_⊥)^±.
pub fn source_sink(
    inp: &PairInputs<'_>,
    domain: &grains_core::domain::PeriodicBox,
    sh: &Shells,
    first: &[ShellSums],
) -> Vec<SourceSink> {
    let mean: Vec<(f64, f64)> = first
        .iter()
        .map(|s| {
            let h = shells::count(s);
            let w_r = if h > 0.0 { s[0] / h } else { 0.0 };
            (w_r, shells::mean_indirect_a_r(s))
        })
        .collect();
    fold_pairs_within(
        inp.pos,
        domain,
        sh.edges[sh.len()],
        (
            || vec![[0.0; 4]; sh.len()],
            |acc: &mut Vec<SourceSink>, i, j, d: Vec3| {
                let p = inp.pair(i, j, d);
                if let Some(k) = sh.of(p.r) {
                    shells::add_source_sink(&mut acc[k], &p, mean[k].0, mean[k].1);
                }
            },
            |mut a, b| {
                for (x, y) in a.iter_mut().zip(b) {
                    for k in 0..4 {
                        x[k] += y[k];
                    }
                }
                a
            },
        ),
    )
}

impl TwoPoint {
    /// A twopoint analyzer; options validated here.
    pub fn new(o: TwoPointOptions) -> Result<Self, AnalyzerError> {
        let bad = |option, value, allowed: &str| AnalyzerError::Option {
            analyzer: "twopoint",
            option,
            value,
            allowed: allowed.into(),
        };
        if o.r_max.is_nan() || o.r_max <= 0.0 {
            return Err(bad("--r-max", o.r_max, "> 0 diameters"));
        }
        if o.dr.is_nan() || o.dr <= 0.0 || o.dr >= o.r_max {
            return Err(bad("--dr", o.dr, "0 < dr < r_max diameters"));
        }
        if o.node_width.is_nan() || o.node_width <= 0.0 || 2.0 * o.node_width >= o.r_max {
            return Err(bad(
                "--node-width",
                o.node_width,
                "0 < width < r_max/2 diameters",
            ));
        }
        if o.torus_cells == 1 || o.torus_cells > 64 {
            return Err(bad(
                "--torus-cells",
                o.torus_cells as f64,
                "0 (off) or 2..=64",
            ));
        }
        Ok(Self {
            o,
            m_r: 0.0,
            l_ref: 0.0,
            d: 0.0,
            budget: None,
            frames_in_window: 0,
            windows: 0,
            last_rel: [f64::NAN; NQ],
        })
    }
}

fn no_forces(run: &str) -> AnalyzerError {
    AnalyzerError::Frame {
        analyzer: "twopoint",
        message: format!(
            "frames of run {run} carry no per-kind forces; start the run with `grains run \
             --forces`, `[output] forces = true`, or `grains run --analyze twopoint`"
        ),
    }
}

impl Analyzer for TwoPoint {
    fn name(&self) -> &'static str {
        "twopoint"
    }

    fn needs(&self) -> Needs {
        Needs {
            forces: true,
            ..Needs::default()
        }
    }

    fn start(&mut self, run: &RunInfo) -> Result<(), AnalyzerError> {
        self.m_r = run.require("twopoint", "m_r")?;
        self.l_ref = run.require("twopoint", "l_ref")?;
        self.d = run.diameter();
        self.budget = None;
        Ok(())
    }

    fn compute(&mut self, ctx: &FrameCtx<'_>) -> Result<Vec<Output>, AnalyzerError> {
        let f = ctx.frame;
        let domain = ctx.domain();
        let vel = ctx.velocities();
        let inp = PairInputs::new(f, &vel, self.m_r, self.l_ref)
            .ok_or_else(|| no_forces(&ctx.run.start.run_id))?;
        let half = 0.5 * domain.lengths().min();
        let r_max = (self.o.r_max * self.d).min(half);
        let sh = Shells::new(self.o.dr * self.d, r_max);
        let nodes = Nodes::new(self.o.node_width * self.d, r_max);
        let sums = accumulate(&inp, &domain, &sh, &nodes);

        // The budget window: consecutive frames (a skipped frame starts a new window).
        let seq = ctx.header.seq;
        let t = ctx.header.time;
        let sharp_now = shells::sharp_terms(&sh, &sums.shells);
        match self.budget.as_mut() {
            Some((last, b, sb)) if *last + 1 == seq => {
                b.advance(t, sums.nodes.clone());
                sb.advance(t, sharp_now);
                *last = seq;
                self.frames_in_window += 1;
            }
            _ => {
                self.budget = Some((
                    seq,
                    Budget::start(t, sums.nodes.clone()),
                    Budget::start(t, sharp_now),
                ));
                self.frames_in_window = 1;
                self.windows += 1;
            }
        }
        let Some((_, budget, sharp)) = self.budget.as_ref() else {
            unreachable!("the window was just set")
        };

        let n = f.pos.len() as f64;
        let vol = domain.volume();
        let mut out = Vec::new();

        // Shells.
        let names = shells::mean_names();
        let means: Vec<Vec<f64>> = sums.shells.iter().map(shells::means).collect();
        let mut tab = Table::new()
            .f64("r_lo", sh.edges[..sh.len()].to_vec())
            .f64("r_hi", sh.edges[1..].to_vec())
            .f64(
                "r",
                (0..sh.len())
                    .map(|k| 0.5 * (sh.edges[k] + sh.edges[k + 1]))
                    .collect(),
            )
            .u64(
                "count",
                sums.shells
                    .iter()
                    .map(|s| shells::count(s) as u64)
                    .collect(),
            )
            .f64(
                "g",
                (0..sh.len())
                    .map(|k| {
                        2.0 * shells::count(&sums.shells[k]) / sh.volume(k) * vol / (n * (n - 1.0))
                    })
                    .collect(),
            );
        for (c, name) in names.iter().enumerate() {
            tab = tab.f64(name, means.iter().map(|m| m[c]).collect());
        }
        if self.o.source_sink {
            let ss = source_sink(&inp, &domain, &sh, &sums.shells);
            let per = |k: usize, e: usize, sign: f64| {
                let h = shells::count(&sums.shells[k]);
                if h > 0.0 {
                    sign * 2.0 * ss[k][e] / h
                } else {
                    f64::NAN
                }
            };
            // S = 2⟨(A'w')⁺⟩ ≥ 0, Γ = −2⟨(A'w')⁻⟩ ≥ 0 (ch7 §7.9).
            tab = tab
                .f64("S_par", (0..sh.len()).map(|k| per(k, 0, 1.0)).collect())
                .f64(
                    "Gamma_par",
                    (0..sh.len()).map(|k| per(k, 1, -1.0)).collect(),
                )
                .f64("S_perp", (0..sh.len()).map(|k| per(k, 2, 1.0)).collect())
                .f64(
                    "Gamma_perp",
                    (0..sh.len()).map(|k| per(k, 3, -1.0)).collect(),
                );
        }
        out.push(tab.output("twopoint", ctx.header)?);

        // Budget rows: one per node and moment.
        let nn = nodes.centre.len();
        let rows = nn * NQ;
        let col = |f: &dyn Fn(usize, usize) -> f64| -> Vec<f64> {
            (0..rows).map(|r| f(r / NQ, r % NQ)).collect()
        };
        let now = budget.now();
        let mut tab = Table::new()
            .f64("r_node", col(&|k, _| nodes.centre[k]))
            .f64("volume", col(&|k, _| nodes.volume(k)))
            .u64("moment", (0..rows).map(|r| (r % NQ) as u64).collect())
            .f64("B", col(&|k, m| now[k][m][0]))
            .f64("delta_B", col(&|k, m| now[k][m][0] - budget.b0[k][m][0]))
            .f64("flux_rate", col(&|k, m| now[k][m][1]))
            .f64("geometric_rate", col(&|k, m| now[k][m][2]));
        for (c, name) in CHANNELS.iter().enumerate() {
            tab = tab.f64(&format!("{name}_rate"), col(&|k, m| now[k][m][3 + c]));
        }
        tab = tab
            .f64("flux_integral", col(&|k, m| budget.integral[k][m][1]))
            .f64("geometric_integral", col(&|k, m| budget.integral[k][m][2]));
        for (c, name) in CHANNELS.iter().enumerate() {
            tab = tab.f64(
                &format!("{name}_integral"),
                col(&|k, m| budget.integral[k][m][3 + c]),
            );
        }
        if let Some(c) = self.o.infer {
            tab = tab.f64(
                &format!("{}_inferred_integral", CHANNELS[c]),
                col(&|k, m| budget.integral[k][m][3 + c] + budget.residual(k, m)),
            );
        }
        tab = tab
            .f64("residual", col(&|k, m| budget.residual(k, m)))
            .f64("window_start", col(&|_, _| budget.t0));
        out.push(tab.output("twopoint/budget", ctx.header)?);

        // The sharp-bin alternative: one row per shell and moment (n-weighted, ch7 §7.5).
        let ns = sh.len();
        let rows = ns * NQ;
        let scol = |f: &dyn Fn(usize, usize) -> f64| -> Vec<f64> {
            (0..rows).map(|r| f(r / NQ, r % NQ)).collect()
        };
        let snow = sharp.now();
        let acc_sum = |v: &[f64; NT]| v[3..].iter().sum::<f64>();
        let tab = Table::new()
            .f64("r", scol(&|k, _| 0.5 * (sh.edges[k] + sh.edges[k + 1])))
            .u64("moment", (0..rows).map(|r| (r % NQ) as u64).collect())
            .f64("P", scol(&|k, m| snow[k][m][0]))
            .f64("delta_P", scol(&|k, m| snow[k][m][0] - sharp.b0[k][m][0]))
            .f64("flux_rate", scol(&|k, m| snow[k][m][1]))
            .f64("geometric_rate", scol(&|k, m| snow[k][m][2]))
            .f64("acceleration_rate", scol(&|k, m| acc_sum(&snow[k][m])))
            .f64("flux_integral", scol(&|k, m| sharp.integral[k][m][1]))
            .f64("geometric_integral", scol(&|k, m| sharp.integral[k][m][2]))
            .f64(
                "acceleration_integral",
                scol(&|k, m| acc_sum(&sharp.integral[k][m])),
            )
            .f64("residual", scol(&|k, m| sharp.residual(k, m)));
        out.push(tab.output("twopoint/sharp", ctx.header)?);

        // Summary: single-point link dT/dt = (2/3N) Σ u'·a (equal masses; ch7 §C 2).
        let mean_u: Vec3 = vel.iter().sum::<Vec3>() / n;
        let dtdt = 2.0 / (3.0 * n)
            * (0..f.pos.len())
                .map(|i| {
                    let a: Vec3 = inp.acc.iter().map(|k| k[i]).sum();
                    (vel[i] - mean_u).dot(&a)
                })
                .sum::<f64>();
        for m in 0..NQ {
            self.last_rel[m] = budget.relative_residual(m);
        }
        let mut tab = Table::new()
            .f64("time", vec![t])
            .f64("temperature", vec![equal_mass_temperature(&vel)])
            .f64("dT_dt", vec![dtdt])
            .u64("frames_in_window", vec![self.frames_in_window])
            .f64("r_max", vec![r_max])
            .flag("contact_list", vec![inp.has_pairs()]);
        for (m, q) in MOMENTS.iter().enumerate() {
            tab = tab.f64(&format!("rel_residual_{q}"), vec![self.last_rel[m]]);
        }
        for (m, q) in MOMENTS.iter().enumerate() {
            tab = tab.f64(
                &format!("rel_residual_sharp_{q}"),
                vec![sharp.relative_residual(m)],
            );
        }
        out.push(tab.output("twopoint/summary", ctx.header)?);

        if self.o.torus_cells > 0 {
            let tor = torus::torus(&inp, &domain, self.o.torus_cells);
            let l = domain.lengths();
            let cells = tor.sums.len();
            let centre: Vec<Vec3> = (0..cells).map(|c| tor.centre(c, &l)).collect();
            let cell_v = vol / cells as f64;
            let mean = |k: usize| -> Vec<f64> {
                tor.sums
                    .iter()
                    .map(|s| if s[0] > 0.0 { s[k] / s[0] } else { f64::NAN })
                    .collect()
            };
            let tab = Table::new()
                .f64("r_x", centre.iter().map(|c| c.x).collect())
                .f64("r_y", centre.iter().map(|c| c.y).collect())
                .f64("r_z", centre.iter().map(|c| c.z).collect())
                .u64("count", tor.sums.iter().map(|s| s[0] as u64).collect())
                .f64(
                    "g",
                    tor.sums
                        .iter()
                        .map(|s| s[0] / cell_v * vol / (n * (n - 1.0)))
                        .collect(),
                )
                .f64("w_x", mean(1))
                .f64("w_y", mean(2))
                .f64("w_z", mean(3))
                .f64("A_x", mean(16))
                .f64("A_y", mean(17))
                .f64("A_z", mean(18));
            out.push(tab.output("twopoint/torus", ctx.header)?);
        }
        if let Some(axis) = self.o.axis {
            let (nz, nr, s) = torus::axial(
                &inp,
                &domain,
                axis,
                self.o.dr * self.d,
                self.o.dr * self.d,
                r_max,
            );
            let dz = self.o.dr * self.d;
            let dr = dz;
            let rows = nz * nr;
            let vol_bin = |k: usize| {
                let (kz, kr) = (k / nr, k % nr);
                // Both signs of r_∥: 2 Δz π (r₂² − r₁²).
                let _ = kz;
                2.0 * dz
                    * std::f64::consts::PI
                    * (((kr + 1) as f64 * dr).powi(2) - (kr as f64 * dr).powi(2))
            };
            let mean = |e: usize| -> Vec<f64> {
                s.iter()
                    .map(|b| if b[0] > 0.0 { b[e] / b[0] } else { f64::NAN })
                    .collect()
            };
            let tab = Table::new()
                .f64(
                    "r_par",
                    (0..rows).map(|k| ((k / nr) as f64 + 0.5) * dz).collect(),
                )
                .f64(
                    "r_perp",
                    (0..rows).map(|k| ((k % nr) as f64 + 0.5) * dr).collect(),
                )
                .u64("count", s.iter().map(|b| b[0] as u64).collect())
                .f64(
                    "g",
                    (0..rows)
                        .map(|k| 2.0 * s[k][0] / vol_bin(k) * vol / (n * (n - 1.0)))
                        .collect(),
                )
                .f64("w_par", mean(1))
                .f64("w_par2", mean(2))
                .f64("w_perp2", mean(3))
                .f64("A_par", mean(4));
            out.push(tab.output("twopoint/axial", ctx.header)?);
        }
        Ok(out)
    }

    fn summary(&self) -> Option<String> {
        let res: Vec<String> = MOMENTS
            .iter()
            .zip(self.last_rel)
            .map(|(q, r)| format!("{q} {r:.2e}"))
            .collect();
        Some(format!(
            "budget closure (max |residual| / max |ΔB|) over the last window of {} frames: {}; {} window(s)",
            self.frames_in_window,
            res.join(", "),
            self.windows
        ))
    }
}

/// The channel count (for tests).
pub const CHANNEL_COUNT: usize = NC;
