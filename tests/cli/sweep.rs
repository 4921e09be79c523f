//! `casimir sweep` and `casimir merge`: the fractions of each value add up to
//! 1, four shards merged are the one-process run byte for byte, `--shard
//! auto` reads Slurm's and Kubernetes' variables, and bad input (a range of
//! one value, a parameter the body does not have, `--shard 3/2`, parts of
//! other sweeps, a missing or doubled shard) exits 2 with one line.

use super::*;
use std::process::Command;

const SWEEP: [&str; 10] = [
    "sweep",
    "--case",
    "III",
    "--param",
    "m0=0.1:0.9:5",
    "--grid",
    "8x16",
    "--t-max",
    "1500",
    "--x0=0.5,0.1,-0.08",
];

fn run(extra: &[&str], env: &[(&str, &str)]) -> std::process::Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_casimir"));
    c.args(SWEEP)
        .args(extra)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("SLURM_ARRAY_TASK_COUNT")
        .env_remove("JOB_COMPLETION_INDEX");
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().unwrap()
}

fn text(out: &std::process::Output) -> String {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout.clone()).unwrap()
}

#[test]
fn the_fractions_of_each_value_add_up_to_one() {
    let csv = text(&run(&[], &[]));
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("m0,fate,count,fraction,certified,median_t_settle,error,index,shard,sweep")
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    for index in 0..5 {
        let of: Vec<&Vec<&str>> = rows.iter().filter(|r| r[7] == index.to_string()).collect();
        assert!(!of.is_empty(), "value {index} has no row");
        let total: f64 = of.iter().map(|r| r[3].parse::<f64>().unwrap()).sum();
        let count: usize = of.iter().map(|r| r[2].parse::<usize>().unwrap()).sum();
        assert!((total - 1.0).abs() < 1e-12, "value {index}: {total}");
        assert_eq!(count, 8 * 16);
    }
    // Case III at M₀ ≥ 0.3 ends on the two major ends, half each.
    let last: Vec<&Vec<&str>> = rows.iter().filter(|r| r[7] == "4").collect();
    let fates: Vec<&str> = last.iter().map(|r| r[1]).collect();
    assert_eq!(fates, ["+1", "-1"], "{csv}");
}

