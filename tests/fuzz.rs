//! A mutation fuzzer over the bundled cases, tables and flags (issue: reliability).
//!
//! Every run copies a bundled case folder and mutates one thing: a value of the case file (any
//! key of any table, nested ones included; a key repeated, unknown, or given as text with a
//! unit; a table header removed), a cell of a CSV table it reads, a file name it gives (empty,
//! a folder, `/dev/zero`, `/dev/null`, a FIFO, missing), a number of a rig record's metadata
//! (or the line cut short), or a command-line flag; it runs the command line and asserts what a
//! user may rely on: no panic or signal (exit code 0, 1 or 2), a message that names the file or
//! the flag on exit 2, no NaN, inf or number of more than 24 digits in what is printed, and an
//! answer within a bounded time. The Python API's arguments have their own fuzz
//! (`python/tests/test_fuzz.py`).
//!
//! The short fixed-seed run of `cargo test` takes well under two minutes. A long one:
//! `SPANWIND_FUZZ_RUNS=5000 SPANWIND_FUZZ_SEED=7 cargo test --release --test fuzz -- --nocapture`.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Values a mutation puts in place of a number.
const ODD_VALUES: [&str; 22] = [
    "0",
    "-1",
    "1e300",
    "-1e300",
    "1e-300",
    "nan",
    "inf",
    "-inf",
    "\"x\"",
    "[]",
    "true",
    "99999999999",
    "-0.0",
    "2.5e6",
    "1e-9",
    "0.5",
    "1000",
    "-90",
    "360",
    "[1, 2]",
    "{}",
    "\"\"",
];

/// Cells a mutation puts into a CSV.
const ODD_CELLS: [&str; 10] = [
    "0", "-1", "1e300", "nan", "inf", "x", "", "1e-300", "-1e300", "3.5e9",
];

struct Outcome {
    code: Option<i32>,
    stdout: String,
    stderr: String,
    seconds: f64,
    timed_out: bool,
}

fn run(args: &[String], limit: Duration) -> Outcome {
    let start = Instant::now();
    let mut child = Command::new(env!("CARGO_BIN_EXE_spanwind"))
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Read both pipes on threads so that a chatty child cannot block on a full pipe.
    let mut out = child.stdout.take().unwrap();
    let mut err = child.stderr.take().unwrap();
    let t_out = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = std::io::Read::read_to_string(&mut out, &mut s);
        s
    });
    let t_err = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = std::io::Read::read_to_string(&mut err, &mut s);
        s
    });
    let mut timed_out = false;
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break Some(s);
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            timed_out = true;
            break None;
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    Outcome {
        code: status.and_then(|s| s.code()),
        stdout: t_out.join().unwrap_or_default(),
        stderr: t_err.join().unwrap_or_default(),
        seconds: start.elapsed().as_secs_f64(),
        timed_out,
    }
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        if e.file_type().unwrap().is_file() {
            std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
        }
    }
}

/// Replaces the value of one `key = value` line of a TOML text (or deletes or duplicates a
/// line); returns the new text and what was done.
fn mutate_toml(text: &str, rng: &mut ChaCha8Rng) -> (String, String) {
    let lines: Vec<&str> = text.lines().collect();
    let candidates: Vec<usize> = lines
        .iter()
        .enumerate()
        .filter(|(_, l)| {
            let t = l.trim_start();
            !t.starts_with('#') && !t.starts_with('[') && t.contains('=')
        })
        .map(|(i, _)| i)
        .collect();
    if candidates.is_empty() {
        return (text.to_string(), "none".into());
    }
    let i = candidates[rng.random_range(0..candidates.len())];
    let mut out: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
    let action = rng.random_range(0..14);
    let what = if action == 0 {
        out.remove(i);
        format!("deleted line {}", i + 1)
    } else if action == 10 {
        // The same key twice in its table.
        out.insert(i, lines[i].to_string());
        format!("line {} repeated", i + 1)
    } else if action == 11 {
        // An unknown key in the line's table (nested tables included).
        out.insert(i, "surprise_key = 1.0".into());
        format!("unknown key before line {}", i + 1)
    } else if action == 12 {
        // A table header removed: its keys fall into the table before it.
        match lines[..i]
            .iter()
            .rposition(|l| l.trim_start().starts_with('['))
        {
            Some(h) => {
                out[h] = format!("# {}", lines[h]);
                format!("table header of line {} removed", h + 1)
            }
            None => "none".into(),
        }
    } else if action == 13 {
        // A number given with a unit, or as text.
        let (key, v) = lines[i].split_once('=').unwrap();
        let v = v.split('#').next().unwrap_or("").trim();
        out[i] = format!("{key}= \"{v} m\"");
        format!("line {}: {}= \"{v} m\"", i + 1, key.trim())
    } else {
        let (key, _) = lines[i].split_once('=').unwrap();
        let v = ODD_VALUES[rng.random_range(0..ODD_VALUES.len())];
        out[i] = format!("{key}= {v}");
        format!("line {}: {}= {v}", i + 1, key.trim())
    };
    (out.join("\n") + "\n", what)
}

