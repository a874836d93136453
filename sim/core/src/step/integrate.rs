//! Velocity-Verlet kicks and drift (ch2 §6: the LAMMPS integrator all thesis data refer to).

use super::forces::{ascending_union, Forces};
use crate::domain::PeriodicBox;
use crate::par::{light_parts, pieces, Cut, Team};
use crate::state::{inverse_inertia, Particles, Vec3};

/// What a kick multiplies a force by (besides the time): 1/m for v, 1/I for ω.
trait Inverse: Cut + Copy + Send {
    /// The factor of particle `k` (of the piece).
    fn at(&self, k: usize) -> f64;
    /// The factors of the piece in particle order.
    fn each(self) -> impl Iterator<Item = f64>;
}

/// 1/m, kept per particle.
impl Inverse for &[f64] {
    #[inline(always)]
    fn at(&self, k: usize) -> f64 {
        self[k]
    }
    fn each(self) -> impl Iterator<Item = f64> {
        self.iter().copied()
    }
}

/// 1/I of solid spheres, from their masses and radii.
#[derive(Clone, Copy)]
struct Inertia<'a> {
    mass: &'a [f64],
    radius: &'a [f64],
}

impl Cut for Inertia<'_> {
    fn cut(self, at: usize) -> (Self, Self) {
        let ((m0, m1), (r0, r1)) = (self.mass.cut(at), self.radius.cut(at));
        (
            Self {
                mass: m0,
                radius: r0,
            },
            Self {
                mass: m1,
                radius: r1,
            },
        )
    }
}

impl Inverse for Inertia<'_> {
    #[inline(always)]
    fn at(&self, k: usize) -> f64 {
        inverse_inertia(self.mass[k], self.radius[k])
    }
    fn each(self) -> impl Iterator<Item = f64> {
        // A division per particle was 2 % of a dense frictional step; spheres alike in mass
        // and radius (a monodisperse scene, a species' run in cell order) share one.
        let mut last = (f64::NAN, f64::NAN, f64::NAN);
        self.mass.iter().zip(self.radius).map(move |(&m, &r)| {
            if m != last.0 || r != last.1 {
                last = (m, r, inverse_inertia(m, r));
            }
            last.2
        })
    }
}

/// v += F/m Δt/2 and, when the laws exert torques, ω += τ/I Δt/2 (without torques ω is
/// constant, so skipping it is exact).
pub(super) fn half_kick(team: &Team, p: &mut Particles, f: &Forces, dt: f64, torques: bool) {
    let h = 0.5 * dt;
    kick(team, &mut p.vel, &f.force, &p.inv_mass[..], h, f.acting());
    if torques {
        kick_omega(team, p, f, h);
    }
}

/// v += a/m h with `a` a force (or ω += τ/I h), piece by piece across the team, or only on
/// the `acting` particles when the forces are zero elsewhere (v + 0 is v).
fn kick(
    team: &Team,
    v: &mut [Vec3],
    f: &[Vec3],
    inv_m: impl Inverse,
    h: f64,
    acting: Option<&[u32]>,
) {
    if let Some(list) = acting {
        for &k in list {
            let k = k as usize;
            v[k] += f[k] * (inv_m.at(k) * h);
        }
        return;
    }
    let n = v.len();
    let parts = light_parts(team, n);
    team.scatter(
        pieces((v, f, inv_m), n, parts),
        |(vs, fs, ims)| {
            for ((v, f), im) in vs.iter_mut().zip(fs).zip(ims.each()) {
                *v += f * (im * h);
            }
        },
        |()| {},
    );
}

