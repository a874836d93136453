//! The analyzer registry: one line per analyzer (name, what it computes, constructor). Adding an
//! analyzer is its file in `analyzers/` plus its line here.

use crate::analyzer::{Analyzer, AnalyzerError};
use crate::analyzers::{
    anisotropy::Anisotropy,
    clusters::Clusters,
    cooling::Cooling,
    entropy::Entropy,
    fluid::Fluid,
    gas_solid::GasSolid,
    pairs::Pairs,
    stress::Stress,
    temperature::Temperature,
    twopoint::{TwoPoint, TwoPointOptions},
};

/// Options shared by the analyzers (each reads the ones it uses).
#[derive(Debug, Clone, clap::Args)]
pub struct Options {
    /// pairs: largest separation, in diameters (capped at half the shortest box side).
    #[arg(long, default_value_t = 8.0)]
    pub r_max: f64,
    /// pairs: shell width, in diameters.
    #[arg(long, default_value_t = 0.02)]
    pub dr: f64,
    /// pairs: unordered pairs sampled for the pdf of z = v_n/sqrt(2T) (all pairs when fewer).
    #[arg(long, default_value_t = 200_000)]
    pub pair_samples: u64,
    /// clusters: contact tolerance in diameters, r <= R_i + R_j + tol (default: d0 of the run's
    /// cohesion, or 0 without cohesion).
    #[arg(long)]
    pub contact_tol: Option<f64>,
    /// cooling: a contact onset of a pair whose previous contact ended less than this many
    /// contact times before is a re-collision, not counted in `collisions_new`.
    #[arg(long, default_value_t = 50.0)]
    pub recontact_window: f64,
    /// temperature, gas_solid: frames in the steady-state (drag plateau) window (a window whose
    /// drift and curvature are each within twice their standard error marks the flow steady;
    /// averages start there), >= 5.
    #[arg(long, default_value_t = 20)]
    pub steady_window: usize,
    /// anisotropy: also histogram the contact directions on the octahedron subdivided this
    /// many times (8·4^level bins, 0..=5).
    #[arg(long)]
    pub octahedron_level: Option<u32>,
    /// entropy: random cubic test volumes per size for the sub-volume count entropy (>= 100).
    #[arg(long, default_value_t = 2500)]
    pub test_volumes: usize,
    /// twopoint: half-width and spacing of the cos² test functions of the budgets, in diameters.
    #[arg(long, default_value_t = 0.25)]
    pub node_width: f64,
    /// twopoint: also split ⟨A'w'⟩ into source and sink (Heaviside, a second pair pass).
    #[arg(long)]
    pub source_sink: bool,
    /// twopoint: Cartesian cells per side of the separation torus (all pairs, O(N²); 0: off).
    #[arg(long, default_value_t = 0)]
    pub torus_cells: usize,
    /// twopoint: axis of the cylindrical (r_par, r_perp) bins (x, y or z; default: off).
    #[arg(long, value_parser = ["x", "y", "z"])]
    pub axis: Option<String>,
    /// twopoint: a channel the run does not measure, reported as its integral plus the budget
    /// residual (as ch8 infers the collisional term).
    #[arg(long, value_parser = crate::analyzers::twopoint::inputs::CHANNELS)]
    pub infer: Option<String>,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            r_max: 8.0,
            dr: 0.02,
            pair_samples: 200_000,
            contact_tol: None,
            recontact_window: 50.0,
            steady_window: 20,
            octahedron_level: None,
            test_volumes: 2500,
            node_width: 0.25,
            source_sink: false,
            torus_cells: 0,
            axis: None,
            infer: None,
        }
    }
}

/// One registry row.
pub struct Entry {
    /// Name on the command line and in `analysis/<name>`.
    pub name: &'static str,
    /// What it computes.
    pub summary: &'static str,
    /// Builds one.
    pub build: fn(&Options) -> Result<Box<dyn Analyzer>, AnalyzerError>,
}

