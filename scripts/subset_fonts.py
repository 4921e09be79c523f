#!/usr/bin/env python3
"""Writes the fonts the app embeds (assets/fonts/*.ttf) as subsets of their
sources, so the page's module carries only the glyphs casimir can show.

    python3 -m venv /tmp/ft && /tmp/ft/bin/pip install fonttools
    /tmp/ft/bin/python scripts/subset_fonts.py

Sources: Ubuntu Light and Hack as egui ships them (the epaint_default_fonts
crate in cargo's registry), DejaVu Sans from Debian's fonts-dejavu-core. The
subsets keep the layout tables (egui shapes text with harfrust) and drop the
TrueType hinting programs, which were most of the bytes (Ubuntu Light 171 kB
gzipped in full, 29 kB as this subset); egui's auto-hinter hints them instead.
Not run by CI: the outputs are committed, and `src/fonts.rs` tests that every
character the app writes has a glyph.
"""
import glob
import os
import sys

from fontTools import subset

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "assets", "fonts")

# The proportional face: Latin (with the extension names need), Greek,
# punctuation, super- and subscripts, arrows, operators, shapes (what Ubuntu
# Light has of them).
TEXT = "U+0020-007E,U+00A0-017F,U+0370-03FF,U+2010-205E,U+2070-209F,U+2190-21FF,U+2200-22FF,U+25A0-25FF,U+FFFD"
# The monospace face: what formulas and the equations in the panel use.
MONO = "U+0020-007E,U+00A0-00FF,U+0370-03FF,U+2010-205E,U+2070-209F,U+2190-21FF,U+2200-22FF,U+25A0-25FF,U+FFFD"
# The fallback for mathematics neither text face has: combining marks, phonetic
# subscripts (ᵢ), dotted letters (ẋ), letterlike symbols (ℝ), arrows,
# operators (∇, ∥), technical symbols (⏵), shapes, brackets and long arrows.
MATH = "U+1D62-1D6A,U+1E02-1E0B,U+1E1E-1E1F,U+1E22-1E23,U+1E40-1E45,U+1E56-1E57,U+1E60-1E61,U+1E6A-1E6B,U+1E86-1E8F,U+2016,U+2032-2037,U+207A-207F,U+2100-214F,U+2190-21FF,U+2200-22FF,U+2300-23FF,U+25A0-25FF,U+27E6-27EF,U+27F0-27FF"


def egui_font(name):
    pattern = os.path.expanduser(f"~/.cargo/registry/src/*/epaint_default_fonts-0.37.*/fonts/{name}")
    found = sorted(glob.glob(pattern))
    if not found:
        sys.exit(f"{name} not found ({pattern}): run `cargo fetch` with egui 0.37 first")
    return found[-1]


def write(source, unicodes, out):
    options = subset.Options()
    options.layout_features = ["*"]
    options.name_IDs = ["*"]
    options.notdef_outline = True
    options.glyph_names = False
    options.hinting = False
    font = subset.load_font(source, options)
    sub = subset.Subsetter(options)
    sub.populate(unicodes=subset.parse_unicodes(unicodes))
    sub.subset(font)
    path = os.path.join(OUT, out)
    subset.save_font(font, path, options)
    print(f"{out}: {len(font.getBestCmap())} characters, {os.path.getsize(path)} bytes")


os.makedirs(OUT, exist_ok=True)
write(egui_font("Ubuntu-Light.ttf"), TEXT, "Ubuntu-Light-subset.ttf")
write(egui_font("Hack-Regular.ttf"), MONO, "Hack-Regular-subset.ttf")
write("/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf", MATH, "DejaVuSans-math.ttf")
