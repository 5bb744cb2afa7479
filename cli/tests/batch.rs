//! `gcfseg batch`: a folder of meshes segmented in one command, one broken mesh reported and
//! the rest finished, a second run skipping the finished ones, the table in batch.csv and
//! batch.json, and labels that do not depend on --jobs or --threads.

mod support;
use support::{gcfseg, ok, read_labels, scratch};

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Output;
use std::time::SystemTime;

/// A closed tube along x with `rings` rings of `around` vertices whose radius narrows twice
/// (three bulbs), capped by a centre vertex at each end: a few hundred vertices, segmented in
/// milliseconds. `twist` rotates ring i by i * twist so that meshes of the same size differ.
fn bulbs_off(rings: usize, around: usize, twist: f64) -> String {
    use std::f64::consts::PI;
    let mut v = Vec::new();
    for i in 0..rings {
        let x = 6.0 * i as f64 / (rings - 1) as f64 - 3.0;
        let r = 0.3 + 0.7 * (PI * x / 2.0).sin().abs().max((PI * x / 6.0).cos() * 0.2);
        for j in 0..around {
            let t = 2.0 * PI * j as f64 / around as f64 + twist * i as f64;
            v.push([x, r * t.cos(), r * t.sin()]);
        }
    }
    let (left, right) = (v.len(), v.len() + 1);
    v.push([-3.1, 0.0, 0.0]);
    v.push([3.1, 0.0, 0.0]);
    let mut f = Vec::new();
    for i in 0..rings - 1 {
        for j in 0..around {
            let a = i * around + j;
            let b = i * around + (j + 1) % around;
            f.push([a, b, b + around]);
            f.push([a, b + around, a + around]);
        }
    }
    for j in 0..around {
        f.push([left, (j + 1) % around, j]);
        let last = (rings - 1) * around;
        f.push([right, last + j, last + (j + 1) % around]);
    }
    let mut s = format!("OFF\n{} {} 0\n", v.len(), f.len());
    for p in &v {
        s.push_str(&format!("{} {} {}\n", p[0], p[1], p[2]));
    }
    for t in &f {
        s.push_str(&format!("3 {} {} {}\n", t[0], t[1], t[2]));
    }
    s
}

/// `count` meshes named mesh_00.off … in `dir` (the last two in the subfolder more/).
fn write_meshes(dir: &Path, count: usize) -> Vec<String> {
    std::fs::create_dir_all(dir.join("more")).unwrap();
    (0..count)
        .map(|i| {
            let name = if i + 2 >= count {
                format!("more/mesh_{i:02}.off")
            } else {
                format!("mesh_{i:02}.off")
            };
            let text = bulbs_off(16 + i % 5, 10 + i % 3, 0.01 * i as f64);
            std::fs::write(dir.join(&name), text).unwrap();
            name
        })
        .collect()
}

fn batch_json(out: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("batch.json")).unwrap()).unwrap()
}

/// batch.json's rows by mesh name: (status, error).
fn statuses(out: &Path) -> Vec<(String, String, String)> {
    batch_json(out)["meshes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| {
            (
                m["mesh"].as_str().unwrap().to_string(),
                m["status"].as_str().unwrap().to_string(),
                m["error"].as_str().unwrap_or("").to_string(),
            )
        })
        .collect()
}

fn count(out: &Path, status: &str) -> usize {
    statuses(out).iter().filter(|(_, s, _)| s == status).count()
}

