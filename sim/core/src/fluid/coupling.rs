//! Two-way coupling between the point particles and the grid (ch8-9 §3): the fluid velocity and
//! solid fraction are interpolated to a particle with trilinear (cloud-in-cell) weights, and the
//! reaction of its drag is spread back with the same weights, so the momentum the fluid receives
//! is exactly what the particles lose. Grid nodes sit at x = (i, j, k) h, periodic.

use crate::Vec3;

/// The 8 nodes around `x` and their trilinear weights (they sum to 1).
pub fn stencil(x: &Vec3, n: usize, h: f64) -> [(usize, f64); 8] {
    let mut base = [0usize; 3];
    let mut frac = [0.0f64; 3];
    let nf = n as f64;
    for a in 0..3 {
        // Positions are wrapped into the box, so one shift at most (rem_euclid is slow).
        let mut s = x[a] / h;
        if !(0.0..nf).contains(&s) {
            s = s.rem_euclid(nf);
        }
        let i = (s as usize).min(n - 1);
        base[a] = i;
        frac[a] = s - i as f64;
    }
    let mut out = [(0usize, 0.0f64); 8];
    for (c, o) in out.iter_mut().enumerate() {
        let (dx, dy, dz) = (c & 1, (c >> 1) & 1, (c >> 2) & 1);
        let idx = [(base[0] + dx) % n, (base[1] + dy) % n, (base[2] + dz) % n];
        let w = [
            (1.0 - frac[0], frac[0]),
            (1.0 - frac[1], frac[1]),
            (1.0 - frac[2], frac[2]),
        ];
        let pick = |a: usize, d: usize| if d == 0 { w[a].0 } else { w[a].1 };
        *o = (
            idx[0] + n * (idx[1] + n * idx[2]),
            pick(0, dx) * pick(1, dy) * pick(2, dz),
        );
    }
    out
}

/// The grid field `u` (3 components, x-fastest) at `x`.
pub fn interpolate(u: &[Vec<f64>; 3], x: &Vec3, n: usize, h: f64) -> Vec3 {
    let mut v = Vec3::zeros();
    for (i, w) in stencil(x, n, h) {
        for a in 0..3 {
            v[a] += w * u[a][i];
        }
    }
    v
}

/// Adds the point force `f` [N] at `x` to the grid as a force density [N/m³].
pub fn spread(grid: &mut [Vec<f64>; 3], x: &Vec3, f: &Vec3, n: usize, h: f64) {
    let inv_v = 1.0 / (h * h * h);
    for (i, w) in stencil(x, n, h) {
        for a in 0..3 {
            grid[a][i] += w * inv_v * f[a];
        }
    }
}

/// Local solid fraction at every node: particle volumes spread with the same weights.
pub fn solid_fraction(pos: &[Vec3], vol: &[f64], n: usize, h: f64) -> Vec<f64> {
    let mut phi = vec![0.0; n * n * n];
    let inv_v = 1.0 / (h * h * h);
    for (x, v) in pos.iter().zip(vol) {
        add_volume(&mut phi, x, *v, inv_v, n, h);
    }
    phi
}

/// The volume of a sphere of radius `r`, 4/3 π r³.
pub fn sphere_volume(r: f64) -> f64 {
    4.0 / 3.0 * std::f64::consts::PI * r * r * r
}

/// [`solid_fraction`] of spheres of radii `radius` into `phi` (resized to the grid, so that a
/// fluid step reuses it).
pub fn solid_fraction_into(phi: &mut Vec<f64>, pos: &[Vec3], radius: &[f64], n: usize, h: f64) {
    phi.clear();
    phi.resize(n * n * n, 0.0);
    let inv_v = 1.0 / (h * h * h);
    for (x, r) in pos.iter().zip(radius) {
        add_volume(phi, x, sphere_volume(*r), inv_v, n, h);
    }
}

/// Spreads the volume `v` at `x` as a fraction of cells of volume 1/`inv_v`.
fn add_volume(phi: &mut [f64], x: &Vec3, v: f64, inv_v: f64, n: usize, h: f64) {
    for (i, w) in stencil(x, n, h) {
        phi[i] += w * v * inv_v;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_sum_to_one_interpolate_linear_fields_and_spread_conserves_force() {
        let (n, h) = (8, 0.5);
        for x in [
            Vec3::new(0.1, 3.9, 2.2),
            Vec3::new(3.99, 0.0, 1.25),
            Vec3::new(-0.3, 5.1, 7.7),
        ] {
            let s: f64 = stencil(&x, n, h).iter().map(|p| p.1).sum();
            assert!((s - 1.0).abs() < 1e-12);
            let mut g = [vec![0.0; 512], vec![0.0; 512], vec![0.0; 512]];
            let f = Vec3::new(1.5, -2.0, 0.25);
            spread(&mut g, &x, &f, n, h);
            for a in 0..3 {
                let total: f64 = g[a].iter().sum::<f64>() * h * h * h;
                assert!((total - f[a]).abs() < 1e-12);
            }
        }
        // A field linear in x inside one cell is reproduced exactly.
        let mut u = [vec![0.0; 512], vec![0.0; 512], vec![0.0; 512]];
        for (i, ux) in u[0].iter_mut().enumerate() {
            *ux = (i % 8) as f64 * h; // u_x = x on the nodes
        }
        let v = interpolate(&u, &Vec3::new(1.3, 2.0, 2.0), n, h);
        assert!((v.x - 1.3).abs() < 1e-12);
    }
}