#[test]
fn four_shards_merged_are_the_one_process_run_byte_for_byte() {
    let whole = text(&run(&[], &[]));
    let dir = std::env::temp_dir().join(format!("casimir-sweep-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut parts = Vec::new();
    for i in [2, 0, 3, 1] {
        let part = text(&run(&["--shard", &format!("{i}/4")], &[]));
        let path = dir.join(format!("part-{i}.csv"));
        std::fs::write(&path, part).unwrap();
        parts.push(path.to_string_lossy().into_owned());
    }
    let mut args = vec!["merge"];
    args.extend(parts.iter().map(String::as_str));
    let merged = casimir(&args);
    assert_eq!(
        text(&merged),
        whole,
        "the merge differs from the one-process run"
    );
    // A missing shard, a doubled one, a part of another sweep: refused.
    let missing: Vec<&str> = std::iter::once("merge")
        .chain(parts[..3].iter().map(String::as_str))
        .collect();
    assert_usage_error(&missing, "1/4 missing");
    let doubled: Vec<&str> = std::iter::once("merge")
        .chain(parts.iter().map(String::as_str))
        .chain(std::iter::once(parts[0].as_str()))
        .collect();
    assert_usage_error(&doubled, "given twice");
    let other = text(&run(&["--shard", "1/4", "--gain", "0.5"], &[]));
    let other_path = dir.join("other.csv");
    std::fs::write(&other_path, other).unwrap();
    let foreign = [
        "merge",
        parts[0].as_str(),
        other_path.to_str().unwrap(),
        parts[2].as_str(),
        parts[3].as_str(),
    ];
    assert_usage_error(&foreign, "another sweep");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn shard_auto_reads_slurm_and_kubernetes() {
    let by_flag = text(&run(&["--shard", "2/4"], &[]));
    let slurm = text(&run(
        &["--shard", "auto"],
        &[
            ("SLURM_ARRAY_TASK_ID", "2"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ],
    ));
    let k8s = text(&run(
        &["--shard", "auto", "--shards", "4"],
        &[("JOB_COMPLETION_INDEX", "2")],
    ));
    assert_eq!(slurm, by_flag);
    assert_eq!(k8s, by_flag);
    let out = run(&["--shard", "auto"], &[]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("SLURM_ARRAY_TASK_ID"));
}

#[test]
fn bad_sweeps_exit_2_naming_the_flag() {
    assert_usage_error(
        &["sweep", "--case", "III", "--param", "m0=0.1:0.9:1"],
        "--param",
    );
    assert_usage_error(&["sweep", "--param", "zz=0:1:3"], "--param");
    assert_usage_error(
        &[
            "sweep",
            "--case",
            "III",
            "--param",
            "m0=0.1:0.9:5",
            "--shard",
            "3/2",
        ],
        "--shard",
    );
    assert_usage_error(
        &[
            "sweep",
            "--case",
            "III",
            "--param",
            "m0=0.1:0.9:3",
            "--shard",
            "0/4",
        ],
        "--shard",
    );
    assert_usage_error(
        &["sweep", "--param", "I2=1:2:4000", "--grid", "1024x1024"],
        "--param",
    );
    assert_usage_error(&["merge", "/nonexistent/part.csv"], "cannot be read");
    // A value whose setting is refused is a row that says why; the rest run.
    let out = casimir(&[
        "sweep",
        "--param",
        "I2=-1:2:2",
        "--n",
        "50",
        "--t-max",
        "200",
    ]);
    let csv = text(&out);
    assert!(csv.lines().any(|l| l.starts_with("-1,error,")), "{csv}");
    assert!(
        csv.lines()
            .any(|l| l.starts_with("2,") && !l.contains(",error,")),
        "{csv}"
    );
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe); run by scripts/check.sh"]
fn the_curves_are_drawn_in_the_fates_colours_with_a_title() {
    let path = std::env::temp_dir().join(format!("casimir-sweep-{}.png", std::process::id()));
    let out = run(&["--out", path.to_str().unwrap(), "--size", "640x400"], &[]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let image = image::open(&path).unwrap().to_rgba8();
    assert_eq!(image.dimensions(), (640, 400));
    // The two major ends' bands (the +1 and −1 colours at 0.8 of their
    // strength over the light background) fill much of the plot.
    let near = |rgb: [u8; 3]| {
        image
            .pixels()
            .filter(|p| (0..3).all(|c| p[c].abs_diff(rgb[c]) < 40))
            .count()
    };
    let (plus, minus) = (near([230, 110, 80]), near([170, 50, 30]));
    assert!(
        plus > 5000 && minus > 2000,
        "+1: {plus} pixels, -1: {minus}"
    );
    // The title is drawn (dark pixels in its row; this does not tell glyphs
    // from the boxes of a missing font, which were checked by eye).
    let dark_in_title = (0..640)
        .flat_map(|x| (0..20).map(move |y| (x, y)))
        .filter(|&(x, y)| image.get_pixel(x, y)[0] < 90)
        .count();
    assert!(
        dark_in_title > 100,
        "no title drawn: {dark_in_title} dark pixels"
    );
    let _ = std::fs::remove_file(&path);
}

/// A preset's formula parameter: the rotor's `k`. Its attractor changes as
/// `k` passes 1/3 and the rows say so by name; two shards merged equal the
/// one-process run byte for byte.
#[test]
fn a_preset_s_parameter_sweeps_with_its_attractors_matched() {
    let dir = std::env::temp_dir().join(format!("casimir-rotor-sweep-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let base = [
        "sweep",
        "--preset",
        "rotor",
        "--param",
        "k=0.1:0.9:5",
        "--n",
        "24",
        "--t-max",
        "400",
    ];
    let whole = casimir(&base);
    let csv = String::from_utf8(whole.stdout.clone()).unwrap();
    assert!(
        whole.status.success(),
        "{}",
        String::from_utf8_lossy(&whole.stderr)
    );
    let fates: Vec<(String, String)> = csv
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[0].to_owned(), f[1].to_owned())
        })
        .collect();
    assert_eq!(fates[0], ("0.1".to_owned(), "A1".to_owned()));
    assert_eq!(fates[2], ("0.5".to_owned(), "A2".to_owned()));
    let stderr = String::from_utf8_lossy(&whole.stderr);
    assert!(stderr.contains("A2 appears at k = 0.5"), "{stderr}");
    let mut parts = Vec::new();
    for i in 0..2 {
        let shard = format!("{i}/2");
        let mut args = base.to_vec();
        args.extend(["--shard", shard.as_str()]);
        let out = casimir(&args);
        assert!(out.status.success());
        let path = dir.join(format!("part-{i}.csv"));
        std::fs::write(&path, &out.stdout).unwrap();
        parts.push(path.to_str().unwrap().to_owned());
    }
    let merged = casimir(&["merge", &parts[0], &parts[1]]);
    assert!(
        merged.status.success(),
        "{}",
        String::from_utf8_lossy(&merged.stderr)
    );
    assert_eq!(String::from_utf8(merged.stdout).unwrap(), csv);
    let bad = casimir(&["sweep", "--preset", "rotor", "--param", "q=0.1:0.9:3"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--param: \"q\" is not a parameter"));
    std::fs::remove_dir_all(&dir).ok();
}

/// `--device gpu` classifies each value's starts with the fate map's f32
/// compute shader: the rows name the same fates as the CPU's, each count
/// within 1 % of the value's starts.
#[test]
#[ignore = "needs a GPU adapter (lavapipe); run by scripts/check.sh"]
fn a_sweep_on_the_gpu_agrees_with_the_cpu() {
    let rows = |device: &str| -> Vec<(String, String, f64)> {
        let out = run(&["--device", device], &[]);
        text(&out)
            .lines()
            .skip(1)
            .map(|l| {
                let f: Vec<&str> = l.split(',').collect();
                (f[0].to_owned(), f[1].to_owned(), f[3].parse().unwrap())
            })
            .collect()
    };
    let (cpu, gpu) = (rows("cpu"), rows("gpu"));
    assert!(!cpu.is_empty());
    let names = |r: &[(String, String, f64)]| -> Vec<(String, String)> {
        r.iter().map(|(v, f, _)| (v.clone(), f.clone())).collect()
    };
    assert_eq!(names(&cpu), names(&gpu));
    for (c, g) in cpu.iter().zip(&gpu) {
        assert!(
            (c.2 - g.2).abs() <= 0.01,
            "{c:?} on the CPU, {g:?} on the GPU"
        );
    }
    // A typed preset's sweep stays on the CPU (a preset on ℝⁿ's takes the
    // GPU: tests/cli/matrix.rs).
    let refused = casimir(&[
        "sweep",
        "--preset",
        "maxwell-bloch",
        "--param",
        "gain=0.5:1:2",
        "--device",
        "gpu",
    ]);
    assert_eq!(refused.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&refused.stderr).contains("typed preset"));
}

/// `--format parquet` parts merge to the same rows as the CSV run, to CSV
/// or to Parquet, and a Parquet file that is not a sweep's is refused.
#[test]
fn parquet_parts_merge_to_the_one_process_rows() {
    let dir = std::env::temp_dir().join(format!("casimir-parquet-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let whole_csv = text(&run(&[], &[]));
    let mut parts = Vec::new();
    for i in 0..2 {
        let shard = format!("{i}/2");
        let out = run(&["--shard", &shard, "--format", "parquet"], &[]);
        assert!(out.status.success());
        assert_eq!(&out.stdout[..4], b"PAR1", "a Parquet file");
        let path = dir.join(format!("part-{i}.parquet"));
        std::fs::write(&path, &out.stdout).unwrap();
        parts.push(path.to_str().unwrap().to_owned());
    }
    let merged = casimir(&["merge", &parts[0], &parts[1]]);
    assert_eq!(String::from_utf8(merged.stdout).unwrap(), whole_csv);
    let out = dir.join("merged.parquet");
    let to_parquet = casimir(&[
        "merge",
        &parts[1],
        &parts[0],
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(to_parquet.status.success());
    let again = casimir(&["merge", out.to_str().unwrap()]);
    assert_eq!(String::from_utf8(again.stdout).unwrap(), whole_csv);
    let bogus = dir.join("bogus.parquet");
    std::fs::write(&bogus, b"PAR1 not really").unwrap();
    let refused = casimir(&["merge", bogus.to_str().unwrap()]);
    assert_eq!(refused.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&refused.stderr).contains("bogus.parquet"));
    std::fs::remove_dir_all(&dir).ok();
}