/// Replaces one cell of a CSV (or drops a row).
fn mutate_csv(text: &str, rng: &mut ChaCha8Rng) -> (String, String) {
    let mut rows: Vec<Vec<String>> = text
        .lines()
        .map(|l| l.split(',').map(|s| s.to_string()).collect())
        .collect();
    if rows.len() < 2 {
        return (text.to_string(), "none".into());
    }
    let r = rng.random_range(1..rows.len());
    let what = if rng.random_range(0..8) == 0 {
        rows.remove(r);
        format!("dropped row {}", r + 1)
    } else {
        let c = rng.random_range(0..rows[r].len());
        let v = ODD_CELLS[rng.random_range(0..ODD_CELLS.len())];
        rows[r][c] = v.to_string();
        format!("row {}, column {}: {v}", r + 1, c + 1)
    };
    let out: Vec<String> = rows.iter().map(|r| r.join(",")).collect();
    (out.join("\n") + "\n", what)
}

/// The CSV files a folder's case reads (small ones only: the mutation rewrites them).
fn csv_files(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "csv"))
        .collect();
    v.sort();
    v
}

/// A number printed with more than 24 digits in a row (1e300 written out in full): the
/// output must use exponent form for huge and tiny values.
fn absurd_number(text: &str) -> bool {
    let mut run = 0;
    for c in text.chars() {
        if c.is_ascii_digit() {
            run += 1;
            if run > 24 {
                return true;
            }
        } else {
            run = 0;
        }
    }
    false
}

/// Paths a mutation puts where a case names a file: empty, a folder, devices, a FIFO, a
/// missing file (`{fifo}` is replaced by a FIFO made for the run).
const ODD_PATHS: [&str; 7] = [
    "",
    ".",
    "/",
    "/dev/zero",
    "/dev/null",
    "{fifo}",
    "no-such.csv",
];

/// Replaces the value of one key that names a file (`file`, `shapes`, `properties`, `table`).
fn mutate_path(text: &str, fifo: &Path, rng: &mut ChaCha8Rng) -> (String, String) {
    let lines: Vec<&str> = text.lines().collect();
    let keys = ["file", "shapes", "properties", "table"];
    let candidates: Vec<usize> = lines
        .iter()
        .enumerate()
        .filter(|(_, l)| {
            l.split_once('=')
                .is_some_and(|(k, v)| keys.contains(&k.trim()) && v.trim_start().starts_with('"'))
        })
        .map(|(i, _)| i)
        .collect();
    if candidates.is_empty() {
        return (text.to_string(), "none".into());
    }
    let i = candidates[rng.random_range(0..candidates.len())];
    let v = ODD_PATHS[rng.random_range(0..ODD_PATHS.len())]
        .replace("{fifo}", &fifo.display().to_string());
    let key = lines[i].split_once('=').unwrap().0;
    let mut out: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
    out[i] = format!("{key}= \"{v}\"");
    (
        out.join("\n") + "\n",
        format!("line {}: {}= \"{v}\"", i + 1, key.trim()),
    )
}

