//! Starts the real desktop viewer under Xvfb, lets it draw, captures the screen
//! and checks that the panel and the 3D view are there.
//!
//! Needs `Xvfb` and ImageMagick's `import` (installed by `scripts/check.sh`),
//! hence `#[ignore]` for a plain `cargo test`.

#![allow(
    clippy::unwrap_used,
    reason = "test helpers outside #[test] functions unwrap too"
)]

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

struct Kill(std::process::Child);
impl Drop for Kill {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

#[test]
#[ignore = "needs Xvfb and ImageMagick; run by scripts/check.sh"]
fn viewer_draws_panel_and_scene_under_xvfb() {
    // Xvfb picks a free display and writes its number to stdout (-displayfd 1).
    let mut xvfb = Command::new("Xvfb")
        .args([
            "-displayfd",
            "1",
            "-screen",
            "0",
            "1440x900x24",
            "-nolisten",
            "tcp",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("Xvfb is installed (apt-get install xvfb)");
    let mut number = String::new();
    {
        use std::io::BufRead as _;
        let stdout = xvfb.stdout.take().expect("piped stdout");
        std::io::BufReader::new(stdout)
            .read_line(&mut number)
            .expect("Xvfb reports its display");
    }
    let _xvfb = Kill(xvfb);
    let display = format!(":{}", number.trim());
    assert!(display.len() > 1, "Xvfb did not report a display");
    let runtime = std::env::temp_dir().join("casimir-xdg");
    std::fs::create_dir_all(&runtime).unwrap();
    let _viewer = Kill(
        Command::new(env!("CARGO_BIN_EXE_casimir"))
            .env("DISPLAY", &display)
            .env_remove("WAYLAND_DISPLAY")
            .env("XDG_RUNTIME_DIR", &runtime)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("the viewer starts"),
    );
    let shot = std::env::temp_dir().join("casimir-xvfb.png");
    let deadline = Instant::now() + Duration::from_secs(60);
    let mut last_problem = String::new();
    while Instant::now() < deadline {
        std::thread::sleep(Duration::from_secs(3));
        let status = Command::new("import")
            .args(["-display", display.as_str(), "-window", "root"])
            .arg(&shot)
            .status()
            .expect("ImageMagick's import is installed");
        if !status.success() {
            last_problem = "import failed".into();
            continue;
        }
        let Ok(img) = image::open(&shot).map(|i| i.to_rgb8()) else {
            last_problem = "unreadable capture".into();
            continue;
        };
        // The panel: the left 340 px hold text (dark pixels on a light panel).
        let panel_dark = (0..340)
            .flat_map(|x| (0..img.height()).map(move |y| (x, y)))
            .filter(|&(x, y)| img.get_pixel(x, y).0.iter().all(|&c| c < 90))
            .count();
        // The 3D view: the energy ellipsoid's orange in the right part.
        let orange = (340..img.width())
            .flat_map(|x| (0..img.height()).map(move |y| (x, y)))
            .filter(|&(x, y)| {
                let [r, g, b] = img.get_pixel(x, y).0;
                r > 200 && g > 130 && g < 215 && b < 170 && r > b + 50
            })
            .count();
        if panel_dark > 800 && orange > 5000 {
            return;
        }
        last_problem = format!("panel text pixels {panel_dark}, ellipsoid pixels {orange}");
    }
    panic!("the viewer did not show its panel and 3D view within 60 s: {last_problem}");
}
