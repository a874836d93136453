//! `cooling`: granular temperature T_g = Σ|v − ū|²/(3N), its rate, the quality factor
//! Q = T/T_Haff, collisions per particle from the contact events, the measured collision
//! frequency (from `collisions_new`) against Enskog's at the same T, |Ha|(t) and v_crit/√(2T), each beside the three theory curves
//! (Haff, eq. 3.6, eq. 3.7), the eq. 3.8 coordination number and the App. G monomer fraction on
//! the same axis s = t/τ_Haff.
//!
//! Note: ch3 §4 items 1–4 (definitions), §2.6 (theory on the DEM axis), §5.2 (values).
//! Parameters from run/start: ε (`eps`), |Ha0| at `v_f_ref` (`Ha0`), `T0`, `phi`, `D`,
//! `tau_Haff`, `cutoff_d0` (the well is shifted at its cutoff, so the depth a pair falls through
//! is (1 − 1/cutoff)|Φ_c| and the theory uses |Ha0|(1 − 1/cutoff) v_f_ref²/T0), `t_c`.
//! Collisions: every contact onset counts in `collisions`; `collisions_new` leaves out onsets
//! of a pair whose previous contact ended less than `recontact_window` contact times before
//! (the re-collisions of a pair stuck in the well, ch3 §4 item 4); `z_sticking` = 2 × (collisions
//! followed by such a re-contact)/N is the cumulative sticking-collision count that eq. 3.8
//! predicts when nothing breaks up (ch3 §4 item 3).

use crate::analyzer::{Analyzer, AnalyzerError, FrameCtx, Needs, Output, RunInfo};
use crate::table::Table;
use grains_core::theory::cooling::{CoolingTheory, Law};
use grains_core::theory::enskog;
use grains_stream::header::Header;
use grains_stream::schema::contacts::Event;
use std::collections::{BTreeMap, HashMap};

/// The cooling analyzer.
pub struct Cooling {
    recontact_window: f64,
    theory: Option<CoolingTheory>,
    scales: Scales,
    /// Onsets per contacts message, keyed by the step of the frame that closes it: (all, new).
    onsets: BTreeMap<u64, [u64; 3]>,
    last_end: HashMap<(u64, u64), u64>,
    /// Pairs whose current collision has already been counted as sticking.
    stuck: std::collections::HashSet<(u64, u64)>,
    prev: Option<(f64, f64, f64)>,
    last: Option<String>,
}

#[derive(Default, Clone, Copy)]
struct Scales {
    t0: f64,
    tau: f64,
    phi: f64,
    d: f64,
    eps: f64,
    ha_t0: f64,
    dt: f64,
    t_c: f64,
    n: f64,
    s_b: f64,
}

impl Cooling {
    /// A cooling analyzer; `recontact_window` in contact times (≥ 0).
    pub fn new(recontact_window: f64) -> Result<Self, AnalyzerError> {
        if !(recontact_window >= 0.0 && recontact_window.is_finite()) {
            return Err(AnalyzerError::Option {
                analyzer: "cooling",
                option: "--recontact-window",
                value: recontact_window,
                allowed: ">= 0 contact times".into(),
            });
        }
        Ok(Self {
            recontact_window,
            theory: None,
            scales: Scales::default(),
            onsets: BTreeMap::new(),
            last_end: HashMap::new(),
            stuck: Default::default(),
            prev: None,
            last: None,
        })
    }

    /// (all onsets, new collisions, sticking collisions) up to `step`.
    fn collisions_until(&self, step: u64) -> [u64; 3] {
        self.onsets
            .range(..=step)
            .fold([0; 3], |a, (_, c)| [a[0] + c[0], a[1] + c[1], a[2] + c[2]])
    }
}

