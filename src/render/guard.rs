//! The blank-view guard: a view that was asked to draw something solid and
//! came back as nothing but its clear colour is a renderer failure, not a
//! picture.
//!
//! A blank view with exit 0 is the worst bug a viewer can have (on wgpu's GL
//! backend the MSAA resolve once dropped every view but the last, see
//! `Renderer::encode`: those views were never written and read back as
//! transparent black). Every headless picture (`casimir screenshot`, its
//! frame sequences, `casimir fate --out`, `--ui`) passes its read-back
//! pixels through [`blank_views`] before it is written: each view that holds
//! a mesh or a fate map must show more than one colour inside its rectangle
//! (one step of 8-bit rounding apart counts as the same colour), so a view
//! left as the clear colour, or never written at all, fails. Polylines and
//! clouds alone do not count (a short trail can be a few pixels or none),
//! and a mesh always has edges against the background or shading across it,
//! so the guard does not fire on a legitimate picture.

use super::{View3d, ViewRect};

/// Whether `view` asks for something that must leave pixels: a mesh instance
/// or a fate-map surface.
#[must_use]
pub fn expects_pixels(view: &View3d) -> bool {
    !view.meshes.is_empty() || view.surface.is_some()
}

/// The indices of the views in `views` (rectangle, whether it expects pixels)
/// whose rectangle in `pixels` (tightly packed RGBA8 rows of `size`) holds a
/// single colour, although the view expects pixels. A read-back shorter than
/// `size` fails every view that expects pixels.
#[must_use]
pub fn blank_views(pixels: &[u8], size: (u32, u32), views: &[(ViewRect, bool)]) -> Vec<usize> {
    let (w, h) = (size.0 as usize, size.1 as usize);
    if pixels.len() < w * h * 4 {
        return (0..views.len()).filter(|&i| views[i].1).collect();
    }
    let at = |x: usize, y: usize| -> &[u8] { &pixels[(y * w + x) * 4..][..4] };
    views
        .iter()
        .enumerate()
        .filter(|(_, (rect, expects))| {
            if !*expects {
                return false;
            }
            let x0 = (rect.x.max(0.0) as usize).min(w);
            let y0 = (rect.y.max(0.0) as usize).min(h);
            let x1 = ((rect.x + rect.width).max(0.0) as usize).min(w);
            let y1 = ((rect.y + rect.height).max(0.0) as usize).min(h);
            if x1 <= x0 || y1 <= y0 {
                return false;
            }
            let first = at(x0, y0);
            (y0..y1).all(|y| {
                (x0..x1).all(|x| {
                    let p = at(x, y);
                    (0..4).all(|c| p[c].abs_diff(first[c]) <= 1)
                })
            })
        })
        .map(|(i, _)| i)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const CLEAR: [f32; 4] = [0.2, 0.4, 0.6, 1.0];

    fn image(size: (u32, u32)) -> Vec<u8> {
        let c = CLEAR.map(|c| (c * 255.0).round() as u8);
        (0..size.0 * size.1).flat_map(|_| c).collect()
    }

    fn halves(size: (u32, u32)) -> [ViewRect; 2] {
        let half = size.0 as f32 / 2.0;
        [
            ViewRect {
                x: 0.0,
                y: 0.0,
                width: half,
                height: size.1 as f32,
            },
            ViewRect {
                x: half,
                y: 0.0,
                width: half,
                height: size.1 as f32,
            },
        ]
    }

    #[test]
    fn a_view_of_nothing_but_background_is_blank_and_one_pixel_saves_it() {
        let size = (40, 20);
        let mut pixels = image(size);
        let [left, right] = halves(size);
        let views = [(left, true), (right, true)];
        assert_eq!(blank_views(&pixels, size, &views), vec![0, 1]);
        // One drawn pixel in the right half: only the left is blank.
        let i = (10 * 40 + 30) * 4;
        pixels[i] = 255;
        assert_eq!(blank_views(&pixels, size, &views), vec![0]);
        // A pixel on the last column of the left half saves it.
        let i = (19 * 40 + 19) * 4 + 2;
        pixels[i] = 0;
        assert!(blank_views(&pixels, size, &views).is_empty());
    }

    #[test]
    fn a_view_never_written_is_blank_too() {
        // Transparent black, as GL's unresolved views read back.
        let size = (16, 8);
        let mut pixels = vec![0u8; 16 * 8 * 4];
        let [left, right] = halves(size);
        let views = [(left, true), (right, true)];
        assert_eq!(blank_views(&pixels, size, &views), vec![0, 1]);
        pixels[(3 * 16 + 12) * 4 + 3] = 255;
        assert_eq!(blank_views(&pixels, size, &views), vec![0]);
    }

    #[test]
    fn views_that_expect_nothing_and_rounding_noise_do_not_count() {
        let size = (8, 8);
        let mut pixels = image(size);
        // Off by one step everywhere: still the background.
        for p in pixels.chunks_mut(4) {
            p[1] += 1;
        }
        let [left, right] = halves(size);
        assert_eq!(
            blank_views(&pixels, size, &[(left, false), (right, true)]),
            vec![1]
        );
        // A short read-back never passes.
        assert_eq!(blank_views(&pixels[..8], size, &[(left, true)]), vec![0]);
    }
}
