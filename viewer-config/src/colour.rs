//! Colouring particles by a field: a perceptually uniform map (viridis, sampled at 9 stops and
//! interpolated) for continuous fields and a repeating qualitative palette for ids.

use clap::ValueEnum;

/// The field particles are coloured by.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ColourBy {
    /// Speed |v'| of the peculiar velocity (streaming profile removed in sheared runs).
    Speed,
    /// Cluster id (connected components of touching pairs), largest cluster first.
    Cluster,
    /// Species index.
    Species,
    /// Coordination number (touching neighbours).
    Coordination,
}

impl ColourBy {
    /// Name as on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Speed => "speed",
            Self::Cluster => "cluster",
            Self::Species => "species",
            Self::Coordination => "coordination",
        }
    }
}

const VIRIDIS: [[f32; 3]; 9] = [
    [0.267, 0.005, 0.329],
    [0.283, 0.141, 0.458],
    [0.254, 0.265, 0.530],
    [0.207, 0.372, 0.553],
    [0.164, 0.471, 0.558],
    [0.128, 0.567, 0.551],
    [0.135, 0.659, 0.518],
    [0.478, 0.821, 0.319],
    [0.993, 0.906, 0.144],
];

/// Viridis at `t` in [0, 1] (clamped).
pub fn viridis(t: f64) -> [u8; 3] {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * (VIRIDIS.len() - 1) as f64;
    let i = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let f = (x - i as f64) as f32;
    let c = |k: usize| {
        let v = VIRIDIS[i][k] * (1.0 - f) + VIRIDIS[i + 1][k] * f;
        (v * 255.0).round() as u8
    };
    [c(0), c(1), c(2)]
}

const PALETTE: [[u8; 3]; 10] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [127, 127, 127],
    [188, 189, 34],
    [23, 190, 207],
];

/// A qualitative colour for id `k` (repeats every 10).
pub fn qualitative(k: usize) -> [u8; 3] {
    PALETTE[k % PALETTE.len()]
}

/// Colours for `values` on [lo, hi] and the range used (lo = 0, hi = the largest finite value
/// when not given), so the legend states what the colours mean.
pub fn continuous(values: &[f64], range: Option<(f64, f64)>) -> (Vec<[u8; 3]>, (f64, f64)) {
    let (lo, hi) = range.unwrap_or_else(|| {
        let hi = values
            .iter()
            .copied()
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max);
        (0.0, hi)
    });
    let span = if hi > lo { hi - lo } else { 1.0 };
    (
        values.iter().map(|v| viridis((v - lo) / span)).collect(),
        (lo, hi),
    )
}

/// A 256 × 12 RGB colour bar of the continuous map (for the legend).
pub fn colour_bar() -> (Vec<u8>, [u32; 2]) {
    let (w, h) = (256u32, 12u32);
    let mut px = Vec::with_capacity((w * h * 3) as usize);
    for _ in 0..h {
        for i in 0..w {
            px.extend_from_slice(&viridis(f64::from(i) / f64::from(w - 1)));
        }
    }
    (px, [w, h])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn viridis_ends_and_clamps() {
        assert_eq!(viridis(0.0), [68, 1, 84]);
        assert_eq!(viridis(1.0), [253, 231, 37]);
        assert_eq!(viridis(-3.0), viridis(0.0));
        assert_eq!(viridis(f64::NAN), viridis(0.0));
        assert_eq!(viridis(7.0), viridis(1.0));
    }

    #[test]
    fn continuous_range_defaults_to_zero_and_max() {
        let (c, r) = continuous(&[0.0, 1.0, 2.0], None);
        assert_eq!(r, (0.0, 2.0));
        assert_eq!(c[0], viridis(0.0));
        assert_eq!(c[2], viridis(1.0));
        assert_eq!(c[1], viridis(0.5));
    }
}