impl Analyzer for Cooling {
    fn name(&self) -> &'static str {
        "cooling"
    }

    fn needs(&self) -> Needs {
        Needs {
            contacts: true,
            ..Needs::default()
        }
    }

    fn start(&mut self, run: &RunInfo) -> Result<(), AnalyzerError> {
        let name = self.name();
        let t0 = run.require(name, "T0")?;
        let eps = run.require(name, "eps")?;
        let v_ref = run.param("v_f_ref").unwrap_or(t0.sqrt());
        let cutoff = run.param("cutoff_d0");
        let ha0 = run.param("Ha0").unwrap_or(0.0);
        let depth = cutoff.map_or(1.0, |c| 1.0 - 1.0 / c);
        let ha_t0 = if ha0 > 0.0 {
            ha0 * v_ref * v_ref / t0 * depth
        } else {
            0.0
        };
        let phi = run.require(name, "phi")?;
        let d = run.require(name, "D")?;
        self.theory = CoolingTheory::new(eps, ha_t0).ok();
        let s_b = self
            .theory
            .and_then(|t| {
                if ha_t0 > 0.0 {
                    t.breakdown_time(50.0)
                } else {
                    None
                }
            })
            .unwrap_or(f64::NAN);
        self.scales = Scales {
            t0,
            tau: run
                .param("tau_Haff")
                .unwrap_or_else(|| enskog::tau_haff(phi, d, eps, t0)),
            phi,
            d,
            eps,
            ha_t0,
            dt: run.start.dt,
            t_c: run.param("t_c").unwrap_or(0.0),
            n: run.start.n_particles as f64,
            s_b,
        };
        Ok(())
    }

    fn contacts(
        &mut self,
        _run: &RunInfo,
        header: &Header,
        events: &[Event],
    ) -> Result<(), AnalyzerError> {
        let window = self.recontact_window * self.scales.t_c / self.scales.dt.max(1e-300);
        let (mut all, mut new, mut stuck) = (0, 0, 0);
        for e in events {
            let key = (e.id_i.min(e.id_j), e.id_i.max(e.id_j));
            if e.began {
                all += 1;
                let recent = self
                    .last_end
                    .get(&key)
                    .is_some_and(|&s| ((e.step - s.min(e.step)) as f64) < window);
                if !recent {
                    new += 1;
                    self.stuck.remove(&key);
                } else if self.stuck.insert(key) {
                    // The first re-contact of a collision: the pair did not escape the well.
                    stuck += 1;
                }
            } else {
                self.last_end.insert(key, e.step);
            }
        }
        let c = self.onsets.entry(header.step).or_default();
        c[0] += all;
        c[1] += new;
        c[2] += stuck;
        Ok(())
    }

    fn compute(&mut self, ctx: &FrameCtx<'_>) -> Result<Vec<Output>, AnalyzerError> {
        let sc = self.scales;
        let t = ctx.header.time;
        let temp = ctx.frame.temperature();
        let s = t / sc.tau;
        let [all, new, stuck] = self.collisions_until(ctx.header.step);
        let c_all = 2.0 * all as f64 / sc.n;
        let c_new = 2.0 * new as f64 / sc.n;
        let z_stick = 2.0 * stuck as f64 / sc.n;
        // Rate and collision frequency over the interval since the previous frame.
        let (dtdt, omega, omega_e) = match self.prev {
            Some((tp, tempp, cp)) if t > tp => {
                let tm = 0.5 * (temp + tempp);
                (
                    (temp - tempp) / (t - tp),
                    (c_new - cp) / (t - tp),
                    enskog::collision_frequency(sc.phi, sc.d, tm),
                )
            }
            _ => (
                f64::NAN,
                f64::NAN,
                enskog::collision_frequency(sc.phi, sc.d, temp),
            ),
        };
        self.prev = Some((t, temp, c_new));
        let theta = temp / sc.t0;
        let th = self.theory;
        let curve = |law: Law| th.map(|th| th.at(law, &[s])[0]);
        let (haff, present, muller) = (curve(Law::Haff), curve(Law::Present), curve(Law::Muller));
        let get = |p: Option<grains_core::theory::cooling::Point>,
                   f: fn(&grains_core::theory::cooling::Point) -> f64| {
            p.as_ref().map_or(f64::NAN, f)
        };
        let q = theta * (1.0 + s) * (1.0 + s);
        let ha = if theta > 0.0 {
            sc.ha_t0 / theta
        } else {
            f64::NAN
        };
        let vcrit = th.map_or(f64::NAN, |th| th.v_crit_scaled(theta));
        self.last = Some(format!(
            "t/tau_Haff {s:.4}: T/T0 {theta:.5} (Haff {:.5}, eq. 3.6 {:.5}, eq. 3.7 {:.5}), collisions/particle {c_all:.3} (new {c_new:.3}, theory {:.3})",
            get(haff, |p| p.theta),
            get(present, |p| p.theta),
            get(muller, |p| p.theta),
            get(present, |p| p.c),
        ));
        let out = Table::new()
            .f64("time", vec![t])
            .f64("s", vec![s])
            .f64("temperature", vec![temp])
            .f64("theta", vec![theta])
            .f64("dT_dt", vec![dtdt])
            .f64("q", vec![q])
            .f64("collisions", vec![c_all])
            .f64("collisions_new", vec![c_new])
            .f64("z_sticking", vec![z_stick])
            .f64("omega", vec![omega])
            .f64("omega_enskog", vec![omega_e])
            .f64("ha", vec![ha])
            .f64("vcrit_scaled", vec![vcrit])
            .f64("theta_haff", vec![get(haff, |p| p.theta)])
            .f64("theta_present", vec![get(present, |p| p.theta)])
            .f64("theta_muller", vec![get(muller, |p| p.theta)])
            .f64("q_present", vec![get(present, |p| p.q)])
            .f64("z_present", vec![get(present, |p| p.z)])
            .f64("c_present", vec![get(present, |p| p.c)])
            .f64("c_haff", vec![get(haff, |p| p.c)])
            .f64("monomers_present", vec![get(present, |p| p.monomers)])
            .f64("s_breakdown", vec![sc.s_b])
            .f64("ha_t0", vec![sc.ha_t0])
            .f64("eps", vec![sc.eps])
            .output("cooling", ctx.header)?;
        Ok(vec![out])
    }

    fn summary(&self) -> Option<String> {
        self.last.clone()
    }
}
