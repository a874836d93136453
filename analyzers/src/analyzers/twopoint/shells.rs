//! Sharp spherical shells (ch7 §7.2–7.3): per shell the unordered pair count h_k and pair sums
//! S_k[Q], from which n_k = 2h_k/ΔV_k (ΔV_k = 4π/3 (r_{k+1}³ − r_k³), never 4πr²Δr), g_k =
//! n_k V/(N(N−1)) and the conditional means ⟨Q⟩_k = S_k[Q]/h_k. The geometric integrands are
//! summed per pair with the pair's own 1/r (§7.5). The Heaviside source/sink split of
//! ⟨A'w'⟩ (eqs. 7.25–7.26, §7.9) needs the shell means first: a second pass over the pairs
//! with A' = A^r − ⟨A^r|r⟩ (the third-particle part: direct channels excluded) and w' = w −
//! ⟨w|r⟩ (radial mean only, ⟨w_⊥⟩ = 0 by isotropy).

use super::inputs::{PairState, CHANNELS, NC};

/// Scalar moments per shell, in output order.
pub const SCALARS: [&str; 11] = [
    "w_r",
    "w_r2",
    "w_perp2",
    "w_r3",
    "w_r_wperp2",
    "w2",
    "v_x",
    "v_y",
    "v_z",
    "wperp2_over_r",
    "w_r_wperp2_over_r",
];
const NS: usize = SCALARS.len();
/// Per channel: ⟨A_r⟩, ⟨A_r w_r⟩, ⟨A_⊥·w_⊥⟩.
pub const PER_CHANNEL: [&str; 3] = ["A_r", "A_r_w_r", "A_perp_w_perp"];
/// Sums per shell.
pub const NSUM: usize = NS + 3 * NC + 1;

/// Sums of one shell.
pub type ShellSums = [f64; NSUM];

/// The shells.
#[derive(Debug, Clone, PartialEq)]
pub struct Shells {
    /// Edges [m].
    pub edges: Vec<f64>,
}

impl Shells {
    /// Uniform shells of width `dr` up to `r_max`.
    pub fn new(dr: f64, r_max: f64) -> Self {
        let nb = (r_max / dr).floor().max(1.0) as usize;
        Self {
            edges: (0..=nb).map(|k| k as f64 * dr).collect(),
        }
    }

    /// Shell count.
    pub fn len(&self) -> usize {
        self.edges.len() - 1
    }

    /// Whether there are no shells.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Shell of separation r (None outside).
    pub fn of(&self, r: f64) -> Option<usize> {
        let dr = self.edges[1];
        let k = (r / dr) as usize;
        (k < self.len()).then_some(k)
    }

    /// ΔV_k.
    pub fn volume(&self, k: usize) -> f64 {
        4.0 / 3.0 * std::f64::consts::PI * (self.edges[k + 1].powi(3) - self.edges[k].powi(3))
    }
}

/// Adds a pair to its shell's sums (the last entry counts pairs).
pub fn add_pair(s: &mut ShellSums, p: &PairState) {
    let w_r = p.w_r();
    let w2 = p.w.norm_squared();
    let wp2 = (w2 - w_r * w_r).max(0.0);
    let vals = [
        w_r,
        w_r * w_r,
        wp2,
        w_r * w_r * w_r,
        w_r * wp2,
        w2,
        p.v.x,
        p.v.y,
        p.v.z,
        if p.r > 0.0 { wp2 / p.r } else { 0.0 },
        if p.r > 0.0 { w_r * wp2 / p.r } else { 0.0 },
    ];
    for (a, v) in s.iter_mut().zip(vals) {
        *a += v;
    }
    for (c, a) in p.a.iter().enumerate() {
        let a_r = a.dot(&p.e);
        let base = NS + 3 * c;
        s[base] += a_r;
        s[base + 1] += a_r * w_r;
        s[base + 2] += a.dot(&p.w) - a_r * w_r;
    }
    s[NSUM - 1] += 1.0;
}

/// The pair count of a shell.
pub fn count(s: &ShellSums) -> f64 {
    s[NSUM - 1]
}

/// Column names of the per-shell means, in the order of [`means`].
pub fn mean_names() -> Vec<String> {
    let mut v: Vec<String> = SCALARS.iter().map(|s| s.to_string()).collect();
    for c in CHANNELS {
        for q in PER_CHANNEL {
            v.push(format!("{q}_{c}"));
        }
    }
    v
}

/// Conditional means ⟨Q⟩ = S/h of a shell (NaN when empty).
pub fn means(s: &ShellSums) -> Vec<f64> {
    let h = count(s);
    s[..NSUM - 1]
        .iter()
        .map(|v| if h > 0.0 { v / h } else { f64::NAN })
        .collect()
}

