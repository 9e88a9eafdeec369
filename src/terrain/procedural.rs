//! Seeded procedural terrain: fractal value noise (sum of octaves of smoothly interpolated
//! random lattices), for tests and scale benchmarks.

use super::Terrain;
use ndarray::Array2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A `size x size` grid with `cell` metres per cell and `relief` metres between the lowest and
/// highest point. Deterministic in `seed`.
pub fn fractal_terrain(size: usize, cell: f64, relief: f64, seed: u64) -> Terrain {
    let field = fractal_noise(size, size, 6, seed);
    let (lo, hi) = field
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let span = (hi - lo).max(1e-12);
    Terrain {
        elevation: field.mapv(|v| 200.0 + relief * (v - lo) / span),
        cell_x: cell,
        cell_y: cell,
        source: format!("procedural fractal terrain {size}x{size}, cell {cell} m, seed {seed}"),
        georeference: None,
        missing: None,
    }
}

/// Fractal value noise in roughly `[-1, 1]`: `octaves` lattices, each twice as fine and half
/// as strong as the previous, the first of 4 x 4 cells over the grid.
pub fn fractal_noise(rows: usize, cols: usize, octaves: u32, seed: u64) -> Array2<f64> {
    fractal_noise_from(rows, cols, 4, octaves, seed)
}

/// As [`fractal_noise`], the first lattice of `lattice x lattice` cells (finer patches for a
/// larger `lattice`).
pub fn fractal_noise_from(
    rows: usize,
    cols: usize,
    lattice: usize,
    octaves: u32,
    seed: u64,
) -> Array2<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Array2::<f64>::zeros((rows, cols));
    let mut amplitude = 1.0;
    let mut lattice = lattice.max(1);
    for _ in 0..octaves {
        let (lr, lc) = (lattice + 2, lattice + 2);
        let values: Vec<f64> = (0..lr * lc)
            .map(|_| rng.random::<f64>() * 2.0 - 1.0)
            .collect();
        let smooth = |t: f64| t * t * (3.0 - 2.0 * t);
        for r in 0..rows {
            let fy = r as f64 / rows.max(1) as f64 * lattice as f64;
            let (y0, ty) = (fy.floor() as usize, smooth(fy - fy.floor()));
            for c in 0..cols {
                let fx = c as f64 / cols.max(1) as f64 * lattice as f64;
                let (x0, tx) = (fx.floor() as usize, smooth(fx - fx.floor()));
                let v = |y: usize, x: usize| values[y * lc + x];
                let top = v(y0, x0) * (1.0 - tx) + v(y0, x0 + 1) * tx;
                let bottom = v(y0 + 1, x0) * (1.0 - tx) + v(y0 + 1, x0 + 1) * tx;
                out[[r, c]] += amplitude * (top * (1.0 - ty) + bottom * ty);
            }
        }
        amplitude *= 0.5;
        lattice *= 2;
    }
    out
}
