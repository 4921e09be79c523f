//! Theorem 3.4's certified neighbourhoods on the fate map: the core's
//! [`casimir_core::neighbourhood`] computed for the map's level, put in the
//! fate texture's blue channel for the surface shader to outline, and said
//! in words beside the basins the map measured.
//!
//! The blue and alpha channels hold, per cell, a 16-bit value (blue the
//! high byte), `½ + ½·clamp((e − C)/s, −1, 1)` of full scale, with `e` the
//! neighbourhood's bound on `C` less its margin (the edge of the component
//! as the grid resolves it) and `s` 1.5 times the largest step of `C`
//! across that edge, so that no cell beside it saturates. A cell of the
//! component codes above ½; a cell with `C ≥ e` below it; a cell below `e`
//! outside the component (beyond the pass, or in another neighbourhood)
//! cannot be coded honestly and is 0. The shader reads texels exactly
//! (`textureLoad`) and rebuilds the 16 bits before interpolating, so the
//! bilinear value crosses ½ where `C = e` and nowhere else: `fs_surface`
//! draws its line there.

use casimir_core::RigidBody;
use casimir_core::fate_grid::FateGrid;
use casimir_core::neighbourhood::{
    LevelGrid, Neighbourhood, rigid_body_grid, rigid_body_neighbourhoods,
};

use crate::render::FateTexture;

/// The grid the numbers (bound, share of the level) are computed on.
pub const NUMBERS_GRID: (usize, usize) = casimir_core::unified::fates::CERTIFIED_GRID;

/// The neighbourhoods of the level `h`, on [`NUMBERS_GRID`], with the grid.
#[must_use]
pub fn neighbourhoods(body: &RigidBody, h: f64) -> (LevelGrid, Vec<Neighbourhood>) {
    let (rows, cols) = NUMBERS_GRID;
    (
        rigid_body_grid(body, h, rows, cols),
        rigid_body_neighbourhoods(body, h, rows, cols),
    )
}

/// Writes the neighbourhoods of the level `h`, computed at the texture's
/// own resolution, into its blue channel (module docs). Returns how many.
pub fn outline(texture: &mut FateTexture, body: &RigidBody, h: f64) -> usize {
    let (rows, cols) = (texture.rows as usize, texture.cols as usize);
    let grid = rigid_body_grid(body, h, rows, cols);
    let hoods = rigid_body_neighbourhoods(body, h, rows, cols);
    let mut channel = vec![0u16; texture.texels.len()];
    for n in &hoods {
        // The scale: 1.5 times the largest step of C across the boundary,
        // so that no cell beside it saturates.
        let mut s = f64::MIN_POSITIVE;
        for (k, inside) in n.cells.iter().enumerate() {
            if *inside {
                for m in grid.neighbours(k) {
                    if !n.cells[m] {
                        s = s.max(1.5 * (grid.values[m] - grid.values[k]).abs());
                    }
                }
            }
        }
        // The component keeps to C < b − margin (core's Neighbourhood::margin):
        // its edge is drawn there, so no cell outside it codes above ½.
        let edge = n.casimir_bound - n.margin;
        let code = |k: usize| 32767.5 + 32767.5 * ((edge - grid.values[k]) / s).clamp(-1.0, 1.0);
        // Every cell at or above the edge is coded as it is (0 once
        // saturated); a cell below it outside the component (beyond the
        // pass, or another one) cannot be, and takes 0.
        for (k, inside) in n.cells.iter().enumerate() {
            let v = if *inside {
                code(k).round().max(32769.0) as u16
            } else if grid.values[k] >= edge {
                code(k).round().min(32766.0) as u16
            } else {
                0
            };
            channel[k] = channel[k].max(v);
        }
    }
    for (t, c) in texture.texels.iter_mut().zip(channel) {
        [t[2], t[3]] = c.to_be_bytes();
    }
    hoods.len()
}

/// The share of the level's area that `map` sends to `fate`, the cells
/// weighted by their areas on `grid` (the same level at any resolution:
/// each map cell takes the area of the grid cells whose centres fall in it).
#[must_use]
pub fn basin_share(map: &FateGrid, grid: &LevelGrid, fate: casimir_core::fate::Fate) -> f64 {
    let mut hit = 0.0;
    let mut total = 0.0;
    for (k, a) in grid.areas.iter().enumerate() {
        let (i, j) = (k / grid.cols, k % grid.cols);
        let (mi, mj) = (i * map.rows / grid.rows, j * map.cols / grid.cols);
        total += a;
        if map.cells[mi * map.cols + mj].fate == fate {
            hit += a;
        }
    }
    hit / total.max(f64::MIN_POSITIVE)
}

/// One line for a neighbourhood: its bound in `L` and in `C`, the critical
/// point on its boundary, its share of the level, and (when known) the
/// share of its basin.
#[must_use]
pub fn describe(n: &Neighbourhood, basin: Option<f64>) -> String {
    let through = match n.through.as_deref() {
        None => ", a grid estimate".to_owned(),
        Some(t) if t.starts_with("the view cube") => format!(", where {t} cut it off"),
        Some(t) => format!(", the value at {t}"),
    };
    let basin = basin.map_or(String::new(), |b| format!("; its basin {:.1} %", 100.0 * b));
    format!(
        "{}: certified L < {:.6} (C < {:.6}{through}): {:.1} % of the level{basin}",
        n.label,
        n.lyapunov_bound,
        n.casimir_bound,
        100.0 * n.fraction
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_channel_marks_case_i_caps_and_nothing_else() {
        let body = casimir_core::Setting::paper().body().unwrap();
        let h = 0.5;
        let mut t = FateTexture {
            rows: 64,
            cols: 128,
            texels: vec![[0, 255, 7, 255]; 64 * 128],
        };
        assert_eq!(outline(&mut t, &body, h), 2);
        let value = |t: &[u8; 4]| u16::from_be_bytes([t[2], t[3]]);
        let inside = t.texels.iter().filter(|t| value(t) > 32768).count();
        let edge = t
            .texels
            .iter()
            .filter(|t| (16384..32768).contains(&value(t)))
            .count();
        assert!(
            inside > 100 && edge > 50,
            "{inside} inside, {edge} on the edge"
        );
        // The pole rows lie on the minor axis of the paper's body (x₃): inside.
        assert!(value(&t.texels[0]) > 32768 && value(&t.texels[64 * 128 - 1]) > 32768);
        // The equator (the major/middle belt) is outside.
        assert_eq!(value(&t.texels[32 * 128]), 0);
    }
}
