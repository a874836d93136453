//! Helpers shared by the integration tests.

use grains_core::step::World;

/// The two worlds hold the same state bit for bit: clock, positions, velocities and spins.
pub fn assert_same_state(a: &World, b: &World, what: &str) {
    assert_eq!(a.step, b.step, "{what}");
    assert_eq!(a.time, b.time, "{what}");
    assert_eq!(a.particles.pos, b.particles.pos, "{what}: positions");
    assert_eq!(a.particles.vel, b.particles.vel, "{what}: velocities");
    assert_eq!(a.particles.omega, b.particles.omega, "{what}: spins");
}
