//! Binary head-on collisions: the exact and semi-analytic references of ch2 §5 and the DEM
//! driver that integrates the three stages (approach through the well, contact, exit).
//!
//! - [`lsd_exact`]: closed-form cohesive LSD contact (ch2 §5.2, App. C).
//! - [`kk`]: the (p, q) similarity ODE (ch2 §5.3–5.4), KK with and without cohesion.
//! - [`fit`]: the collapse fit for ε_c (ch2 eq. 2.10, Table 2.2).
//! - [`kinematic`]: ε_eff and v_crit of a hard core with a well (ch2 eq. 2.7, App. E).
//! - [`approach`]: approach time through the well (ch2 App. A, fit 2.6).
//! - [`driver`]: the DEM collision with the real engine.

pub mod approach;
pub mod driver;
pub mod fit;
pub mod kinematic;
pub mod kk;
pub mod lsd_exact;
mod roots;

/// Outcome of a contact from a reference solver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactOutcome {
    /// Contact restitution ε_c (0 when stuck).
    pub epsilon: f64,
    /// Contact time in the solver's scaled time (infinite when stuck).
    pub t_scaled: f64,
    /// True when the contact never ends (contact sticking).
    pub stuck: bool,
}