fn summary_times(out: &Path, names: &[String]) -> Vec<SystemTime> {
    names
        .iter()
        .map(|n| {
            let folder = out.join(Path::new(n).with_extension(""));
            std::fs::metadata(folder.join("summary.json"))
                .unwrap()
                .modified()
                .unwrap()
        })
        .collect()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn a_folder_with_a_broken_mesh_finishes_the_others_and_a_second_run_skips_them() {
    let dir = scratch("batch-resume");
    let input = dir.join("meshes");
    let names = write_meshes(&input, 19);
    std::fs::write(input.join("broken.off"), "OFF\n4 2 0\n0 0 0\n1 0 0\n").unwrap();
    std::fs::write(input.join("notes.txt"), "not a mesh").unwrap();
    // The results inside the input folder: a second run must not take them for inputs.
    let out = input.join("results");
    let args = [
        "batch",
        "meshes",
        "-o",
        "meshes/results",
        "--jobs",
        "2",
        "-k",
        "2",
    ];

    let first = gcfseg(&args, &dir);
    assert_eq!(first.status.code(), Some(1), "{}", stderr(&first));
    let err = stderr(&first);
    let errors: Vec<&str> = err.lines().filter(|l| l.contains("error")).collect();
    assert_eq!(errors.len(), 2, "{err}");
    assert!(
        errors[0].starts_with("gcfseg: error: broken.off: "),
        "{err}"
    );
    assert!(
        errors[1].starts_with("gcfseg: error: 1 of 20 meshes failed"),
        "{err}"
    );
    assert_eq!(count(&out, "segmented"), 19);
    assert_eq!(count(&out, "failed"), 1);
    let rows = statuses(&out);
    let broken = rows.iter().find(|(m, _, _)| m == "broken.off").unwrap();
    assert_eq!(broken.1, "failed");
    assert!(!broken.2.is_empty());
    for n in &names {
        let folder = out.join(Path::new(n).with_extension(""));
        assert_eq!(read_labels(&folder.join("labels.seg")).len(), {
            let off = std::fs::read_to_string(input.join(n)).unwrap();
            off.lines()
                .nth(1)
                .unwrap()
                .split_whitespace()
                .nth(1)
                .unwrap()
                .parse::<usize>()
                .unwrap()
        });
        let s: Value =
            serde_json::from_str(&std::fs::read_to_string(folder.join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(s["segments"]["count"], 2, "{n}");
    }
    assert!(!out.join("broken").join("summary.json").exists());

    // batch.csv: a header and a row per mesh, in name order.
    let csv = std::fs::read_to_string(out.join("batch.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "mesh,vertices,segments,seconds,status,error");
    assert_eq!(lines.len(), 21);
    assert!(lines[1].starts_with("broken.off,,,"), "{csv}");
    assert!(lines[1].contains(",failed,"), "{csv}");
    let row = lines
        .iter()
        .find(|l| l.starts_with("mesh_00.off,"))
        .unwrap();
    let cells: Vec<&str> = row.split(',').collect();
    assert_eq!(cells[2], "2");
    assert_eq!(cells[4], "segmented");
    assert_eq!(cells[5], "");
    assert!(lines.iter().any(|l| l.starts_with("more/mesh_18.off,")));

    // Second run: the 19 are skipped (their summary.json untouched), the broken one fails again.
    let before = summary_times(&out, &names);
    let second = gcfseg(&args, &dir);
    assert_eq!(second.status.code(), Some(1), "{}", stderr(&second));
    assert_eq!(count(&out, "skipped"), 19);
    assert_eq!(count(&out, "failed"), 1);
    assert_eq!(summary_times(&out, &names), before);
    let j = batch_json(&out);
    assert_eq!(j["meshes_total"], 20, "{j}");
    // A skipped row still has what the earlier run found.
    let skipped = &j["meshes"].as_array().unwrap()[1];
    assert_eq!(skipped["segments"], 2, "{j}");
    assert!(skipped["vertices"].as_u64().unwrap() > 100, "{j}");

    // An interrupted mesh (no summary.json) and the repaired broken one are done next time,
    // nothing else; then every mesh is finished and the exit status is 0.
    std::fs::remove_file(out.join("mesh_03/summary.json")).unwrap();
    std::fs::write(input.join("broken.off"), bulbs_off(12, 8, 0.0)).unwrap();
    let third = gcfseg(&args, &dir);
    ok(&third);
    let redone: Vec<String> = statuses(&out)
        .into_iter()
        .filter(|(_, s, _)| s == "segmented")
        .map(|(m, _, _)| m)
        .collect();
    assert_eq!(redone, ["broken.off", "mesh_03.off"]);
    assert_eq!(count(&out, "skipped"), 18);

    // --force redoes every mesh.
    let mut forced = args.to_vec();
    forced.push("--force");
    ok(&gcfseg(&forced, &dir));
    assert_eq!(count(&out, "segmented"), 20);
    assert!(
        summary_times(&out, &names)
            .iter()
            .zip(&before)
            .all(|(a, b)| a > b)
    );
}

fn labels_of(out: &Path, names: &[String]) -> Vec<Vec<u32>> {
    names
        .iter()
        .map(|n| read_labels(&out.join(Path::new(n).with_extension("")).join("labels.seg")))
        .collect()
}

#[test]
fn labels_do_not_depend_on_jobs_or_threads_and_equal_segment() {
    let dir = scratch("batch-threads");
    let input = dir.join("in");
    let names = write_meshes(&input, 4);
    let gcf = ["--method", "gcf", "-k", "3", "--iterations", "20", "-q"];
    let run = |out: &str, jobs: &str, threads: &str| -> Vec<Vec<u32>> {
        let mut args = vec![
            "batch",
            "in",
            "-o",
            out,
            "--jobs",
            jobs,
            "--threads",
            threads,
        ];
        args.extend(gcf);
        let o = gcfseg(&args, &dir);
        assert_eq!(ok(&o), "", "--quiet prints nothing on stdout");
        assert_eq!(
            batch_json(&dir.join(out))["jobs"].as_u64().unwrap(),
            jobs.parse::<u64>().unwrap()
        );
        labels_of(&dir.join(out), &names)
    };
    let one = run("one", "1", "1");
    assert_eq!(
        batch_json(&dir.join("one"))["threads_per_mesh"],
        1,
        "--threads is the budget of the whole batch"
    );
    let shared = run("shared", "2", "4");
    assert_eq!(batch_json(&dir.join("shared"))["threads_per_mesh"], 2);
    let wide = run("wide", "1", "3");
    assert_eq!(one, shared);
    assert_eq!(one, wide);
    // The same labels as `segment` on each mesh.
    let mut args = vec!["segment", "in/mesh_00.off", "-o", "single"];
    args.extend(gcf);
    ok(&gcfseg(&args, &dir));
    assert_eq!(read_labels(&dir.join("single/labels.seg")), one[0]);
    assert!(one[0].contains(&2));
}

#[test]
fn export_segments_goes_into_each_mesh_folder() {
    let dir = scratch("batch-export");
    let names = write_meshes(&dir.join("in"), 3);
    ok(&gcfseg(
        &[
            "batch",
            "in",
            "-o",
            "out",
            "-k",
            "2",
            "--export-segments",
            "parts",
            "-q",
        ],
        &dir,
    ));
    for n in &names {
        let parts: PathBuf = dir
            .join("out")
            .join(Path::new(n).with_extension(""))
            .join("parts");
        assert!(parts.join("segment_0.ply").is_file(), "{}", parts.display());
        assert!(parts.join("segment_1.ply").is_file());
        assert!(parts.join("boundaries.obj").is_file());
    }
}

#[test]
fn bad_batches_fail_with_one_line() {
    let dir = scratch("batch-bad");
    std::fs::create_dir_all(dir.join("empty")).unwrap();
    std::fs::write(dir.join("file.off"), bulbs_off(10, 8, 0.0)).unwrap();
    support::fails(
        &["batch", "nowhere", "-o", "out"],
        &dir,
        1,
        "nowhere: not a folder",
    );
    support::fails(&["batch", "file.off", "-o", "out"], &dir, 1, "not a folder");
    support::fails(&["batch", "empty", "-o", "out"], &dir, 1, "no mesh");
    support::fails(&["batch", "empty"], &dir, 2, "--out");
    support::fails(
        &["batch", "empty", "-o", "out", "--jobs", "many"],
        &dir,
        2,
        "--jobs",
    );
    // A parameter every mesh rejects: each mesh's row says so, the exit status is 2.
    std::fs::create_dir_all(dir.join("one")).unwrap();
    std::fs::write(dir.join("one/a.off"), bulbs_off(10, 8, 0.0)).unwrap();
    let o = gcfseg(
        &[
            "batch", "one", "-o", "out", "--method", "fiedler", "--window", "2",
        ],
        &dir,
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let rows = statuses(&dir.join("out"));
    assert_eq!(rows[0].1, "failed");
    assert!(rows[0].2.contains("window"), "{rows:?}");
}