/// Mutates a rig record's metadata line: one number of the JSON replaced, or the line cut.
fn mutate_meta(text: &str, rng: &mut ChaCha8Rng) -> (String, String) {
    let mut lines: Vec<String> = text.lines().map(|s| s.to_string()).collect();
    let meta = lines[1].clone();
    let what;
    if rng.random_range(0..5) == 0 {
        let cut = rng.random_range(8..meta.len());
        lines[1] = meta[..cut].to_string();
        what = format!("metadata cut at column {cut}");
    } else {
        // The positions of the numbers after a ':' in the JSON.
        let starts: Vec<usize> = meta
            .match_indices(':')
            .map(|(k, _)| k + 1)
            .filter(|&k| meta[k..].starts_with(|c: char| c.is_ascii_digit() || c == '-'))
            .collect();
        if starts.is_empty() {
            return (text.to_string(), "none".into());
        }
        let k = starts[rng.random_range(0..starts.len())];
        let end = k + meta[k..]
            .find(|c: char| c == ',' || c == '}' || c == ']')
            .unwrap_or(meta.len() - k);
        let v = [
            "0", "-1", "1e300", "1e-300", "1e20", "-1e300", "\"x\"", "null", "true",
        ][rng.random_range(0..9)];
        lines[1] = format!("{}{v}{}", &meta[..k], &meta[end..]);
        what = format!("metadata {} → {v}", &meta[k.saturating_sub(24)..k]);
    }
    (lines.join("\n") + "\n", what)
}

#[derive(Default)]
struct Tally {
    runs: usize,
    clean_error: usize,
    ok: usize,
    failed_check: usize,
    bad: Vec<String>,
    slowest: f64,
}

fn judge(t: &mut Tally, what: &str, args: &[String], o: &Outcome, names: &[String]) {
    t.runs += 1;
    t.slowest = t.slowest.max(o.seconds);
    let printed = format!("{}{}", o.stdout, o.stderr);
    let bad_number = ["NaN", "inf,", " inf ", "inf\n"]
        .iter()
        .any(|p| o.stdout.contains(p))
        || absurd_number(&o.stdout)
        || absurd_number(&o.stderr);
    let mut problem = None;
    if o.timed_out {
        problem = Some(format!("no answer within {:.0} s", o.seconds));
    } else {
        match o.code {
            Some(0) => {
                t.ok += 1;
                if bad_number {
                    problem = Some("NaN or inf printed with exit 0".into());
                }
            }
            Some(1) => t.failed_check += 1,
            Some(2) => {
                t.clean_error += 1;
                let located = names.iter().any(|n| o.stderr.contains(n.as_str()));
                if !located {
                    problem = Some("exit 2 without naming the file or the flag".into());
                }
            }
            Some(c) => problem = Some(format!("exit code {c}")),
            None => problem = Some("killed by a signal".into()),
        }
    }
    if printed.contains("panicked") {
        problem = Some("panic".into());
    }
    if let Some(p) = problem {
        t.bad.push(format!(
            "{p}: {what}; spanwind {}\n{}",
            args.join(" "),
            o.stderr.lines().take(6).collect::<Vec<_>>().join("\n")
        ));
    }
}