/// Third-particle (indirect) relative acceleration of a pair: all channels but the direct ones.
pub fn indirect(p: &PairState) -> grains_core::Vec3 {
    p.a.iter()
        .zip(CHANNELS)
        .filter(|(_, c)| !c.ends_with("_direct"))
        .map(|(a, _)| a)
        .sum()
}

/// Mean indirect A_r of a shell from its sums.
pub fn mean_indirect_a_r(s: &ShellSums) -> f64 {
    let h = count(s);
    if h == 0.0 {
        return 0.0;
    }
    CHANNELS
        .iter()
        .enumerate()
        .filter(|(_, c)| !c.ends_with("_direct"))
        .map(|(c, _)| s[NS + 3 * c])
        .sum::<f64>()
        / h
}

/// Source/sink sums of one shell: Σ(A'_r w'_r)⁺, Σ(A'_r w'_r)⁻, Σ(A'_⊥·w_⊥)⁺, Σ(A'_⊥·w_⊥)⁻.
pub type SourceSink = [f64; 4];

/// Adds a pair to its shell's source/sink sums given the shell means ⟨w_r⟩ and ⟨A^r_r⟩.
pub fn add_source_sink(s: &mut SourceSink, p: &PairState, mean_w_r: f64, mean_a_r: f64) {
    let a = indirect(p);
    let a_r = a.dot(&p.e);
    let w_r = p.w_r();
    let par = (a_r - mean_a_r) * (w_r - mean_w_r);
    // Transverse: A'_⊥ = A_⊥ and w'_⊥ = w_⊥ (their means vanish by isotropy).
    let perp = a.dot(&p.w) - a_r * w_r;
    if par > 0.0 {
        s[0] += par;
    } else {
        s[1] += par;
    }
    if perp > 0.0 {
        s[2] += perp;
    } else {
        s[3] += perp;
    }
}

/// The sharp-bin (finite-volume) form of the isotropic budgets (ch7 §7.5), laid out like the
/// weak-form node sums so the same time integration applies: per shell and moment Q,
/// [P_k[Q], −div_k(P[Q w_r]), P_k[geometric], P_k[A^c·∂Q/∂w] per channel] with
/// P_k[X] = 2 S_k[X]/ΔV_k and div_k = 4π(r_{k+1}² F_{k+1} − r_k² F_k)/ΔV_k, face values the mean
/// of the neighbouring shells (the last face takes the last shell's value). Telescoping, the
/// divergence conserves pairs discretely; pairs hopping between shells make the per-realization
/// residual O(1/√h) rather than round-off, which is why the weak form is the primary estimator.
pub fn sharp_terms(sh: &Shells, sums: &[ShellSums]) -> super::weak::NodeSums {
    use super::weak::{NQ, NT};
    let nb = sh.len();
    let p = |k: usize, x: f64| 2.0 * x / sh.volume(k);
    // Per shell: Q, Q w_r and the geometric integrand of each moment (sums S_k[·]).
    let q = |s: &ShellSums| [count(s), s[0], s[1], s[2], s[5]];
    let qw = |s: &ShellSums| [s[0], s[1], s[3], s[4], s[3] + s[4]];
    let geom = |s: &ShellSums| [0.0, s[9], 2.0 * s[10], -2.0 * s[10], 0.0];
    let flux: Vec<[f64; NQ]> = (0..nb)
        .map(|k| {
            let f = qw(&sums[k]);
            std::array::from_fn(|m| p(k, f[m]))
        })
        .collect();
    let face = |e: usize, m: usize| -> f64 {
        if e == 0 {
            0.0
        } else if e == nb {
            flux[nb - 1][m]
        } else {
            0.5 * (flux[e - 1][m] + flux[e][m])
        }
    };
    (0..nb)
        .map(|k| {
            let s = &sums[k];
            let (qv, g) = (q(s), geom(s));
            let mut t = [[0.0; NT]; NQ];
            for m in 0..NQ {
                let (lo, hi) = (sh.edges[k], sh.edges[k + 1]);
                let div =
                    4.0 * std::f64::consts::PI * (hi * hi * face(k + 1, m) - lo * lo * face(k, m))
                        / sh.volume(k);
                t[m][0] = p(k, qv[m]);
                t[m][1] = -div;
                t[m][2] = p(k, g[m]);
                for c in 0..NC {
                    let base = NS + 3 * c;
                    let (a_r, a_rw, a_pw) = (s[base], s[base + 1], s[base + 2]);
                    let da = [0.0, a_r, 2.0 * a_rw, 2.0 * a_pw, 2.0 * (a_rw + a_pw)];
                    t[m][3 + c] = p(k, da[m]);
                }
            }
            t
        })
        .collect()
}
