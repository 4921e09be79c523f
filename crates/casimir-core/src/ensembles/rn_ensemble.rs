//! Many starts of a system on ℝⁿ stepped together: fixed-step RK4 over
//! blocks of [`LANES`] particles, the field of each block on the block
//! machine ([`PoissonSystem::field_block`]), the loops with the widest
//! vectors the CPU has (`ensembles/wide.rs`). What the formula benchmark's (d)
//! measures, and the kernel for a cloud on ℝⁿ (the app has none yet).

use crate::base::expr::{LANES, Lanes};
use crate::ensembles::wide::wide_fn;
use crate::systems::poisson::{FieldScratch, PoissonSystem};

const ZERO: Lanes = [0.0; LANES];

/// The block's states and stages, kept between calls.
#[derive(Clone, Debug, Default)]
pub struct RnScratch {
    field: FieldScratch,
    /// `x`, `y`, `k1`…`k4`: six blocks of `n` rows.
    rows: Vec<Lanes>,
}

wide_fn!(
    /// `steps` RK4 steps of `dt` for the particles of `block` (row-major,
    /// `n = system.dim()` numbers a particle, at most [`LANES`] particles;
    /// a short block's spare lanes repeat its last particle and are
    /// dropped). A particle whose next state is not finite stays where it
    /// was for the rest of the call.
    ///
    /// # Panics
    /// If `block.len()` is not a multiple of `n`, or holds more than
    /// [`LANES`] particles.
    pub fn rk4_block_rn(
        system: &PoissonSystem,
        block: &mut [f64],
        dt: f64,
        steps: u32,
        scratch: &mut RnScratch,
    ) => rk4_body
);

#[inline(always)]
fn rk4_body(
    system: &PoissonSystem,
    block: &mut [f64],
    dt: f64,
    steps: u32,
    scratch: &mut RnScratch,
) {
    let n = system.dim();
    assert!(
        block.len().is_multiple_of(n),
        "{} numbers are not particles of {n}",
        block.len()
    );
    let m = block.len() / n;
    assert!(m <= LANES, "{m} particles in a block of {LANES}");
    if m == 0 {
        return;
    }
    scratch.rows.resize(6 * n, ZERO);
    let (x, rest) = scratch.rows.split_at_mut(n);
    let (y, rest) = rest.split_at_mut(n);
    let (k1, rest) = rest.split_at_mut(n);
    let (k2, rest) = rest.split_at_mut(n);
    let (k3, k4) = rest.split_at_mut(n);
    for (i, row) in x.iter_mut().enumerate() {
        *row = std::array::from_fn(|l| block[l.min(m - 1) * n + i]);
    }
    let field = &mut scratch.field;
    let mut moving: [bool; LANES] = std::array::from_fn(|l| l < m);
    let half = 0.5 * dt;
    let sixth = dt / 6.0;
    let stage = |y: &mut [Lanes], x: &[Lanes], k: &[Lanes], h: f64| {
        for ((yi, xi), ki) in y.iter_mut().zip(x).zip(k) {
            for l in 0..LANES {
                yi[l] = xi[l] + h * ki[l];
            }
        }
    };
    for _ in 0..steps {
        if !moving.contains(&true) {
            break;
        }
        system.field_block(x, field, k1);
        stage(y, x, k1, half);
        system.field_block(y, field, k2);
        stage(y, x, k2, half);
        system.field_block(y, field, k3);
        stage(y, x, k3, dt);
        system.field_block(y, field, k4);
        for i in 0..n {
            for l in 0..LANES {
                y[i][l] = x[i][l] + sixth * (k1[i][l] + 2.0 * (k2[i][l] + k3[i][l]) + k4[i][l]);
            }
        }
        let mut ok = moving;
        for row in y.iter() {
            for l in 0..LANES {
                ok[l] &= row[l].is_finite();
            }
        }
        for (xi, yi) in x.iter_mut().zip(y.iter()) {
            for l in 0..LANES {
                xi[l] = if ok[l] { yi[l] } else { xi[l] };
            }
        }
        moving = ok;
    }
    for l in 0..m {
        for i in 0..n {
            block[l * n + i] = x[i][l];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::systems::poisson::presets::PoissonPreset;

    #[test]
    fn the_heavy_top_s_block_follows_each_start_s_own_rk4() {
        let p = PoissonPreset::named("heavy-top").expect("preset");
        let system = p.spec().compile(1.0).expect("compiles");
        let n = system.dim();
        // 5 particles: a short block.
        let starts: Vec<Vec<f64>> = (0..5)
            .map(|j| p.x0.iter().map(|v| v + 0.02 * f64::from(j)).collect())
            .collect();
        let mut block: Vec<f64> = starts.iter().flatten().copied().collect();
        let (dt, steps) = (0.01, 200);
        rk4_block_rn(&system, &mut block, dt, steps, &mut RnScratch::default());
        for (j, start) in starts.iter().enumerate() {
            let mut x = start.clone();
            for _ in 0..steps {
                let k1 = system.field(&x);
                let at = |k: &[f64], h: f64| -> Vec<f64> {
                    x.iter().zip(k).map(|(a, b)| a + h * b).collect()
                };
                let k2 = system.field(&at(&k1, 0.5 * dt));
                let k3 = system.field(&at(&k2, 0.5 * dt));
                let k4 = system.field(&at(&k3, dt));
                x = (0..n)
                    .map(|i| x[i] + dt / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]))
                    .collect();
            }
            for i in 0..n {
                let got = block[j * n + i];
                assert!(
                    (got - x[i]).abs() <= 1e-12 * x[i].abs().max(1.0),
                    "start {j}, x{i}: {got} vs {}",
                    x[i]
                );
            }
            // It moved: H and |Γ|² kept, C lower.
            let end = &block[j * n..(j + 1) * n];
            assert!((system.energy(end) - system.energy(start)).abs() < 1e-6);
            assert!(system.casimir(end) < system.casimir(start));
        }
    }
}