#[test]
fn mutated_cases_tables_and_flags_never_panic_hang_or_print_nan() {
    let runs: usize = std::env::var("SPANWIND_FUZZ_RUNS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(160);
    let seed: u64 = std::env::var("SPANWIND_FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1);
    let limit = Duration::from_secs(60);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let root = tempfile::tempdir().unwrap();
    // (folder, case file, commands): the commands that stay fast on the folder's case.
    let cases: [(&str, &str, &[&str]); 8] = [
        ("karkinen-rig", "rig.toml", &["rig"]),
        ("box-girder-section", "rig.toml", &["rig"]),
        ("flat-plate", "case.toml", &["check", "flutter", "run"]),
        ("typical-section", "case.toml", &["check", "flutter", "run"]),
        ("suspension-12-modes", "case.toml", &["check"]),
        ("suspension-12-modes", "uniform.toml", &["check"]),
        ("karkinen-bridge", "case.toml", &["check"]),
        ("karkinen-section", "section.toml", &["viv"]),
    ];
    let mut t = Tally::default();
    // One rig record to mutate the metadata of, and a FIFO to name as a file.
    let records = root.path().join("records");
    let made = run(
        &[
            "rig",
            "data/karkinen-rig/rig.toml",
            "--speeds",
            "10",
            "--repeats",
            "1",
            "--record",
            "2",
            "--out",
        ]
        .iter()
        .map(|s| s.to_string())
        .chain([records.display().to_string()])
        .collect::<Vec<_>>(),
        limit,
    );
    assert_eq!(made.code, Some(0), "{}", made.stderr);
    let record = std::fs::read_dir(&records)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| {
            p.file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with("record_")
        })
        .unwrap();
    let fifo = root.path().join("fifo");
    #[cfg(unix)]
    let _ = Command::new("mkfifo").arg(&fifo).status();
    for k in 0..runs {
        let dir = root.path().join(format!("r{k}"));
        let kind = rng.random_range(0..13);
        if kind == 10 || kind == 11 {
            // A file name in a case: empty, a folder, a device, a FIFO, missing.
            let (folder, file, cmds) = cases[rng.random_range(0..cases.len())];
            copy_dir(&Path::new("data").join(folder), &dir);
            let case = dir.join(file);
            let (m, what) = mutate_path(&std::fs::read_to_string(&case).unwrap(), &fifo, &mut rng);
            std::fs::write(&case, m).unwrap();
            let mut args = vec![cmds[0].to_string(), case.display().to_string()];
            if cmds[0] == "rig" {
                args.extend(
                    ["--speeds", "10", "--repeats", "1", "--record", "1", "--out"]
                        .iter()
                        .map(|s| s.to_string()),
                );
                args.push(dir.join("out").display().to_string());
            }
            let o = run(&args, limit);
            judge(
                &mut t,
                &format!("{folder}/{file}: {what}"),
                &args,
                &o,
                &[case.display().to_string(), dir.display().to_string()],
            );
            continue;
        }
        if kind == 12 {
            // A record's metadata, read back by identify.
            std::fs::create_dir_all(&dir).unwrap();
            let (m, what) = mutate_meta(&std::fs::read_to_string(&record).unwrap(), &mut rng);
            let p = dir.join(record.file_name().unwrap());
            std::fs::write(&p, m).unwrap();
            let args = vec!["identify".to_string(), dir.display().to_string()];
            let o = run(&args, limit);
            judge(
                &mut t,
                &what,
                &args,
                &o,
                &[p.display().to_string(), dir.display().to_string()],
            );
            continue;
        }
        if kind >= 8 {
            // A flag: synth, rig or flutter with an odd value.
            copy_dir(Path::new("data/flat-plate"), &dir);
            copy_dir(Path::new("data/karkinen-rig"), &dir);
            let odd = ["0", "-1", "1e300", "nan", "inf", "1e-300", "3e7", "x", "1"]
                [rng.random_range(0..9)];
            let case = dir.join("case.toml").display().to_string();
            let rig = dir.join("rig.toml").display().to_string();
            let out = dir.join("out").display().to_string();
            let (case, rig, out) = (case.as_str(), rig.as_str(), out.as_str());
            let (args, flag): (Vec<&str>, &str) = match rng.random_range(0..6) {
                0 => (
                    vec![
                        "synth",
                        case,
                        "--speed",
                        "20",
                        "--duration",
                        odd,
                        "--out",
                        out,
                    ],
                    "--duration",
                ),
                1 => (
                    vec![
                        "synth",
                        case,
                        "--speed",
                        "20",
                        "--dt",
                        odd,
                        "--duration",
                        "60",
                        "--out",
                        out,
                    ],
                    "--dt",
                ),
                2 => (
                    vec![
                        "synth",
                        case,
                        "--speed",
                        odd,
                        "--duration",
                        "60",
                        "--out",
                        out,
                    ],
                    "--speed",
                ),
                3 => (
                    vec!["flutter", case, "--pk-only", "--pk-step", odd],
                    "--pk-step",
                ),
                4 => (
                    vec![
                        "rig",
                        rig,
                        "--speeds",
                        "10",
                        "--repeats",
                        "1",
                        "--record",
                        odd,
                        "--out",
                        out,
                    ],
                    "--record",
                ),
                _ => (
                    vec![
                        "verify",
                        case,
                        "--speeds",
                        "20",
                        "--seeds",
                        odd,
                        "--record",
                        "60",
                        "--checks",
                        "buffeting",
                        "--out",
                        out,
                    ],
                    "--seeds",
                ),
            };
            let args: Vec<String> = args.iter().map(|s| s.to_string()).collect();
            let o = run(&args, limit);
            judge(
                &mut t,
                &format!("{flag} {odd}"),
                &args,
                &o,
                &[flag.to_string(), case.to_string(), rig.to_string()],
            );
            continue;
        }
        let (folder, file, cmds) = cases[rng.random_range(0..cases.len())];
        copy_dir(&Path::new("data").join(folder), &dir);
        let case = dir.join(file);
        let tables = csv_files(&dir);
        let (what, touched) = if kind < 6 || tables.is_empty() {
            let text = std::fs::read_to_string(&case).unwrap();
            let (m, what) = mutate_toml(&text, &mut rng);
            std::fs::write(&case, m).unwrap();
            (format!("{folder}/{file}: {what}"), case.clone())
        } else {
            let p = tables[rng.random_range(0..tables.len())].clone();
            let text = std::fs::read_to_string(&p).unwrap();
            let (m, what) = mutate_csv(&text, &mut rng);
            std::fs::write(&p, m).unwrap();
            (
                format!("{}: {what}", p.file_name().unwrap().to_string_lossy()),
                p,
            )
        };
        let cmd = cmds[rng.random_range(0..cmds.len())];
        let mut args = vec![cmd.to_string(), case.display().to_string()];
        match cmd {
            "flutter" => args.extend(["--pk-only".to_string(), "--json".to_string()]),
            "viv" => args.push("--json".to_string()),
            "run" => args.extend(["--out".to_string(), dir.join("out").display().to_string()]),
            "rig" => args.extend(
                ["--speeds", "10", "--repeats", "1", "--record", "1", "--out"]
                    .iter()
                    .map(|s| s.to_string())
                    .chain([dir.join("out").display().to_string()]),
            ),
            _ => {}
        }
        let mut o = run(&args, limit);
        // Files written by a run that succeeded hold no NaN or inf either.
        if cmd == "run" && o.code == Some(0) {
            for e in std::fs::read_dir(dir.join("out")).unwrap().flatten() {
                let p = e.path();
                if p.extension().is_some_and(|x| x == "csv" || x == "json") {
                    let text = std::fs::read_to_string(&p).unwrap_or_default();
                    if text.contains("NaN") || text.contains("inf") {
                        o.stdout += &format!("NaN in {}\n", p.display());
                    }
                }
            }
            if dir.join("out").join("INCOMPLETE").exists() {
                o.stdout += "NaN: INCOMPLETE marker left by a run that succeeded\n";
            }
        }
        let names = [
            touched.display().to_string(),
            case.display().to_string(),
            dir.display().to_string(),
        ];
        judge(&mut t, &what, &args, &o, &names);
    }
    eprintln!(
        "fuzz (seed {seed}): {} runs: {} ok, {} clean located errors, {} failed checks, {} problems; slowest {:.1} s",
        t.runs,
        t.ok,
        t.clean_error,
        t.failed_check,
        t.bad.len(),
        t.slowest
    );
    assert!(
        t.bad.is_empty(),
        "{} problems:\n\n{}",
        t.bad.len(),
        t.bad.join("\n\n")
    );
}