/// v += (F − F_old)/m h (or for ω), piece by piece across the team, or only on the
/// particles either force set acts on when both are zero elsewhere.
fn correct(
    team: &Team,
    v: &mut [Vec3],
    (f, f0): (&[Vec3], &[Vec3]),
    inv_m: impl Inverse,
    h: f64,
    acting: Option<impl Iterator<Item = usize>>,
) {
    if let Some(list) = acting {
        for k in list {
            v[k] += (f[k] - f0[k]) * (inv_m.at(k) * h);
        }
        return;
    }
    let n = v.len();
    let parts = light_parts(team, n);
    team.scatter(
        pieces((v, f, f0, inv_m), n, parts),
        |(vs, fs, f0s, ims)| {
            for (((v, f), f0), im) in vs.iter_mut().zip(fs).zip(f0s).zip(ims.each()) {
                *v += (f - f0) * (im * h);
            }
        },
        |()| {},
    );
}

/// ω += τ/I h.
pub(super) fn kick_omega(team: &Team, p: &mut Particles, f: &Forces, h: f64) {
    let inv_i = Inertia {
        mass: &p.mass,
        radius: &p.radius,
    };
    kick(team, &mut p.omega, &f.torque, inv_i, h, f.acting());
}

/// The particles that the force sets `a` and `b` act on, ascending and each once, or `None`
/// when either may act on any particle.
fn union<'a>(a: &'a Forces, b: &'a Forces) -> Option<impl Iterator<Item = usize> + 'a> {
    let (a, b) = (a.acting()?, b.acting()?);
    Some(ascending_union(a.iter().copied(), b.iter().copied()).map(|k| k as usize))
}

/// The first half-kick of v fused with the drift: v += F/m Δt/2, then x += v Δt wrapped into
/// the box, in one pass over the particles (ω is kicked apart, by [`kick_omega`]). In a sheared
/// box a particle crossing the sliding boundary also has its v_x shifted by the streaming jump.
///
/// An owed kick of the previous step's end comes first in the same pass, the same operation as
/// the one it stands for: [`Owed::Kick`] that of [`half_kick`] (v + F/m Δt/2, then + F/m Δt/2
/// again for this step), [`Owed::Correction`] that of [`correct_kick`] (v + (F − F_old)/m Δt/2).
///
/// Returns the kinetic energy those jumps added [J] when `count` asks for it (summed in index
/// order, so sequential; 0 otherwise), the largest |v| Δt of the pass [m] (|v'| Δt, peculiar,
/// in a sheared box), the bound on this step's displacement that spares the neighbour list its
/// scan (a maximum, so the same for any thread count), and whether every velocity it wrote is
/// finite (the guard's non-finite check, read off the pass that touches them anyway; x + v Δt
/// stays finite while v does).
pub(super) fn kick_drift(
    team: &Team,
    p: &mut Particles,
    f: &Forces,
    domain: &PeriodicBox,
    dt: f64,
    count: bool,
    owed: Owed,
) -> Drift {
    // Forces that are zero outside a short list: the kicks visit the list, then one pass
    // drifts every particle without reading a force (the same state: v + 0 is v).
    let pass = if !count && kick_acting(team, p, f, dt, owed).is_some() {
        None
    } else {
        Some(owed)
    };
    // Counted jumps come with energy counters, which owe nothing.
    let (fastest, gained, finite) = match (domain.is_sheared(), count) {
        (true, true) => {
            debug_assert!(matches!(owed, Owed::Nothing), "counted steps owe nothing");
            kick_drift_chunks::<true, true, NONE>(team, p, f, &[], domain, dt)
        }
        (true, false) => uncounted::<true>(team, p, f, domain, dt, pass),
        (false, _) => uncounted::<false>(team, p, f, domain, dt, pass),
    };
    Drift {
        gained,
        max_step: fastest.sqrt() * dt,
        finite,
    }
}

