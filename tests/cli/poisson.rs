//! Systems on ℝⁿ on the command line: the presets run and keep their first
//! integrals, the typed so3 structure is the built-in rigid body, `check`
//! prints the verdicts beside the simulation, and every bad structure is
//! refused with exit 2, one line naming the flag and nothing on stdout.

use super::*;

#[test]
fn the_heavy_top_runs_keeps_h_and_gamma_and_names_its_columns() {
    let out = ok(&[
        "simulate",
        "--preset",
        "heavy-top",
        "--integrator",
        "dop853",
        "--rtol",
        "1e-12",
        "--atol",
        "1e-14",
        "--t-end",
        "100",
        "--every",
        "10",
    ]);
    let header = String::from_utf8_lossy(&out.stdout)
        .lines()
        .next()
        .unwrap()
        .to_owned();
    assert_eq!(header, "t,m1,m2,m3,g1,g2,g3,H,C,K1");
    let r = rows(&out);
    assert_eq!(r.len(), 11);
    for row in &r {
        assert!(
            (row[7] - r[0][7]).abs() <= 1e-9 * r[0][7].abs(),
            "H {row:?}"
        );
        assert!(
            (row[9] - r[0][9]).abs() <= 1e-9 * r[0][9].abs(),
            "K1 {row:?}"
        );
        let gamma2: f64 = row[4..7].iter().map(|g| g * g).sum();
        assert!((gamma2 - row[9]).abs() < 1e-12, "K1 is |Γ|²");
    }
    assert!(
        r[10][8] < r[0][8] - 0.5,
        "C = −Π·Γ falls: {} → {}",
        r[0][8],
        r[10][8]
    );
}

#[test]
fn the_typed_so3_structure_is_the_built_in_rigid_body() {
    let typed = ok(&[
        "simulate",
        "--algebra",
        "so3",
        "--hamiltonian",
        RIGID_H,
        "--casimir",
        RIGID_K,
        "--x0=-0.1,0.2,0.175",
        "--integrator",
        "dop853",
        "--rtol",
        "1e-12",
        "--atol",
        "1e-14",
        "--samples",
        "0,50,100",
    ]);
    let built_in = ok(&[
        "simulate",
        "--case",
        "I",
        "--integrator",
        "dop853",
        "--rtol",
        "1e-12",
        "--atol",
        "1e-14",
        "--samples",
        "0,50,100",
    ]);
    let header = String::from_utf8_lossy(&typed.stdout)
        .lines()
        .next()
        .unwrap()
        .to_owned();
    assert_eq!(header, "t,x,y,z,H,C");
    for (a, b) in rows(&typed).iter().zip(&rows(&built_in)) {
        for i in 1..4 {
            assert!((a[i] - b[i]).abs() <= 1e-10, "{a:?} vs {b:?}");
        }
    }
}

#[test]
fn a_matrix_typed_entry_by_entry_runs_as_its_algebra_does() {
    let common = [
        "--hamiltonian",
        "x^2/2 + y^2/3",
        "--casimir",
        "-(x^2+y^2+z^2)/2",
        "--x0=0.3,0.4,0.5",
        "--samples",
        "0,5",
    ];
    let mut a = vec![
        "simulate",
        "--vars",
        "x,y,z",
        "--poisson",
        "0,-z,y; z,0,-x; -y,x,0",
    ];
    a.extend(common);
    let mut b = vec!["simulate", "--algebra", "so3"];
    b.extend(common);
    assert_eq!(rows(&ok(&a)), rows(&ok(&b)));
}

#[test]
fn check_prints_the_verdicts_and_where_the_simulation_ends() {
    for (preset, stable) in [("heavy-top", 1), ("so4", 1), ("rotor", 1)] {
        let out = ok(&["check", "--preset", preset]);
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(text.contains("critical points of C"), "{text}");
        let about = casimir_core::poisson::presets::PoissonPreset::named(preset)
            .unwrap()
            .about;
        assert!(
            text.lines().nth(1).unwrap().contains(about),
            "{preset}: the one-line explanation: {text}"
        );
        assert_eq!(
            text.lines()
                .filter(|l| l.starts_with("  [") && l.contains("asymptotically stable"))
                .count(),
            if preset == "heavy-top" {
                2 * stable
            } else {
                stable
            },
            "{preset}: {text}"
        );
        let end = text
            .lines()
            .find(|l| l.starts_with("the simulation from x0"))
            .unwrap();
        assert!(end.contains("(asymptotically stable)"), "{preset}: {end}");
        assert!(!text.contains("FAIL"), "{text}");
    }
    // The rotor below its threshold (k < 1 − I3/l2 = 1/3): the middle axis is a saddle.
    let out = ok(&[
        "check",
        "--preset",
        "rotor",
        "--param",
        "k=0.2",
        "--x0=0.3,1,0.4",
    ]);
    let text = String::from_utf8_lossy(&out.stdout);
    let y_axis = text
        .lines()
        .find(|l| l.contains("(0.000000, 1.") || l.contains("(-0.000000, 1."))
        .unwrap();
    assert!(y_axis.contains("saddle"), "{text}");
}

