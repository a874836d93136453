//! Time-step policy from the active effects (ch2 §5.8):
//! Δt = min(t_c/50, Δt_a) with Δt_a = t̃_a,fit d0/(100 |v_f|max), t̃_a,fit = sqrt(2000/(40 + Ha0))
//! and Ha0 evaluated at the largest expected free speed |v_f|max (fast impacts cross the well in
//! the least time). The counts 50 and 100 are the scene's `steps_per_contact` and
//! `steps_per_well`. An explicit Δt larger than the policy value is accepted with a warning that
//! names both values; one that resolves a contact with fewer than 10 steps is refused.

use crate::collision::approach::time_fit;
use crate::effects::registry::LawSummary;
use crate::effects::{DtBound, Materials};

/// Resolution the policy asks for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Policy {
    /// Steps per contact time (default 50).
    pub steps_per_contact: f64,
    /// Steps per well-crossing time t̃_a,fit (default 100).
    pub steps_per_well: f64,
}

impl Default for Policy {
    fn default() -> Self {
        Self {
            steps_per_contact: 50.0,
            steps_per_well: 100.0,
        }
    }
}

/// The chosen step with its reasons.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeStep {
    /// Δt used [s].
    pub dt: f64,
    /// The policy value min(contact, well) [s].
    pub policy_dt: f64,
    /// Contact bound.
    pub contact: DtBound,
    /// Well-crossing bound (cohesion with a well only).
    pub well: Option<DtBound>,
    /// Which bound is limiting (`contact`, `well`, or `explicit`).
    pub limited_by: &'static str,
    /// Steps per contact time at the largest impact speed.
    pub steps_per_contact: f64,
    /// Steps per well crossing at the largest free speed.
    pub steps_per_well: Option<f64>,
    /// Warning for an explicit Δt above the policy value.
    pub warning: Option<String>,
}

/// An explicit step that cannot resolve a contact.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("dt = {dt:e} s resolves a contact (t_c = {t_c:e} s) with {steps:.1} steps; at least 10 are needed (allowed: dt <= {max:e} s; the policy value is {policy:e} s)")]
pub struct TimeStepError {
    /// The explicit Δt.
    pub dt: f64,
    /// Contact time at the largest impact speed.
    pub t_c: f64,
    /// t_c/Δt.
    pub steps: f64,
    /// Largest accepted Δt, t_c/10.
    pub max: f64,
    /// Policy Δt.
    pub policy: f64,
}

/// Chooses Δt for composed laws `s`, reference `m`, largest free speed `v_max`.
pub fn choose(
    s: &LawSummary,
    m: &Materials,
    v_max: f64,
    policy: Policy,
    explicit: Option<f64>,
) -> Result<TimeStep, TimeStepError> {
    let contact = DtBound {
        dt: s.t_c_max / policy.steps_per_contact,
        reason: format!("t_c/{}, ch2 §5.8", policy.steps_per_contact),
    };
    let well = (s.well_depth > 0.0 && v_max > 0.0).then(|| {
        let ha0_max = s.well_depth / (0.5 * m.m_eff * v_max * v_max);
        DtBound {
            dt: time_fit(ha0_max) * s.d0 / (policy.steps_per_well * v_max),
            reason: format!(
                "t_a,fit d0/({} |v_f|max), Ha0(v_max) = {ha0_max:.3e}, ch2 §5.8",
                policy.steps_per_well
            ),
        }
    });
    let policy_dt = well.as_ref().map_or(contact.dt, |w| w.dt.min(contact.dt));
    let mut limited_by = if well.as_ref().is_some_and(|w| w.dt < contact.dt) {
        "well"
    } else {
        "contact"
    };
    let mut warning = None;
    let dt = match explicit {
        None => policy_dt,
        Some(dt) => {
            let steps = s.t_c_max / dt;
            if dt.is_nan() || dt <= 0.0 || steps < 10.0 {
                return Err(TimeStepError {
                    dt,
                    t_c: s.t_c_max,
                    steps,
                    max: s.t_c_max / 10.0,
                    policy: policy_dt,
                });
            }
            if dt > policy_dt * (1.0 + 1e-12) {
                warning = Some(format!(
                    "explicit dt = {dt:e} s exceeds the policy value {policy_dt:e} s (limited by {limited_by}); \
                     accuracy is not what the policy guarantees"
                ));
            }
            limited_by = "explicit";
            dt
        }
    };
    let steps_per_well = well.as_ref().map(|w| policy.steps_per_well * w.dt / dt);
    Ok(TimeStep {
        dt,
        policy_dt,
        contact,
        well,
        limited_by,
        steps_per_contact: s.t_c_max / dt,
        steps_per_well,
        warning,
    })
}
