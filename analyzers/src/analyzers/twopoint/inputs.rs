//! What the two-point statistics need of one frame: positions, velocities, each particle's
//! acceleration by force channel, and per pair the direct part of the relative acceleration
//! (ch7 §7.1). Channels: the per-kind forces of the frame (contact, cohesion, friction, body,
//! hydro: a fluid's drag),
//! the first three split into the direct pair interaction A^(12) (from the contact list) and the
//! rest, which third particles cause:
//!
//!   A^(12) = F_{i←j}/m_i + F_{i←j}/m_j  (pair (i, j), orientation r = x_i − x_j, w = u_i − u_j)
//!   A^{k,indirect} = (a^k_i − a^k_j) − A^{k,(12)}.
//!
//! A uniform body force cancels in the relative acceleration. Masses come from the radii and the
//! run's reference pair, m_i = 2 m_r (2 R_i / l_ref)³ (one material density).

use grains_core::step::PairForce;
use grains_core::Vec3;
use grains_stream::schema::particles::Frame;

/// Acceleration channels, in output order.
pub const CHANNELS: [&str; 8] = [
    "contact_direct",
    "contact_indirect",
    "cohesion_direct",
    "cohesion_indirect",
    "friction_direct",
    "friction_indirect",
    "body",
    "hydro",
];

/// Channel count.
pub const NC: usize = CHANNELS.len();

/// One frame, prepared for pair loops.
pub struct PairInputs<'a> {
    /// Positions [m].
    pub pos: &'a [Vec3],
    /// Velocities [m/s].
    pub vel: &'a [Vec3],
    /// Per-particle acceleration by kind: contact, cohesion, friction, body, hydro [m/s²].
    pub acc: [Vec<Vec3>; 5],
    /// 1/m_i [1/kg].
    pub inv_m: Vec<f64>,
    /// Contact-list rows: pairs of particle i are `row[i]..row[i+1]` of `pairs` (sorted by j).
    row: Vec<usize>,
    pairs: &'a [PairForce],
}

/// Per-pair quantities (unordered pair i < j, r = x_i − x_j nearest image).
#[derive(Debug, Clone, Copy)]
pub struct PairState {
    /// Separation [m].
    pub r: f64,
    /// r̂.
    pub e: Vec3,
    /// w = u_i − u_j.
    pub w: Vec3,
    /// v = (u_i + u_j)/2.
    pub v: Vec3,
    /// Relative acceleration by channel.
    pub a: [Vec3; NC],
}

impl<'a> PairInputs<'a> {
    /// From a frame that carries per-kind forces and the contact list, with the velocities the
    /// statistics use (`vel`: the frame's, or peculiar ones in sheared runs); `m_r`, `l_ref` from
    /// the run. None when the frame carries no forces.
    pub fn new(f: &'a Frame, vel: &'a [Vec3], m_r: f64, l_ref: f64) -> Option<Self> {
        let k = f.forces.as_ref()?;
        let inv_m: Vec<f64> = f
            .radius
            .iter()
            .map(|r| 1.0 / (2.0 * m_r * (2.0 * r / l_ref).powi(3)))
            .collect();
        let scale =
            |v: &[Vec3]| -> Vec<Vec3> { v.iter().zip(&inv_m).map(|(f, im)| f * *im).collect() };
        let pairs = f.pairs.as_deref().unwrap_or_default();
        let n = f.pos.len();
        let mut row = vec![0usize; n + 1];
        for p in pairs {
            row[p.i as usize + 1] += 1;
        }
        for i in 0..n {
            row[i + 1] += row[i];
        }
        Some(Self {
            pos: &f.pos,
            vel,
            acc: [
                scale(&k.contact),
                scale(&k.cohesion),
                scale(&k.friction),
                scale(&k.body),
                scale(&k.hydro),
            ],
            inv_m,
            row,
            pairs,
        })
    }

    /// Whether the frame carried a contact list (else direct parts are 0 and the indirect
    /// channels hold the whole relative acceleration of their kind).
    pub fn has_pairs(&self) -> bool {
        !self.pairs.is_empty()
    }

    fn direct(&self, i: usize, j: usize) -> Option<&PairForce> {
        let row = &self.pairs[self.row[i]..self.row[i + 1]];
        row.binary_search_by_key(&(j as u32), |p| p.j)
            .ok()
            .map(|k| &row[k])
    }

    /// The pair state of (i, j) at separation `d` = x_i − x_j (nearest image).
    pub fn pair(&self, i: usize, j: usize, d: Vec3) -> PairState {
        let (lo, hi) = if i < j { (i, j) } else { (j, i) };
        let r = d.norm();
        let e = if r > 0.0 { d / r } else { Vec3::zeros() };
        let rel = |k: usize| self.acc[k][i] - self.acc[k][j];
        let mut a = [Vec3::zeros(); NC];
        let (mut dn, mut dc, mut dt) = (Vec3::zeros(), Vec3::zeros(), Vec3::zeros());
        if let Some(p) = self.direct(lo, hi) {
            // Forces on lo due to hi; on i the sign follows the orientation.
            let s = if i == lo { 1.0 } else { -1.0 } * (self.inv_m[i] + self.inv_m[j]);
            dn = p.normal * s;
            dc = p.cohesion * s;
            dt = p.tangential * s;
        }
        a[0] = dn;
        a[1] = rel(0) - dn;
        a[2] = dc;
        a[3] = rel(1) - dc;
        a[4] = dt;
        a[5] = rel(2) - dt;
        a[6] = rel(3);
        a[7] = rel(4);
        PairState {
            r,
            e,
            w: self.vel[i] - self.vel[j],
            v: 0.5 * (self.vel[i] + self.vel[j]),
            a,
        }
    }
}

impl PairState {
    /// w_r = w·r̂.
    pub fn w_r(&self) -> f64 {
        self.w.dot(&self.e)
    }

    /// Total relative acceleration.
    pub fn a_total(&self) -> Vec3 {
        self.a.iter().sum()
    }
}