/// Exit 2, nothing on stdout, one line naming `flag` and saying `words`.
fn refuse(args: &[&str], flag: &str, words: &str) {
    let out = casimir(args);
    assert!(out.stdout.is_empty(), "{args:?}: stdout not empty");
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_usage_error(args, flag);
    assert!(err.contains(words), "{args:?}: {err}");
}

const SO3: &str = "0,-z,y; z,0,-x; -y,x,0";

#[test]
fn bad_structures_are_refused_naming_the_flag() {
    let h = "x^2/2 + y^2/3 + z^2";
    let c0 = "(x^2+y^2+z^2)/2";
    let with = |rows: &'static str, c: &'static str, x0: &'static str| {
        vec![
            "simulate",
            "--vars",
            "x,y,z",
            "--poisson",
            rows,
            "--hamiltonian",
            h,
            "--casimir",
            c,
            x0,
        ]
    };
    // The good structure runs: each refusal is the broken piece's.
    ok(&with("0,-z,y; z,0,-x; -y,x,0", c0, "--x0=1,2,3"));
    refuse(
        &with("0,-z,y; z,0,-x; y,x,0", c0, "--x0=1,2,3"),
        "--poisson",
        "not antisymmetric",
    );
    refuse(
        &with("0,-1,0; 1,0,-y; 0,y,0", c0, "--x0=1,2,3"),
        "--poisson",
        "Jacobi identity",
    );
    refuse(
        &with("0,-z,y; z,0; -y,x,0", c0, "--x0=1,2,3"),
        "--poisson",
        "row 2 of Π has 2 entries",
    );
    refuse(
        &with("0,-z,y; z,0,-x; -y,x,0", "x^2", "--x0=1,2,3"),
        "--casimir",
        "not a Casimir",
    );
}

#[test]
fn bad_starts_sizes_and_commands_are_refused_naming_the_flag() {
    let h = "x^2/2 + y^2/3 + z^2";
    let c0 = "(x^2+y^2+z^2)/2";
    let with = |x0: &'static str| {
        vec![
            "simulate",
            "--vars",
            "x,y,z",
            "--poisson",
            SO3,
            "--hamiltonian",
            h,
            "--casimir",
            c0,
            x0,
        ]
    };
    refuse(&with("--x0=1,2"), "--x0", "2 numbers, but the system has 3");
    let mut keep = with("--x0=1,2,3");
    keep.extend(["--keep", "x+y"]);
    refuse(&keep, "--keep", "K1");
    refuse(
        &[
            "simulate",
            "--vars",
            "a",
            "--poisson",
            "0",
            "--hamiltonian",
            "a",
            "--casimir",
            "a",
            "--x0=1",
        ],
        "--vars",
        "casimir takes 2 to 9",
    );
    refuse(
        &[
            "simulate",
            "--vars",
            "a,b,c,d,e,f,g,h,i,j",
            "--poisson",
            "0",
            "--hamiltonian",
            "a",
            "--casimir",
            "a",
            "--x0=1",
        ],
        "--vars",
        "10 variables",
    );
    refuse(
        &[
            "simulate",
            "--algebra",
            "so5",
            "--hamiltonian",
            "x",
            "--casimir",
            "x",
        ],
        "--algebra",
        "so3, se3, so4",
    );
    refuse(
        &[
            "simulate",
            "--algebra",
            "so3",
            "--hamiltonian",
            h,
            "--casimir",
            c0,
            "--phi",
            "c^2",
            "--x0=1,2,3",
        ],
        "--phi",
        "R^n",
    );
}