/// The uncounted pass for one kind of box, by what it owes (`None`: the kicks are done, it
/// only drifts).
fn uncounted<const SHEARED: bool>(
    team: &Team,
    p: &mut Particles,
    f: &Forces,
    domain: &PeriodicBox,
    dt: f64,
    pass: Option<Owed>,
) -> (f64, f64, bool) {
    match pass {
        None => kick_drift_chunks::<SHEARED, false, DRIFT>(team, p, f, &[], domain, dt),
        Some(Owed::Nothing) => {
            kick_drift_chunks::<SHEARED, false, NONE>(team, p, f, &[], domain, dt)
        }
        Some(Owed::Kick) => kick_drift_chunks::<SHEARED, false, KICK>(team, p, f, &[], domain, dt),
        Some(Owed::Correction(f0)) => {
            kick_drift_chunks::<SHEARED, false, CORRECTION>(team, p, f, &f0.force, domain, dt)
        }
    }
}

/// What the previous step left owed to this step's kick and drift.
#[derive(Debug, Clone, Copy)]
pub(super) enum Owed<'a> {
    /// Nothing: the previous step ended with full-step velocities.
    Nothing,
    /// The second half-kick v += F/m Δt/2.
    Kick,
    /// The predicted dashpot's correction v += (F − F_old)/m Δt/2 with these old forces.
    Correction(&'a Forces),
}

const NONE: u8 = 0;
const KICK: u8 = 1;
const CORRECTION: u8 = 2;
/// The kicks are done already: the pass only drifts.
const DRIFT: u8 = 3;

/// The kicks of [`kick_drift`] on the acting particles only, in the order the fused pass does
/// them (the owed kick or correction, then this step's kick), when the forces involved are
/// zero elsewhere; `None` (nothing done) otherwise.
fn kick_acting(team: &Team, p: &mut Particles, f: &Forces, dt: f64, owed: Owed) -> Option<()> {
    let h = 0.5 * dt;
    let list = f.acting()?;
    match owed {
        Owed::Nothing => {}
        Owed::Kick => kick(team, &mut p.vel, &f.force, &p.inv_mass[..], h, Some(list)),
        // Returns before anything is kicked when the old forces are not listed.
        Owed::Correction(f0) => {
            let pair = (&f.force[..], &f0.force[..]);
            correct(
                team,
                &mut p.vel,
                pair,
                &p.inv_mass[..],
                h,
                Some(union(f, f0)?),
            );
        }
    }
    kick(team, &mut p.vel, &f.force, &p.inv_mass[..], h, Some(list));
    Some(())
}

