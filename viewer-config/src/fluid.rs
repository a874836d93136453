//! The fluid slice shown in the viewer: speed |u| on the mid-plane z = L_z/2 of the grid, as an
//! RGB image on the particles' colour map, with the range it spans.

use crate::colour::continuous;
use grains_stream::schema::fluid::FluidFrame;

/// RGB24 pixels (x along the width, y up the height), resolution and the speed range [m/s].
pub fn mid_plane_speed(f: &FluidFrame) -> (Vec<u8>, [u32; 2], (f64, f64)) {
    let [nx, ny, nz] = f.n;
    let k = nz / 2;
    let mut speed = Vec::with_capacity(nx * ny);
    // Image rows run top-down; put y = L_y at the top.
    for j in (0..ny).rev() {
        for i in 0..nx {
            let c = i + nx * (j + ny * k);
            let s = (0..3).map(|a| f64::from(f.u[a][c]).powi(2)).sum::<f64>();
            speed.push(s.sqrt());
        }
    }
    let (rgb, range) = continuous(&speed, None);
    (rgb.concat(), [nx as u32, ny as u32], range)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mid_plane_speed_of_a_shear_profile() {
        let n = [4, 3, 2];
        let cells = 24;
        let mut u = [vec![0f32; cells], vec![0f32; cells], vec![0f32; cells]];
        for k in 0..2 {
            for j in 0..3 {
                for i in 0..4 {
                    u[0][i + 4 * (j + 3 * k)] = j as f32;
                }
            }
        }
        let f = FluidFrame {
            n,
            spacing: [1.0; 3],
            u,
        };
        let (px, res, range) = mid_plane_speed(&f);
        assert_eq!(res, [4, 3]);
        assert_eq!(range, (0.0, 2.0));
        assert_eq!(px.len(), 4 * 3 * 3);
        // Top row is j = 2 (fastest, yellow end), bottom row j = 0.
        assert_eq!(&px[0..3], &crate::colour::viridis(1.0));
        assert_eq!(&px[24..27], &crate::colour::viridis(0.0));
    }
}
