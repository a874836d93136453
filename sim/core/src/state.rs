//! Particle state as a structure of arrays in f64 (ARCHITECTURE "Physics").
//!
//! Particles live at dense indices `0..len()`; the `id` column is the stable name that
//! output is keyed by. Spheres are solid: moment of inertia I = m D²/10 = (2/5) m R².

use nalgebra::Vector3;

/// A 3-vector of f64, the one vector type of the engine.
pub type Vec3 = Vector3<f64>;

/// Structure-of-arrays particle state.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Particles {
    /// Stable particle id (output key).
    pub id: Vec<u64>,
    /// Species index into the scene's species table.
    pub species: Vec<u32>,
    /// Centre position x [m], kept inside the primary box.
    pub pos: Vec<Vec3>,
    /// Translational velocity v [m/s].
    pub vel: Vec<Vec3>,
    /// Angular velocity ω [rad/s].
    pub omega: Vec<Vec3>,
    /// Radius R [m].
    pub radius: Vec<f64>,
    /// Mass m [kg].
    pub mass: Vec<f64>,
    /// 1/m [1/kg], cached for the kicks.
    pub inv_mass: Vec<f64>,
}

/// 1/I of a solid sphere of mass `m` and radius `r`, I = (2/5) m R² [1/(kg m²)]. Computed
/// where it is used rather than kept: the kicks of ω are a few per cent of a frictional step,
/// the column 8 of the 300 bytes a particle may take.
#[inline(always)]
pub fn inverse_inertia(m: f64, r: f64) -> f64 {
    1.0 / sphere_inertia(m, r)
}

/// Moment of inertia of a solid sphere of mass `m` and radius `r`, I = (2/5) m R² [kg m²].
#[inline(always)]
pub fn sphere_inertia(m: f64, r: f64) -> f64 {
    0.4 * m * r * r
}

/// Granular temperature of equal-mass particles, Σ|v − ū|²/(3N) [m²/s²] (ch3 §4 item 1): what a
/// consumer of frames computes when it has velocities but no masses.
pub fn equal_mass_temperature(vel: &[Vec3]) -> f64 {
    let n = vel.len().max(1) as f64;
    let u = vel.iter().fold(Vec3::zeros(), |a, v| a + v) / n;
    vel.iter().map(|v| (v - u).norm_squared()).sum::<f64>() / (3.0 * n)
}

/// Granular temperature T = Σ m |v − ū|² / (3 Σ m) [m²/s²] of velocities `vel` with masses
/// `mass` (mass-weighted, about the mass-weighted mean ū).
pub fn mass_weighted_temperature(vel: &[Vec3], mass: &[f64]) -> f64 {
    let mtot: f64 = mass.iter().sum();
    if mtot == 0.0 {
        return 0.0;
    }
    let u = vel
        .iter()
        .zip(mass)
        .fold(Vec3::zeros(), |acc, (v, m)| acc + v * *m)
        / mtot;
    let s: f64 = vel
        .iter()
        .zip(mass)
        .map(|(v, m)| m * (v - u).norm_squared())
        .sum();
    s / (3.0 * mtot)
}

impl Particles {
    /// Heap memory held by the particle arrays [bytes].
    pub fn heap_bytes(&self) -> usize {
        use std::mem::size_of;
        self.id.capacity() * size_of::<u64>()
            + self.species.capacity() * size_of::<u32>()
            + (self.pos.capacity() + self.vel.capacity() + self.omega.capacity())
                * size_of::<Vec3>()
            + (self.radius.capacity() + self.mass.capacity() + self.inv_mass.capacity())
                * size_of::<f64>()
    }

    /// An empty set with room for `n` particles.
    pub fn with_capacity(n: usize) -> Self {
        Self {
            id: Vec::with_capacity(n),
            species: Vec::with_capacity(n),
            pos: Vec::with_capacity(n),
            vel: Vec::with_capacity(n),
            omega: Vec::with_capacity(n),
            radius: Vec::with_capacity(n),
            mass: Vec::with_capacity(n),
            inv_mass: Vec::with_capacity(n),
        }
    }

    /// Appends one solid sphere at rest.
    pub fn push(&mut self, id: u64, species: u32, pos: Vec3, radius: f64, mass: f64) {
        self.id.push(id);
        self.species.push(species);
        self.pos.push(pos);
        self.vel.push(Vec3::zeros());
        self.omega.push(Vec3::zeros());
        self.radius.push(radius);
        self.mass.push(mass);
        self.inv_mass.push(1.0 / mass);
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.id.len()
    }