/// Every analyzer.
pub const ANALYZERS: &[Entry] = &[
    Entry {
        name: "cooling",
        summary:
            "T(t), dT/dt, Q, collisions per particle, Ha(t) beside Haff, eq. 3.6 and eq. 3.7 (ch3)",
        build: |o| Ok(Box::new(Cooling::new(o.recontact_window)?)),
    },
    Entry {
        name: "clusters",
        summary:
            "contact graph: <Z>, cluster sizes, cluster length xi_i (ch4 eq. 4.4), percolation",
        build: |o| Ok(Box::new(Clusters::new(o.contact_tol)?)),
    },
    Entry {
        name: "pairs",
        summary: "g(r), <w_par^2|r>/2T, <w_perp^2|r>/4T, pdf of v_n/sqrt(2T) (ch3 §4, ch7 §C)",
        build: |o| Ok(Box::new(Pairs::new(o.r_max, o.dr, o.pair_samples)?)),
    },
    Entry {
        name: "stress",
        summary: "stress split by kind, P, tau, mu, I, sigma*, energy budget of shear (ch4 §2.1)",
        build: |_| Ok(Box::new(Stress::new())),
    },
    Entry {
        name: "temperature",
        summary: "peculiar T, T_ab, T/(gamma_dot D)^2, Ha_T, steady-state detection (ch4 §2.3)",
        build: |o| Ok(Box::new(Temperature::new(o.steady_window)?)),
    },
    Entry {
        name: "anisotropy",
        summary:
            "contact fabric, deviator, u21/u00 = -sqrt(15) F_xy, <Z>, angular histogram (ch4 §2.7)",
        build: |o| {
            Ok(Box::new(Anisotropy::new(
                o.contact_tol,
                o.octahedron_level,
            )?))
        },
    },
    Entry {
        name: "entropy",
        summary: "excess two-body entropy S2(r) from g(r), sub-volume count entropy vs Poisson and binomial (ch4 App. J)",
        build: |o| Ok(Box::new(Entropy::new(o.r_max, o.dr, o.test_volumes)?)),
    },
    Entry {
        name: "gas_solid",
        summary: "T(t) vs the mean-field ODE (ch8 eq. 8.2), T along/across the drive, mean slip, global drag F and its plateau (ch8-9 §4)",
        build: |o| Ok(Box::new(GasSolid::new(o.steady_window)?)),
    },
    Entry {
        name: "fluid",
        summary: "fluid and particle kinetic energy, viscous dissipation, interphase drag power, drive power, energy-budget residual (ch8-9 §0.2)",
        build: |_| Ok(Box::new(Fluid::new())),
    },
    Entry {
        name: "twopoint",
        summary:
            "pair density, w and A moments by force channel, weak-form budgets with residuals (ch7)",
        build: |o| {
            Ok(Box::new(TwoPoint::new(TwoPointOptions {
                r_max: o.r_max,
                dr: o.dr,
                node_width: o.node_width,
                source_sink: o.source_sink,
                torus_cells: o.torus_cells,
                axis: o.axis.as_deref().map(|a| match a {
                    "x" => 0,
                    "y" => 1,
                    _ => 2,
                }),
                infer: o.infer.as_deref().and_then(|c| {
                    crate::analyzers::twopoint::inputs::CHANNELS
                        .iter()
                        .position(|x| *x == c)
                }),
            })?))
        },
    },
];

/// Unknown analyzer name.
#[derive(Debug, thiserror::Error)]
#[error("unknown analyzer '{0}'; known: {1}")]
pub struct UnknownAnalyzer(pub String, pub String);

/// Builds the analyzers named in a comma-separated list.
pub fn build(names: &str, o: &Options) -> anyhow::Result<Vec<Box<dyn Analyzer>>> {
    let mut out = Vec::new();
    for name in names.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let e = ANALYZERS.iter().find(|e| e.name == name).ok_or_else(|| {
            UnknownAnalyzer(
                name.into(),
                ANALYZERS
                    .iter()
                    .map(|e| e.name)
                    .collect::<Vec<_>>()
                    .join(", "),
            )
        })?;
        out.push((e.build)(o)?);
    }
    anyhow::ensure!(!out.is_empty(), "no analyzer named");
    Ok(out)
}