/// The fused kick and drift, one loop per kind of box (`SHEARED`: the sliding boundary shifts
/// v_x of a crossing particle) and per use of the jumps (`COUNT`: their kinetic energy is
/// summed, in index order on the calling thread) and per owed kick (`OWED`: [`NONE`], [`KICK`],
/// or [`CORRECTION`] with the old forces `f0`, empty otherwise). Returns the largest |v|² of the
/// pass (|v'|², peculiar, in a sheared box), the energy the jumps added (0 unless counted) and
/// whether every velocity is finite.
fn kick_drift_chunks<const SHEARED: bool, const COUNT: bool, const OWED: u8>(
    team: &Team,
    p: &mut Particles,
    f: &Forces,
    f0: &[Vec3],
    domain: &PeriodicBox,
    dt: f64,
) -> (f64, f64, bool) {
    // Plain slices keep the inner loop plain (no iterator adapters between the loads and the
    // stores); the maximum is the same for any cut, and a counted pass is one piece.
    let n = p.len();
    let parts = if COUNT { 1 } else { light_parts(team, n) };
    let h = 0.5 * dt;
    // Without an owed correction the old forces are never read; the forces stand in for them
    // so that the pieces line up.
    let f0 = if OWED == CORRECTION { f0 } else { &f.force[..] };
    let data = (
        &mut p.pos[..],
        &mut p.vel[..],
        &f.force[..],
        &p.inv_mass[..],
        &p.mass[..],
        f0,
    );
    let (rate, mid) = (domain.shear_rate(), 0.5 * domain.lengths().y);
    let (mut fastest, mut gained, mut finite) = (0.0f64, 0.0, true);
    team.scatter(
        pieces(data, n, parts),
        |(xs, vs, fs, ims, ms, f0s)| {
            let (mut fastest, mut gained, mut squares) = (0.0f64, 0.0, 0.0f64);
            let n = xs.len().min(vs.len()).min(fs.len()).min(ims.len());
            for k in 0..n.min(ms.len()).min(f0s.len()) {
                let mut v = vs[k];
                if OWED == KICK {
                    v += fs[k] * (ims[k] * h);
                } else if OWED == CORRECTION {
                    v += (fs[k] - f0s[k]) * (ims[k] * h);
                }
                if OWED != DRIFT {
                    v += fs[k] * (ims[k] * h);
                }
                let s = v.norm_squared();
                // A NaN or infinity in v makes the sum non-finite (so does a speed past
                // 1e154 m/s, blown up as surely); one add, no branch.
                squares += s;
                // The list's skin test in a sheared box is on peculiar displacements: the
                // bound it is told is max |v'| Δt, v' = v − γ̇ (y − L_y/2) x̂ (ch4 §2.3).
                let s = if SHEARED {
                    let vx = v.x - rate * (xs[k].y - mid);
                    vx * vx + v.y * v.y + v.z * v.z
                } else {
                    s
                };
                if s > fastest {
                    fastest = s;
                }
                let mut x = xs[k] + v * dt;
                if SHEARED {
                    let vx = v.x;
                    let jump = domain.wrap_moving(&mut x, &mut v);
                    if COUNT && jump != 0.0 {
                        gained += ms[k] * jump * (vx + 0.5 * jump);
                    }
                    // A drift-only pass writes v back only where the boundary changed it.
                    if OWED != DRIFT || jump != 0.0 {
                        vs[k] = v;
                    }
                } else {
                    domain.wrap(&mut x);
                    if OWED != DRIFT {
                        vs[k] = v;
                    }
                }
                xs[k] = x;
            }
            (fastest, gained, squares.is_finite())
        },
        |(a, b, ok)| {
            fastest = fastest.max(a);
            gained += b;
            finite &= ok;
        },
    );
    (fastest, gained, finite)
}

/// What the fused kick and drift report.
#[derive(Debug, Clone, Copy)]
pub(super) struct Drift {
    /// Kinetic energy added by the streaming jumps [J] (0 unless counted).
    pub gained: f64,
    /// Largest displacement of the drift, max |v| Δt [m]; in a sheared box the largest
    /// peculiar one, max |v'| Δt.
    pub max_step: f64,
    /// Every velocity the pass wrote is finite (and so every position it drifted).
    pub finite: bool,
}

/// Replaces a predicted kick by the true one: v += (F_new − F_old)/m Δt/2 (and for ω).
pub(super) fn correct_kick(
    team: &Team,
    p: &mut Particles,
    new: &Forces,
    old: &Forces,
    dt: f64,
    torques: bool,
) {
    correct_v(team, p, new, old, dt);
    if torques {
        correct_omega(team, p, new, old, dt);
    }
}

/// The translational part of [`correct_kick`].
pub(super) fn correct_v(team: &Team, p: &mut Particles, new: &Forces, old: &Forces, dt: f64) {
    let pair = (&new.force[..], &old.force[..]);
    correct(
        team,
        &mut p.vel,
        pair,
        &p.inv_mass[..],
        0.5 * dt,
        union(new, old),
    );
}

/// The rotational part of [`correct_kick`]: ω += (τ_new − τ_old)/I Δt/2.
pub(super) fn correct_omega(team: &Team, p: &mut Particles, new: &Forces, old: &Forces, dt: f64) {
    let pair = (&new.torque[..], &old.torque[..]);
    correct(
        team,
        &mut p.omega,
        pair,
        Inertia {
            mass: &p.mass,
            radius: &p.radius,
        },
        0.5 * dt,
        union(new, old),
    );
}
