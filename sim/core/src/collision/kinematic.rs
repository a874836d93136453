//! Kinematic effective restitution of a hard core with a well (ch2 §5.6, eq. 2.7, App. E;
//! ch4 eq. 4.3; Dahneke 1975): ε_eff = sqrt(ε_c² − (1 − ε_c²) Ha0) for Ha0 < ε_c²/(1 − ε_c²),
//! else 0 (captured). v_crit = −sqrt(2|V(0)| (1 − ε_c²)/(m_r ε_c²)).

/// ε_eff of a collision with contact restitution `eps_c` and well strength `ha0`.
pub fn eps_eff(eps_c: f64, ha0: f64) -> f64 {
    let s = eps_c * eps_c - (1.0 - eps_c * eps_c) * ha0;
    if s > 0.0 {
        s.sqrt()
    } else {
        0.0
    }
}

/// Critical well strength for capture, Ha0,crit = ε_c²/(1 − ε_c²).
pub fn ha0_crit(eps_c: f64) -> f64 {
    eps_c * eps_c / (1.0 - eps_c * eps_c)
}

/// Critical (capture) normal velocity [m/s] for well depth |V(0)| and reduced mass m_r (negative).
pub fn v_crit(well_depth: f64, m_eff: f64, eps_c: f64) -> f64 {
    -(2.0 * well_depth * (1.0 - eps_c * eps_c) / (m_eff * eps_c * eps_c)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ch2 T8: Ha0,crit and the silica v_crit example.
    #[test]
    fn t8_kinematic_numbers() {
        assert!((ha0_crit(0.9) - 4.263).abs() < 1e-3);
        assert!((ha0_crit(0.6) - 0.5625).abs() < 1e-4);
        assert_eq!(eps_eff(0.9, 5.0), 0.0);
        assert!((eps_eff(0.9, 0.0) - 0.9).abs() < 1e-15);
        // 10 µm silica: A = 6.5e-20 J, d0 = 0.4 nm, ρ = 2200 kg/m³.
        let r = 5e-6;
        let m = 2200.0 * 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
        let depth = 6.5e-20 * (r / 2.0) / (6.0 * 0.4e-9);
        assert!((v_crit(depth, m / 2.0, 0.9).abs() - 7.4e-3).abs() < 0.1e-3);
        assert!((v_crit(depth, m / 2.0, 0.6).abs() - 20e-3).abs() < 0.5e-3);
    }
}