#[test]
fn commands_that_take_no_system_on_rn_yet_say_so() {
    refuse(
        &["fate", "--preset", "so4", "--slice", "a1,b1"],
        "--slice",
        "--grid",
    );
    refuse(
        &[
            "fate", "--preset", "so4", "--grid", "4x4", "--slice", "a1,q",
        ],
        "--slice",
        "not a variable",
    );
    refuse(
        &[
            "fate", "--preset", "so4", "--grid", "4x4", "--slice", "a1,a1",
        ],
        "--slice",
        "two different",
    );
    refuse(&["simulate", "--keep", "x"], "--keep", "R^n");
    refuse(&["simulate", "--x0=1,2"], "--x0", "three");
}

/// `precision` measures a system on ℝⁿ against DOP853: every method runs,
/// RK4's error falls by about 2⁴ per halving of its step, and the JSON
/// names the variables instead of a case and inertias.
#[test]
fn precision_measures_the_heavy_top() {
    let out = ok(&["precision", "--preset", "heavy-top", "--t-end", "5"]);
    let text = String::from_utf8_lossy(&out.stdout);
    let rows: Vec<Vec<&str>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 48, "{text}");
    let rk4: Vec<f64> = rows
        .iter()
        .filter(|r| r[0] == "rk4")
        .map(|r| r[6].parse().expect("error"))
        .collect();
    // dt = 0.05 → 0.025 → 0.0125: RK4's error divides by about 16 each time.
    for w in rk4[3..6].windows(2) {
        let ratio = w[0] / w[1];
        assert!((10.0..22.0).contains(&ratio), "{rk4:?}");
    }
    let dg: Vec<f64> = rows
        .iter()
        .filter(|r| r[0] == "discrete-gradient")
        .map(|r| r[7].parse().expect("drift"))
        .collect();
    assert!(dg.iter().all(|d| *d < 1e-12), "dg keeps H: {dg:?}");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("against DOP853 at rtol 1e-14"), "{err}");
    let json = ok(&[
        "precision",
        "--preset",
        "heavy-top",
        "--t-end",
        "2",
        "--format",
        "json",
    ]);
    let doc: serde_json::Value = serde_json::from_slice(&json.stdout).expect("json");
    assert_eq!(doc["system"]["variables"][3], "g1", "{doc}");
    assert!(doc["case"].is_null() && doc["inertia"].is_null());
    assert_eq!(doc["x0"].as_array().map(Vec::len), Some(6));
}

