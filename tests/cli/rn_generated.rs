//! A generated set of hostile inputs for the flags of systems on ℝⁿ (random
//! structures, formulas, kept Casimirs, parameters, starts, presets and
//! integrators, a fixed seed): every run ends within its deadline with exit 0
//! (rows, none with NaN or inf), 2 (a usage error: one line naming a flag)
//! or 1 (an integration that stopped: one line saying what to change); never
//! a panic.

use std::io::Read;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        self.0 >> 33
    }
    fn pick<'a>(&mut self, options: &[&'a str]) -> &'a str {
        options[(self.next() % options.len() as u64) as usize]
    }
}

const FORMULAS: [&str; 14] = [
    "x^2/2 + y^2/3 + z^2",
    "(x^2+y^2+z^2)/2",
    "x*y*z",
    "sin(x) + y^2",
    "exp(x) - z",
    "ln(x)",
    "x^2 +",
    "q*x^2 + y",
    "1e300*x^2",
    "sqrt(-1)",
    "x/0",
    "a1^2 + b1",
    "m1^2/2 + g3",
    "",
];
const STRUCTURES: [&str; 8] = [
    "0,-z,y; z,0,-x; -y,x,0",
    "0,1,0; -1,0,0; 0,0,0",
    "0,-z; z,0,-x; -y,x,0",
    "0,z,y; z,0,-x; -y,x,0",
    "0,-1e30*z,y; 1e30*z,0,-x; -y,x,0",
    "0,-x^2,0; x^2,0,0; 0,0,0",
    "nan,0,0; 0,0,0; 0,0,0",
    "0,-z,y; z,0,-x; -y,x,0; 1,2,3",
];
const X0: [&str; 7] = [
    "--x0=0.3,0.2,0.1",
    "--x0=1e200,0,0",
    "--x0=0,0,0",
    "--x0=1,2",
    "--x0=0.3,-0.2,0.9,0.6,0,0.8",
    "--x0=nan,1,1",
    "--x0=0.4,0.3,0.5,0.2,-0.5,0.3",
];

/// One generated command line.
fn generate(rng: &mut Lcg) -> Vec<String> {
    let mut args: Vec<String> = vec![rng.pick(&["simulate", "check", "fate"]).to_owned()];
    match rng.next() % 4 {
        0 | 1 => {
            args.push("--preset".into());
            args.push(
                rng.pick(&["heavy-top", "lagrange-top", "so4", "rotor", "nope"])
                    .into(),
            );
        }
        2 => {
            args.push("--algebra".into());
            args.push(rng.pick(&["so3", "se3", "so4", "sl2"]).into());
            args.push("--hamiltonian".into());
            args.push(rng.pick(&FORMULAS).into());
            args.push("--casimir".into());
            args.push(rng.pick(&FORMULAS).into());
        }
        _ => {
            args.push("--vars".into());
            args.push(rng.pick(&["x,y,z", "x,y", "x,x,z", "x,y,z,w"]).into());
            args.push("--poisson".into());
            args.push(rng.pick(&STRUCTURES).into());
            args.push("--hamiltonian".into());
            args.push(rng.pick(&FORMULAS).into());
            args.push("--casimir".into());
            args.push(rng.pick(&FORMULAS).into());
        }
    }
    for _ in 0..rng.next() % 3 {
        if rng.next().is_multiple_of(3) {
            continue;
        }
        match rng.next() % 4 {
            0 => {
                args.push("--keep".into());
                args.push(rng.pick(&FORMULAS).into());
            }
            1 => {
                args.push("--param".into());
                args.push(
                    rng.pick(&["k=0.5", "q=2", "Mgl=1e308", "zz=1", "k=nan", "=1"])
                        .into(),
                );
            }
            2 => args.push(rng.pick(&X0).into()),
            _ => {
                args.push("--integrator".into());
                args.push(rng.pick(&["dg", "rk4", "gauss4", "dop853", "exact"]).into());
            }
        }
    }
    if args[0] == "fate" {
        args.extend(["--n".into(), "20".into(), "--t-max".into(), "20".into()]);
    } else if args[0] == "simulate" {
        args.extend([
            "--t-end".into(),
            rng.pick(&["2", "3", "1e300", "-1", "0"]).into(),
        ]);
    }
    args
}

#[test]
fn generated_rn_inputs_exit_0_1_or_2_with_one_line_and_no_nan_row() {
    let mut rng = Lcg(0xcafe_f00d);
    let (mut ok, mut usage, mut stopped) = (0, 0, 0);
    for _ in 0..80 {
        let args = generate(&mut rng);
        let mut child = Command::new(env!("CARGO_BIN_EXE_casimir"))
            .args(&args)
            .env_remove("DISPLAY")
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let (mut stdout, mut stderr) = (child.stdout.take().unwrap(), child.stderr.take().unwrap());
        let out_reader = std::thread::spawn(move || {
            let mut s = String::new();
            stdout.read_to_string(&mut s).map(|_| s)
        });
        let err_reader = std::thread::spawn(move || {
            let mut s = String::new();
            stderr.read_to_string(&mut s).map(|_| s)
        });
        let deadline = Instant::now() + Duration::from_secs(60);
        let status = loop {
            if let Some(status) = child.try_wait().unwrap() {
                break status;
            }
            if Instant::now() > deadline {
                let _ = child.kill();
                panic!("{args:?}: still running after 60 s");
            }
            std::thread::sleep(Duration::from_millis(20));
        };
        let out = out_reader.join().unwrap().unwrap_or_default();
        let err = err_reader.join().unwrap().unwrap_or_default();
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        match status.code() {
            Some(0) => {
                ok += 1;
                let lower = out.to_lowercase();
                assert!(
                    !lower.contains("nan") && !lower.contains("inf"),
                    "{args:?}: {out}"
                );
            }
            Some(code @ (1 | 2)) => {
                if code == 2 {
                    usage += 1;
                } else {
                    stopped += 1;
                }
                let lines: Vec<&str> = err.trim_end().lines().collect();
                assert_eq!(lines.len(), 1, "{args:?}: {err}");
                assert!(lines[0].len() < 600, "{args:?}: a long line: {err}");
                if code == 2 {
                    assert!(lines[0].contains("--"), "{args:?}: names no flag: {err}");
                }
            }
            other => panic!("{args:?}: exit {other:?}: {err}"),
        }
    }
    eprintln!("80 generated runs: {ok} ran, {usage} refused, {stopped} stopped");
    assert!(
        ok >= 10 && usage >= 10,
        "{ok} ran, {usage} refused: the generator is one-sided"
    );
}