    /// True when there are no particles.
    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }

    /// Largest radius, 0 for an empty set.
    pub fn max_radius(&self) -> f64 {
        self.radius.iter().copied().fold(0.0, f64::max)
    }

    /// Total linear momentum Σ m v [kg m/s].
    pub fn momentum(&self) -> Vec3 {
        self.vel
            .iter()
            .zip(&self.mass)
            .fold(Vec3::zeros(), |acc, (v, m)| acc + v * *m)
    }

    /// Translational kinetic energy Σ m v²/2 [J].
    pub fn kinetic_translational(&self) -> f64 {
        self.vel
            .iter()
            .zip(&self.mass)
            .map(|(v, m)| 0.5 * m * v.norm_squared())
            .sum()
    }

    /// Rotational kinetic energy Σ I ω²/2 [J].
    pub fn kinetic_rotational(&self) -> f64 {
        self.omega
            .iter()
            .zip(self.mass.iter().zip(&self.radius))
            .map(|(w, (&m, &r))| 0.5 * w.norm_squared() / inverse_inertia(m, r))
            .sum()
    }

    /// Granular temperature T = Σ m |v − ū|² / (3 Σ m) [m²/s²] (mass-weighted, peculiar).
    pub fn temperature(&self) -> f64 {
        mass_weighted_temperature(&self.vel, &self.mass)
    }

    /// Reorders every column by `perm` (new index k holds old particle `perm.order()[k]`), in
    /// place; `perm` is of `len()` places.
    pub fn permute(&mut self, perm: &crate::permutation::Permutation) {
        perm.apply(&mut self.id);
        perm.apply(&mut self.species);
        perm.apply(&mut self.pos);
        perm.apply(&mut self.vel);
        perm.apply(&mut self.omega);
        perm.apply(&mut self.radius);
        perm.apply(&mut self.mass);
        perm.apply(&mut self.inv_mass);
    }
}

/// Makes room in `v` for `need` entries in all: when it has less, it is grown to `need` and an
/// eighth more, so that a need creeping up by a few entries from one rebuild to the next
/// grows it once in a while rather than every time (buffers kept from step to step).
pub fn make_room<T>(v: &mut Vec<T>, need: usize) {
    if v.capacity() < need {
        v.reserve_exact(need + need / 8 - v.len());
    }
}

/// Entries a buffer may hold unused beyond a quarter of its need before [`fit_room`] gives
/// them back: a few kilobytes, so that a short list wandering in length never shrinks and
/// regrows.
const SPARE_ENTRIES: usize = 1024;

/// [`make_room`], and memory given back: a buffer holding more than a quarter beyond `need`
/// (and [`SPARE_ENTRIES`]) is shrunk to `need` and an eighth. A packing started on a lattice
/// lists a third more pairs than once it has melted, and kept that room for the whole run; a
/// settled run's need wanders by a few per cent, within the quarter, so it never shrinks (and
/// never allocates).
pub fn fit_room<T>(v: &mut Vec<T>, need: usize) {
    if v.capacity() > need + need / 4 + SPARE_ENTRIES {
        v.shrink_to(need + need / 8);
    }
    make_room(v, need);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn room_grows_by_an_eighth_and_is_given_back_past_a_quarter() {
        let mut v: Vec<u32> = Vec::new();
        fit_room(&mut v, 80_000);
        assert!((90_000..91_000).contains(&v.capacity()), "{}", v.capacity());
        // A need a few per cent lower keeps the room; one a third lower gives it back.
        fit_room(&mut v, 76_000);
        assert!(v.capacity() >= 90_000, "{}", v.capacity());
        fit_room(&mut v, 60_000);
        assert!((60_000..68_000).contains(&v.capacity()), "{}", v.capacity());
        // A short list keeps its few kilobytes.
        let mut w: Vec<u32> = Vec::with_capacity(1100);
        fit_room(&mut w, 100);
        assert!(w.capacity() >= 1100);
    }

    #[test]
    fn inertia_is_solid_sphere() {
        let mut p = Particles::default();
        p.push(7, 0, Vec3::zeros(), 0.5, 2.0);
        // I = m D²/10 = 2 * 1 / 10
        assert!((1.0 / inverse_inertia(p.mass[0], p.radius[0]) - 0.2).abs() < 1e-15);
    }

    #[test]
    fn temperature_is_peculiar() {
        let mut p = Particles::default();
        p.push(0, 0, Vec3::zeros(), 0.5, 1.0);
        p.push(1, 0, Vec3::zeros(), 0.5, 1.0);
        p.vel[0] = Vec3::new(3.0, 0.0, 0.0);
        p.vel[1] = Vec3::new(1.0, 0.0, 0.0);
        // mean 2, deviations ±1: T = 2 / (3*2)
        assert!((p.temperature() - 1.0 / 3.0).abs() < 1e-15);
    }
}
