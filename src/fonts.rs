//! The fonts every front door draws with: three subsets embedded in the binary
//! (`assets/fonts/`, written by `scripts/subset_fonts.py`).
//!
//! egui's own default fonts are switched off: in full they were a sixth of the
//! page's download, and neither of them has ∇, ∥, ẋ, ᵢ or ℝ, which the panel
//! writes (they came out as boxes). Ubuntu Light is the proportional face, Hack
//! the monospace one, and a mathematical subset of DejaVu Sans the fallback of
//! both. [`ensure`] installs them once per egui context, before the first text
//! of the pass is laid out, so the desktop, the page, the headless renders and
//! the kittest harness share them.

use std::sync::Arc;

use egui::{FontData, FontDefinitions, FontFamily};

const UBUNTU: &[u8] = include_bytes!("../assets/fonts/Ubuntu-Light-subset.ttf");
const HACK: &[u8] = include_bytes!("../assets/fonts/Hack-Regular-subset.ttf");
const MATH: &[u8] = include_bytes!("../assets/fonts/DejaVuSans-math.ttf");

/// casimir's font definitions: the faces and each family's fallback chain.
pub fn definitions() -> FontDefinitions {
    let mut fonts = FontDefinitions::empty();
    for (name, bytes) in [
        ("Ubuntu-Light", UBUNTU),
        ("Hack", HACK),
        ("DejaVuSans-math", MATH),
    ] {
        fonts
            .font_data
            .insert(name.to_owned(), Arc::new(FontData::from_static(bytes)));
    }
    let chain = |names: &[&str]| names.iter().map(|n| (*n).to_owned()).collect();
    fonts.families.insert(
        FontFamily::Proportional,
        chain(&["Ubuntu-Light", "DejaVuSans-math"]),
    );
    fonts.families.insert(
        FontFamily::Monospace,
        chain(&["Hack", "Ubuntu-Light", "DejaVuSans-math"]),
    );
    fonts
}

/// Marks a context whose fonts are casimir's.
#[derive(Clone, Copy, Default)]
struct Installed;

/// Installs [`definitions`] into `ctx` unless done already. Called first thing
/// in the app's frame: egui applies fonts set before any text of a pass at once.
pub fn ensure(ctx: &egui::Context) {
    let id = egui::Id::unique("casimir-fonts");
    if ctx.data(|d| d.get_temp::<Installed>(id)).is_none() {
        ctx.set_fonts(definitions());
        ctx.data_mut(|d| d.insert_temp(id, Installed));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The characters in the string literals of the app's and the core's
    /// source (comments skipped) that are not ASCII.
    fn characters_written() -> std::collections::BTreeSet<char> {
        let mut files = Vec::new();
        let mut dirs = vec![
            std::path::PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/src")),
            std::path::PathBuf::from(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/crates/casimir-core/src"
            )),
        ];
        while let Some(dir) = dirs.pop() {
            for entry in std::fs::read_dir(&dir).expect("source folder").flatten() {
                let path = entry.path();
                if path.is_dir() {
                    dirs.push(path);
                } else if path.extension().is_some_and(|e| e == "rs") {
                    files.push(path);
                }
            }
        }
        let mut chars = std::collections::BTreeSet::new();
        for file in files {
            let text = std::fs::read_to_string(&file).expect("source file");
            for line in text.lines() {
                let code = line.split("//").next().unwrap_or("");
                // Only what sits between quotes.
                for (i, part) in code.split('"').enumerate() {
                    if i % 2 == 1 {
                        chars.extend(part.chars().filter(|c| !c.is_ascii()));
                    }
                }
            }
        }
        chars
    }

    /// A context with casimir's fonts, valid once a pass has run.
    fn context_with_fonts() -> egui::Context {
        let ctx = egui::Context::default();
        ensure(&ctx);
        ctx.run_ui(egui::RawInput::default(), |_| {})
            .textures_delta
            .clear();
        ctx
    }

    /// Hostile inputs of the tests, never shown as text of the app's own.
    const TEST_INPUTS: &[char] = &['中', '文', '🙂', 'é', '\u{202e}'];

    #[test]
    fn every_character_the_app_writes_has_a_glyph_in_both_families() {
        let ctx = context_with_fonts();
        let written = characters_written();
        assert!(
            written.contains(&'∇') && written.contains(&'ẋ'),
            "the scan finds the panel's text"
        );
        // egui's own widgets write these (elided text, angles, minus, the
        // style editor's reset); its key symbols (⏵…) name arrow keys, which
        // the app never shows.
        let egui_chars = ['⟲', '…', '°', '−'];
        let mut missing = Vec::new();
        ctx.fonts_mut(|fonts| {
            for c in written.iter().copied().chain(egui_chars) {
                if TEST_INPUTS.contains(&c) {
                    continue;
                }
                for family in [FontFamily::Proportional, FontFamily::Monospace] {
                    let id = egui::FontId::new(14.0, family.clone());
                    if !fonts.has_glyph(&id, c) {
                        missing.push(format!("{c} (U+{:04X}) in {family:?}", c as u32));
                    }
                }
            }
        });
        assert!(missing.is_empty(), "no glyph for: {missing:?}");
    }

    #[test]
    fn a_character_outside_the_subsets_is_reported_missing() {
        // The check above can fail: a CJK character is in none of the subsets.
        let ctx = context_with_fonts();
        let id = egui::FontId::proportional(14.0);
        ctx.fonts_mut(|fonts| {
            assert!(fonts.has_glyph(&id, 'x'));
            assert!(!fonts.has_glyph(&id, '中'));
        });
    }
}