/// `fate --out` on ℝⁿ draws each start in its fate's colour in the
/// structure's views: the heavy top's two Staude rotations split the
/// starts, so both colours are there, in proportion to the counts.
#[test]
#[ignore = "needs a GPU adapter (lavapipe); run by scripts/check.sh"]
fn fate_out_on_rn_draws_the_starts_in_their_fates_colours() {
    let path = std::env::temp_dir().join(format!("casimir-rn-fates-{}.png", std::process::id()));
    let out = casimir(&[
        "fate",
        "--preset",
        "heavy-top",
        "--n",
        "120",
        "--radius",
        "1.5",
        "--size",
        "480x270",
        "--out",
        path.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{err}");
    let csv = String::from_utf8_lossy(&out.stdout).into_owned();
    let count = |fate: &str| {
        csv.lines()
            .filter(|l| l.contains(&format!(",{fate},")))
            .count()
    };
    let (one, two) = (count("eq1"), count("eq2"));
    assert_eq!(
        one + two,
        120,
        "every start settles at one of the two: {err}"
    );
    let image = image::open(&path).unwrap().to_rgba8();
    let _ = std::fs::remove_file(&path);
    // eq1 blue (31, 120, 181), eq2 orange (255, 127, 13), shaded.
    let blue = image
        .pixels()
        .filter(|p| p[2] > 120 && p[0] < 90 && p[1] > 70 && p[1] < 160)
        .count();
    let orange = image
        .pixels()
        .filter(|p| p[0] > 180 && p[1] > 70 && p[1] < 170 && p[2] < 80)
        .count();
    eprintln!("eq1 {one} starts, {blue} pixels; eq2 {two} starts, {orange} pixels");
    assert!(
        blue > 4 * one && orange > 4 * two,
        "{blue} blue, {orange} orange"
    );
    let ratio = (blue as f64 / orange as f64) / (one as f64 / two as f64);
    assert!(
        (0.5..2.0).contains(&ratio),
        "pixels in proportion to starts: {ratio}"
    );
}

#[test]
fn fate_on_rn_names_each_start_by_check_s_numbering() {
    let out = ok(&[
        "fate",
        "--preset",
        "heavy-top",
        "--n",
        "40",
        "--radius",
        "1.5",
    ]);
    let text = String::from_utf8_lossy(&out.stdout);
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "i,m1,m2,m3,g1,g2,g3,fate,t_settle,e_m1,e_m2,e_m3,e_g1,e_g2,e_g3"
    );
    let check =
        String::from_utf8_lossy(&ok(&["check", "--preset", "heavy-top"]).stdout).into_owned();
    let mut seen = std::collections::BTreeSet::new();
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells.len(), 15, "{line}");
        let fate = cells[7];
        seen.insert(fate.to_owned());
        let k: usize = fate.trim_start_matches("eq").parse().unwrap();
        // The end columns are the point check lists as [k], asymptotically stable.
        let listed = check
            .lines()
            .find(|l| l.starts_with(&format!("  [{k}] ")))
            .unwrap();
        assert!(listed.contains("asymptotically stable"), "{listed}");
        let m1: f64 = cells[9].parse().unwrap();
        assert!(listed.contains(&format!("({m1:.6},")), "{listed} vs {m1}");
    }
    // Far enough out both Staude rotations have starts.
    assert_eq!(seen.len(), 2, "{seen:?}");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("40 starts") && err.contains("eq1") && err.contains("eq2"),
        "{err}"
    );
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe); run by scripts/check.sh"]
fn screenshot_on_rn_draws_each_structure_s_views() {
    let dir = std::env::temp_dir();
    let shot = |t: &str, name: &str| {
        let path = dir.join(format!("casimir-rn-{name}-{}.png", std::process::id()));
        let out = casimir(&[
            "screenshot",
            "--preset",
            "heavy-top",
            "--t",
            t,
            "--size",
            "480x270",
            "--out",
            path.to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&out.stderr).into_owned();
        assert!(out.status.success(), "{err}");
        assert!(
            err.contains("the top on its pivot | (m1, m2, m3) | (g1, g2, g3)"),
            "{err}"
        );
        let image = image::open(&path).unwrap().to_rgba8();
        let _ = std::fs::remove_file(&path);
        image
    };
    let (start, later) = (shot("0", "start"), shot("60", "later"));
    // The layout: the top on the left (62 %), Π above Γ on the right.
    let left = 298;
    // Γ's view (bottom right) holds the unit sphere's blue glass.
    let bluish = later
        .enumerate_pixels()
        .filter(|(x, y, p)| *x > left && *y > 135 && u16::from(p[2]) > u16::from(p[0]) + 20)
        .count();
    // The top's body (a shaded grey cone and crown, darker than the glass
    // and the background, wider than any line) stands in the left view.
    let grey = |image: &image::RgbaImage| {
        image
            .enumerate_pixels()
            .filter(|(x, _, p)| {
                let (hi, lo) = (p[0].max(p[1]).max(p[2]), p[0].min(p[1]).min(p[2]));
                *x < left && hi - lo < 40 && hi < 190 && lo > 50
            })
            .count()
    };
    eprintln!(
        "Γ sphere: {bluish} bluish pixels; the top: {} grey pixels",
        grey(&later)
    );
    assert!(bluish > 1500, "the Γ sphere: {bluish} blue pixels");
    assert!(
        grey(&later) > 1500,
        "the top's body: {} pixels",
        grey(&later)
    );
    // The run to t = 60 changes each view: the top turns, Π and Γ move.
    for (xs, ys) in [
        (0..left, 0..270),
        (left..480, 0..135),
        (left..480, 135..270),
    ] {
        let differ = later
            .enumerate_pixels()
            .filter(|(x, y, p)| xs.contains(x) && ys.contains(y) && start.get_pixel(*x, *y) != *p)
            .count();
        assert!(
            differ > 200,
            "{xs:?} × {ys:?}: only {differ} pixels differ from t = 0"
        );
    }
}

/// `--ui` on ℝⁿ draws the whole app (panel, plots, the two se(3) views)
/// through the blank-view guard; the run to t = 20 changes the views and
/// the plots against t = 0, and the panel is the same width either way.
#[test]
#[ignore = "needs a GPU adapter (lavapipe); run by scripts/check.sh"]
fn screenshot_ui_on_rn_draws_the_app() {
    let dir = std::env::temp_dir();
    let shot = |t: &str| {
        let path = dir.join(format!("casimir-rn-ui-{t}-{}.png", std::process::id()));
        let out = casimir(&[
            "screenshot",
            "--preset",
            "heavy-top",
            "--ui",
            "--t",
            t,
            "--size",
            "1024x640",
            "--out",
            path.to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&out.stderr).into_owned();
        assert!(out.status.success(), "{err}");
        assert!(err.contains(&format!("the app at t = {t}")), "{err}");
        let image = image::open(&path).unwrap().to_rgba8();
        let _ = std::fs::remove_file(&path);
        image
    };
    let (start, later) = (shot("0"), shot("20"));
    assert_eq!(start.dimensions(), (1024, 640));
    // Right of the 340-point panel: the views (top) and the plots (bottom).
    let differ = |ys: std::ops::Range<u32>| {
        later
            .enumerate_pixels()
            .filter(|(x, y, p)| *x > 360 && ys.contains(y) && start.get_pixel(*x, *y) != *p)
            .count()
    };
    let (views, plots) = (differ(40..380), differ(460..640));
    assert!(views > 500, "the views change with the run: {views} pixels");
    assert!(plots > 500, "the plots change with the run: {plots} pixels");
}

#[test]
fn screenshot_coords_are_checked_before_any_gpu_work() {
    refuse(
        &[
            "screenshot",
            "--preset",
            "so4",
            "--coords",
            "a1,q,b3",
            "--out",
            "/tmp/never.png",
        ],
        "--coords",
        "'q' is not a variable (a1, a2, a3, b1, b2, b3)",
    );
    refuse(
        &[
            "screenshot",
            "--preset",
            "so4",
            "--coords",
            "a1,b3",
            "--out",
            "/tmp/never.png",
        ],
        "--coords",
        "three variable names",
    );
    refuse(
        &["screenshot", "--coords", "x,y,z", "--out", "/tmp/never.png"],
        "--coords",
        "R^n",
    );
}

/// `fate --grid` on ℝⁿ lays the grid on a slice of the level through x0:
/// the heavy top's two Staude rotations show as two basins, every cell on
/// the level (H and the kept Casimir as at x0), each cell's end the
/// critical point its label numbers, and `--equirect` a pixel a cell.
#[test]
fn the_heavy_top_s_slice_shows_both_staude_basins() {
    let dir = std::env::temp_dir().join(format!("casimir-slice-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let png = dir.join("slice.png");
    let out = ok(&[
        "fate",
        "--preset",
        "heavy-top",
        "--grid",
        "12x12",
        "--t-max",
        "600",
        "--equirect",
        png.to_str().expect("path"),
    ]);
    let text = String::from_utf8_lossy(&out.stdout);
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("i,j,m1,m2,m3,g1,g2,g3,fate,t_settle,e_m1,e_m2,e_m3,e_g1,e_g2,e_g3")
    );
    let (p, _) = casimir_core::unified::System::preset("heavy-top", 1.0).expect("preset");
    let x0 = [0.3, -0.2, 0.9, 0.6, 0.0, 0.8];
    let (h, k) = (p.energy(&x0), p.kept(&x0));
    let mut counts = std::collections::BTreeMap::new();
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        *counts.entry(f[8].to_owned()).or_insert(0) += 1;
        let x: Vec<f64> = f[2..8].iter().map(|v| v.parse().expect("x")).collect();
        assert!(
            (p.energy(&x) - h).abs() < 1e-12,
            "{line}: on the level of H"
        );
        assert!((p.kept(&x)[0] - k[0]).abs() < 1e-12, "{line}: and of |Γ|²");
        let e: Vec<f64> = f[10..16].iter().map(|v| v.parse().expect("e")).collect();
        assert!(
            p.field(&e).iter().all(|v| v.abs() < 1e-8),
            "{line}: ends at rest"
        );
    }
    assert_eq!(counts.values().sum::<usize>(), 144);
    let eq1 = counts.get("eq1").copied().unwrap_or(0);
    let eq2 = counts.get("eq2").copied().unwrap_or(0);
    assert!(eq1 > 20 && eq2 > 20 && eq1 + eq2 == 144, "{counts:?}");
    let image = image::open(&png).expect("a PNG").to_rgba8();
    assert_eq!(image.dimensions(), (12, 12));
    let colours: std::collections::BTreeSet<[u8; 3]> =
        image.pixels().map(|p| [p[0], p[1], p[2]]).collect();
    assert!(colours.len() >= 2, "two basins, two colours");
    std::fs::remove_dir_all(&dir).ok();
}
