//! The `gcfseg` program end to end: what `segment` writes (golden labels against the core API,
//! the PLY's properties, the pictures), what `info` reports on the edge cases, and the one-line
//! errors with a non-zero exit for bad input.

mod support;
use support::{fails, gcfseg, ok, read_labels, scratch, summary};

use gcfseg::gcf::metric::compute_gcf_metric;
use gcfseg::gcf::segmentation::{GcfParams, gcf_segment};
use gcfseg::{FiedlerParams, Progress, SpectrumCache, Weights, fiedler_segment, refine_segment};
use gcfseg_cli::app::{core_mesh, outputs};
use gcfseg_cli::io::{LoadedMesh, read_mesh};
use gcfseg_cli::{demo, palette};
use ply_rs_bw::parser::Parser;
use ply_rs_bw::ply::{DefaultElement, Property};
use std::path::{Path, PathBuf};

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

fn bunny() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../tests/data/bunny.off")
}

fn segment_with_core(loaded: &LoadedMesh, params: &FiedlerParams) -> gcfseg::Segmentation {
    let mesh = core_mesh(loaded).unwrap();
    fiedler_segment(
        &mesh,
        params,
        &mut SpectrumCache::default(),
        usize::MAX,
        &mut Progress::none(),
    )
    .unwrap()
}

fn default_loaded() -> LoadedMesh {
    let (positions, triangles) = demo::default_mesh();
    LoadedMesh {
        file_vertices: positions.len(),
        file_faces: triangles.len(),
        positions,
        triangles,
        format: gcfseg_cli::io::Format::Ply,
        binary: true,
        polygons_triangulated: 0,
        faces_skipped: 0,
    }
}

fn decode_png(path: &Path) -> (u32, u32, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

/// How many pixels show each segment's colour (its palette colour under some shading).
fn pixels_per_segment(rgb: &[u8], segments: u32) -> Vec<usize> {
    let mut count = vec![0usize; segments as usize];
    for px in rgb.chunks(3) {
        for s in 0..segments {
            let c = palette::colour(s).map(|x| x as f64);
            let shade = (px[0] as f64 + px[1] as f64 + px[2] as f64) / (c[0] + c[1] + c[2]);
            if !(0.25..=1.01).contains(&shade) {
                continue;
            }
            if (0..3).all(|k| (px[k] as f64 - shade * c[k]).abs() <= 3.0) {
                count[s as usize] += 1;
                break;
            }
        }
    }
    count
}

#[test]
fn default_mesh_run_writes_everything_and_matches_the_core() {
    let dir = scratch("default");
    // The default command: the GCF method with the automatic count.
    let stdout = ok(&gcfseg(&["segment"], &dir));
    assert!(stdout.contains("segments: 5"), "{stdout}");
    let out = dir.join("out");
    for f in [
        outputs::PLY,
        outputs::FACE_LABELS,
        outputs::VERTEX_LABELS,
        outputs::PICTURE,
        outputs::SUMMARY,
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    // A GCF segmentation has no Fiedler profile.
    assert!(!out.join(outputs::PROFILE).exists());
    // Golden: the labels the CLI wrote are those of the core API on the same mesh.
    let loaded = default_loaded();
    let mesh = core_mesh(&loaded).unwrap();
    let params = GcfParams::default();
    assert_eq!(params.k, 0);
    let metric =
        compute_gcf_metric(&mesh, &params.metric, usize::MAX, &mut Progress::none()).unwrap();
    let seg = gcf_segment(&mesh, &metric, &params, usize::MAX, &mut Progress::none()).unwrap();
    assert_eq!(
        read_labels(&out.join(outputs::FACE_LABELS)),
        seg.face_labels
    );
    assert_eq!(
        read_labels(&out.join(outputs::VERTEX_LABELS)),
        seg.vertex_labels
    );
    // Three spheres and the two necks between their concave creases (the minima rule).
    assert_eq!(seg.count, 5);

    let s = summary(&out);
    assert_eq!(s["segments"]["count"], 5);
    assert_eq!(s["method"], "gcf");
    assert_eq!(s["input"]["name"], "built-in beads");
    assert_eq!(s["parameters"]["k"], 0);
    assert_eq!(s["gcf_components"]["list"][0]["automatic_k"], 5);
    let faces: Vec<usize> = s["segments"]["faces_per_segment"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_u64().unwrap() as usize)
        .collect();
    assert_eq!(faces.iter().sum::<usize>(), loaded.triangles.len());
    // The necks are small, the beads large: each neck under 3 % of the faces, each bead over 15 %.
    let mut sorted = faces.clone();
    sorted.sort_unstable();
    let total = loaded.triangles.len() as f64;
    assert!(sorted[1] as f64 / total < 0.03, "{faces:?}");
    assert!(sorted[2] as f64 / total > 0.15, "{faces:?}");
    for stage in ["read", "mesh", "gcf-flow", "k-means", "render", "total"] {
        assert!(
            s["timings_seconds"][stage].as_f64().is_some(),
            "timing {stage} missing: {}",
            s["timings_seconds"]
        );
    }

    // The picture: 2 × 2 views of 480 pixels, a title bar and a two-row legend; every segment
    // shows up in its own colour.
    let (w, h, rgb) = decode_png(&out.join(outputs::PICTURE));
    assert_eq!((w, h), (960, 44 + 960 + 16 + 2 * 26));
    let per_segment = pixels_per_segment(&rgb, 5);
    assert!(per_segment.iter().all(|&c| c > 500), "{per_segment:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn fiedler_default_mesh_run_writes_the_profile_and_matches_the_core() {
    let dir = scratch("default-fiedler");
    let stdout = ok(&gcfseg(&["segment", "--method", "fiedler"], &dir));
    assert!(stdout.contains("segments: 3"), "{stdout}");
    let out = dir.join("out");
    for f in [
        outputs::PLY,
        outputs::FACE_LABELS,
        outputs::VERTEX_LABELS,
        outputs::PICTURE,
        outputs::PROFILE,
        outputs::SUMMARY,
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let loaded = default_loaded();
    let seg = segment_with_core(&loaded, &FiedlerParams::default());
    assert_eq!(
        read_labels(&out.join(outputs::FACE_LABELS)),
        seg.face_labels
    );
    assert_eq!(
        read_labels(&out.join(outputs::VERTEX_LABELS)),
        seg.vertex_labels
    );
    assert_eq!(seg.count, 3);

    let s = summary(&out);
    assert_eq!(s["segments"]["count"], 3);
    assert_eq!(s["parameters"]["k"], 3);
    assert_eq!(s["parameters"]["weights"], "unit");
    for stage in ["read", "mesh", "laplacian", "render", "plot", "total"] {
        assert!(
            s["timings_seconds"][stage].as_f64().is_some(),
            "timing {stage} missing: {}",
            s["timings_seconds"]
        );
    }

    // The picture: 2 × 2 views of 480 pixels, a title bar and a one-row legend; every segment
    // shows up in its own colour.
    let (w, h, rgb) = decode_png(&out.join(outputs::PICTURE));
    assert_eq!((w, h), (960, 44 + 960 + 16 + 26));
    let per_segment = pixels_per_segment(&rgb, 3);
    assert!(per_segment.iter().all(|&c| c > 2000), "{per_segment:?}");
    let (w, h, rgb) = decode_png(&out.join(outputs::PROFILE));
    assert_eq!((w, h), (1100, 1000));
    assert!(pixels_per_segment(&rgb, 3).iter().all(|&c| c > 100));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn ply_output_carries_colours_and_labels_meshlab_reads() {
    let dir = scratch("ply");
    ok(&gcfseg(
        &[
            "segment",
            "--method",
            "fiedler",
            bunny().to_str().unwrap(),
            "-k",
            "4",
            "--out",
            "o",
            "-q",
        ],
        &dir,
    ));
    let loaded = read_mesh(&bunny()).unwrap();
    let seg = segment_with_core(
        &loaded,
        &FiedlerParams {
            k: 4,
            ..FiedlerParams::default()
        },
    );
    let face_labels = read_labels(&dir.join("o").join(outputs::FACE_LABELS));
    assert_eq!(face_labels, seg.face_labels);

    let bytes = std::fs::read(dir.join("o").join(outputs::PLY)).unwrap();
    let header_end = bytes.windows(10).position(|w| w == b"end_header").unwrap();
    let header = std::str::from_utf8(&bytes[..header_end]).unwrap();
    assert!(header.contains("format binary_little_endian 1.0"));
    for element in ["vertex", "face"] {
        let block = header.split(&format!("element {element}")).nth(1).unwrap();
        for p in [
            "uchar red",
            "uchar green",
            "uchar blue",
            "float quality",
            "int segment",
        ] {
            assert!(block.contains(&format!("property {p}")), "{element}: {p}");
        }
    }
    let ply = Parser::<DefaultElement>::new()
        .read_ply(&mut std::io::Cursor::new(&bytes))
        .unwrap();
    let faces = &ply.payload["face"];
    let vertices = &ply.payload["vertex"];
    assert_eq!(faces.len(), loaded.triangles.len());
    assert_eq!(vertices.len(), loaded.positions.len());
    for (f, face) in faces.iter().enumerate() {
        let l = seg.face_labels[f];
        assert_eq!(face["quality"], Property::Float(l as f32));
        assert_eq!(face["segment"], Property::Int(l as i32));
        let c = palette::colour(l);
        assert_eq!(
            [&face["red"], &face["green"], &face["blue"]],
            [
                &Property::UChar(c[0]),
                &Property::UChar(c[1]),
                &Property::UChar(c[2])
            ]
        );
        let t = loaded.triangles[f].map(|v| v as i32).to_vec();
        assert_eq!(face["vertex_indices"], Property::ListInt(t));
    }
    for (v, vertex) in vertices.iter().enumerate() {
        assert_eq!(
            vertex["quality"],
            Property::Float(seg.vertex_labels[v] as f32)
        );
        assert_eq!(vertex["x"], Property::Float(loaded.positions[v][0] as f32));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn options_reach_the_core() {
    let dir = scratch("options");
    // Cotangent weights, the other filter, split into connected pieces, on the moebius strip.
    ok(&gcfseg(
        &[
            "segment",
            "--method",
            "fiedler",
            data("moebius.obj").to_str().unwrap(),
            "-k",
            "2",
            "--weights",
            "cotangent",
            "--filter",
            "average-then-absolute",
            "--window",
            "0.1",
            "--split-connected",
            "-q",
        ],
        &dir,
    ));
    let loaded = read_mesh(&data("moebius.obj")).unwrap();
    let params = FiedlerParams {
        k: 2,
        window: 0.1,
        weights: Weights::Cotangent,
        filter: gcfseg::fiedler::profile::ProfileFilter::AverageThenAbsolute,
        split_connected: true,
        thresholds: None,
        refine_boundaries: true,
    };
    let seg = segment_with_core(&loaded, &params);
    let written = read_labels(&dir.join("out").join(outputs::FACE_LABELS));
    assert_eq!(written.len(), 448);
    assert_eq!(written, seg.face_labels);
    let s = summary(&dir.join("out"));
    assert_eq!(s["parameters"]["weights"], "cotangent");
    assert_eq!(s["parameters"]["split_connected"], true);
    assert_eq!(s["input"]["polygons_triangulated"], 224);

    // The interactive mode: the thresholds of a first run give the same labels again.
    ok(&gcfseg(
        &["segment", "--method", "fiedler", "-q", "--out", "a"],
        &dir,
    ));
    let s = summary(&dir.join("a"));
    let t: Vec<String> = s["components"]["list"][0]["thresholds"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| format!("{:e}", v.as_f64().unwrap()))
        .collect();
    let arg = format!("--thresholds={}", t.join(","));
    ok(&gcfseg(
        &["segment", "--method", "fiedler", "-q", "--out", "b", &arg],
        &dir,
    ));
    assert_eq!(
        read_labels(&dir.join("a").join(outputs::FACE_LABELS)),
        read_labels(&dir.join("b").join(outputs::FACE_LABELS))
    );
    assert_eq!(
        summary(&dir.join("b"))["parameters"]["k"],
        serde_json::Value::Null
    );

    // Refinement: k = 2, then the first segment cut in two, as the core does it.
    ok(&gcfseg(
        &[
            "segment",
            "--method",
            "fiedler",
            "-q",
            "-k",
            "2",
            "--refine",
            "0",
            "--refine-k",
            "2",
            "--out",
            "r",
        ],
        &dir,
    ));
    let loaded = default_loaded();
    let mesh = core_mesh(&loaded).unwrap();
    let two = FiedlerParams {
        k: 2,
        ..FiedlerParams::default()
    };
    let first = segment_with_core(&loaded, &two);
    let refined =
        refine_segment(&mesh, &first, 0, &two, usize::MAX, &mut Progress::none()).unwrap();
    assert_eq!(refined.count, 3);
    assert_eq!(
        read_labels(&dir.join("r").join(outputs::FACE_LABELS)),
        refined.face_labels
    );
    assert!(dir.join("r").join(outputs::REFINED_PROFILE).is_file());
    assert_eq!(summary(&dir.join("r"))["segments"]["count"], 3);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn every_format_segments_and_stl_corners_merge() {
    let dir = scratch("formats");
    for (name, faces) in [
        ("stl_box_ascii.stl", 12),
        ("stl_box_binary.stl", 12),
        ("moebius.obj", 448),
        ("mesh-indices.ply", 934),
        ("hourglass_ico.obj", 40),
    ] {
        let path = data(name);
        let out = dir.join(name);
        ok(&gcfseg(
            &[
                "segment",
                "--method",
                "fiedler",
                path.to_str().unwrap(),
                "-k",
                "1",
                "-q",
                "--out",
                out.to_str().unwrap(),
            ],
            &dir,
        ));
        let labels = read_labels(&out.join(outputs::FACE_LABELS));
        assert_eq!(labels.len(), faces, "{name}");
        let seg = segment_with_core(
            &read_mesh(&path).unwrap(),
            &FiedlerParams {
                k: 1,
                ..FiedlerParams::default()
            },
        );
        assert_eq!(labels, seg.face_labels, "{name}");
        // The written PLY reads back as the same mesh.
        let back = read_mesh(&out.join(outputs::PLY)).unwrap();
        let original = read_mesh(&path).unwrap();
        assert_eq!(back.triangles, original.triangles, "{name}");
        assert_eq!(back.positions.len(), original.positions.len(), "{name}");
    }
    // 934 separate triangles: one segment each with k = 1.
    let s = summary(&dir.join("mesh-indices.ply"));
    assert_eq!(s["segments"]["count"], 934);
    assert_eq!(s["components"]["count"], 934);
    let (_, _, rgb) = decode_png(&dir.join("mesh-indices.ply").join(outputs::PICTURE));
    assert!(
        pixels_per_segment(&rgb, 12)
            .iter()
            .filter(|&&c| c > 0)
            .count()
            > 1
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `gcfseg info` as key → value.
fn info(path: &Path) -> std::collections::HashMap<String, String> {
    let dir = std::env::temp_dir();
    ok(&gcfseg(&["info", path.to_str().unwrap()], &dir))
        .lines()
        .filter_map(|l| l.split_once(": "))
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
}

#[test]
fn info_reports_the_edge_cases() {
    let expect = |name: &str, pairs: &[(&str, &str)]| {
        let got = info(&data(name));
        for (k, v) in pairs {
            assert_eq!(
                got.get(*k).map(String::as_str),
                Some(*v),
                "{name}: {k} in {got:?}"
            );
        }
    };
    for stl in ["stl_box_ascii.stl", "stl_box_binary.stl"] {
        expect(
            stl,
            &[
                ("vertices", "8"),
                ("faces", "12"),
                ("edges", "18"),
                ("components", "1"),
                ("boundary edges", "0"),
                ("non-manifold edges", "0"),
                ("STL corners merged", "36 corners into 8 vertices"),
                ("surface area", "600"),
            ],
        );
    }
    expect(
        "moebius.obj",
        &[
            ("vertices", "280"),
            ("faces", "448"),
            ("components", "1"),
            ("boundary edges", "112"),
            ("polygons triangulated", "224 of 224 faces in the file"),
        ],
    );
    expect(
        "mesh-indices.ply",
        &[
            ("format", "PLY (binary)"),
            ("vertices", "2802"),
            ("faces", "934"),
            ("components", "934"),
            ("boundary edges", "2802"),
            ("non-manifold vertices", "0"),
        ],
    );
    expect(
        "fan3.obj",
        &[
            ("vertices", "5"),
            ("faces", "3"),
            ("components", "1"),
            ("boundary edges", "6"),
            ("non-manifold edges", "1"),
        ],
    );
    expect(
        "hourglass_ico.obj",
        &[
            ("vertices", "23"),
            ("faces", "40"),
            ("components", "1"),
            ("non-manifold vertices", "1"),
        ],
    );
    // --json carries the same numbers.
    let out = ok(&gcfseg(
        &[
            "info",
            "--json",
            data("stl_box_binary.stl").to_str().unwrap(),
        ],
        &std::env::temp_dir(),
    ));
    let j: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(
        (j["vertices"].as_u64(), j["faces"].as_u64()),
        (Some(8), Some(12))
    );
    assert_eq!(j["file_vertices"], 36);
}

#[test]
fn bad_input_fails_with_one_line() {
    let dir = scratch("bad");
    let w = |name: &str, text: &str| {
        std::fs::write(dir.join(name), text).unwrap();
    };
    w("broken.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n");
    w("points.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n");
    w("nan.off", "OFF\n3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n");
    w("notes.txt", "hello");
    w("garbage.ply", "not a ply");
    w("index.obj", "v 0 0 0\nv 1 0 0\nf 1 2 3\n");
    for cmd in ["info", "segment"] {
        fails(&[cmd, "missing.off"], &dir, 1, "missing.off: no such file");
        fails(&[cmd, "notes.txt"], &dir, 1, "unsupported format '.txt'");
        fails(
            &[cmd, "broken.off"],
            &dir,
            1,
            "ends after 2 of the 3 vertices",
        );
        fails(&[cmd, "points.off"], &dir, 1, "no triangles");
        fails(&[cmd, "nan.off"], &dir, 1, "non-finite coordinate");
        fails(&[cmd, "garbage.ply"], &dir, 1, "not a PLY file");
        fails(&[cmd, "index.obj"], &dir, 1, "index value out of range");
    }
    // (-k above what the mesh allows is best effort, not a failure.)
    fails(
        &["segment", "--method", "fiedler", "-k", "many"],
        &dir,
        2,
        "invalid value 'many'",
    );
    fails(
        &["segment", "--method", "fiedler", "--window", "1.5"],
        &dir,
        2,
        "window",
    );
    fails(
        &["segment", "--method", "fiedler", "--weights", "gcf2"],
        &dir,
        2,
        "possible values: unit, cotangent, gcf",
    );
    fails(
        &["segment", "--method", "fiedler", "--thresholds=0.2,0.1"],
        &dir,
        2,
        "strictly increasing",
    );
    fails(
        &["segment", "--method", "fiedler", "--thresholds", "100"],
        &dir,
        2,
        "leaves a band empty",
    );
    fails(
        &[
            "segment",
            "--method",
            "fiedler",
            "-k",
            "2",
            "--thresholds",
            "0",
        ],
        &dir,
        2,
        "cannot be used with",
    );
    fails(
        &["segment", "--method", "fiedler", "--refine", "7"],
        &dir,
        2,
        "segment 7 does not exist",
    );
    fails(
        &["segment", "--method", "fiedler", "--memory-limit", "lots"],
        &dir,
        2,
        "not a size",
    );
    fails(
        &["segment", "--method", "fiedler", "--memory-limit", "64K"],
        &dir,
        1,
        "memory limit",
    );
    fails(
        &["segment", "--method", "gcf", "--thresholds", "0"],
        &dir,
        2,
        "needs --method fiedler",
    );
    fails(
        &["segment", "--method", "fiedler", "--no-such-option"],
        &dir,
        2,
        "--no-such-option",
    );
    fails(&["info"], &dir, 2, "<INPUT>");
    // An input inside the output folder, named like the output PLY, is not overwritten.
    std::fs::create_dir_all(dir.join("o")).unwrap();
    std::fs::write(
        dir.join("o").join("segmented.ply"),
        std::fs::read(data("mesh-indices.ply")).unwrap(),
    )
    .unwrap();
    fails(
        &[
            "segment",
            "--method",
            "fiedler",
            "o/segmented.ply",
            "--out",
            "o",
        ],
        &dir,
        2,
        "would be overwritten",
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The warnings of a run: stderr's `gcfseg: warning: ` lines, without the prefix.
fn warning_lines(out: &std::process::Output) -> Vec<String> {
    String::from_utf8_lossy(&out.stderr)
        .lines()
        .filter_map(|l| l.strip_prefix("gcfseg: warning: ").map(str::to_owned))
        .collect()
}

fn summary_warnings(dir: &Path) -> Vec<String> {
    summary(dir)["warnings"]
        .as_array()
        .expect("summary.json has a warnings list")
        .iter()
        .map(|w| w.as_str().unwrap().to_owned())
        .collect()
}

#[test]
fn a_k_above_what_the_mesh_allows_is_clamped_with_a_warning() {
    let dir = scratch("clamped");
    let mesh = data("hourglass_ico.obj");
    let m = mesh.to_str().unwrap();
    // Best effort: exit 0, the segmentation with the most segments the mesh allows, and the
    // warning on stderr (with --quiet too) and in summary.json.
    for method in ["fiedler", "gcf"] {
        let out_dir = dir.join(method);
        let o = out_dir.to_str().unwrap();
        let mut args = vec![
            "segment", m, "-k", "500", "--method", method, "-q", "--out", o,
        ];
        if method == "gcf" {
            args.extend(["--mode", "exact", "--iterations", "2"]);
        }
        let run = gcfseg(&args, &dir);
        let stdout = ok(&run);
        assert!(stdout.is_empty(), "--quiet printed {stdout}");
        let warnings = warning_lines(&run);
        assert_eq!(warnings.len(), 1, "{method}: {:?}", run);
        assert!(
            warnings[0].contains("k = 500 is more than the mesh allows"),
            "{method}: {warnings:?}"
        );
        assert_eq!(summary_warnings(&out_dir), warnings, "{method}");
        let count = summary(&out_dir)["segments"]["count"].as_u64().unwrap();
        assert!((2..500).contains(&count), "{method}: {count} segments");
        assert!(
            warnings[0].ends_with(&format!("segmented with k = {count}")),
            "{method}: {warnings:?}"
        );
    }
    // A refinement asked for too many segments: its warning, after the segmentation's (none).
    let out_dir = dir.join("refine");
    let o = out_dir.to_str().unwrap();
    let run = gcfseg(
        &[
            "segment",
            "--method",
            "fiedler",
            m,
            "-k",
            "2",
            "--refine",
            "0",
            "--refine-k",
            "500",
            "--out",
            o,
        ],
        &dir,
    );
    ok(&run);
    let warnings = warning_lines(&run);
    assert_eq!(warnings.len(), 1, "{run:?}");
    assert!(
        warnings[0].starts_with("refining segment 0: k = 500 is more than the mesh allows"),
        "{warnings:?}"
    );
    assert_eq!(summary_warnings(&out_dir), warnings);
    // A run that does as asked: no warning, an empty list.
    let out_dir = dir.join("normal");
    let run = gcfseg(
        &[
            "segment",
            "--method",
            "fiedler",
            m,
            "-k",
            "2",
            "--out",
            out_dir.to_str().unwrap(),
        ],
        &dir,
    );
    ok(&run);
    assert!(warning_lines(&run).is_empty(), "{run:?}");
    assert!(summary_warnings(&out_dir).is_empty());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn help_explains_every_option() {
    let out = ok(&gcfseg(&["segment", "--help"], &std::env::temp_dir()));
    for option in [
        "-k <K>",
        "--out <DIR>",
        "--method",
        "--window",
        "--weights",
        "--filter",
        "--thresholds",
        "--split-connected",
        "--refine <SEGMENT>",
        "--refine-k",
        "--memory-limit",
        "--up",
        "--quiet",
        "--metric",
        "--mode",
        "--landmarks <N>",
        "--iterations <N>",
        "--time-step <X>",
        "--sigma <X>",
        "--feature-weight <X>",
        "--threads <N>",
        "--export-segments <DIR>",
        "--export-format",
        "--homogenise[=<L>]",
    ] {
        assert!(out.contains(option), "{option} not in --help:\n{out}");
    }
    let top = ok(&gcfseg(&["--help"], &std::env::temp_dir()));
    assert!(top.contains("segment") && top.contains("info") && top.contains("distance"));
}

#[test]
fn export_segments_writes_one_mesh_per_segment_and_the_cut_curves() {
    let dir = scratch("export");
    ok(&gcfseg(
        &[
            "segment",
            "--method",
            "fiedler",
            "--quiet",
            "--export-segments",
            "parts",
            "--export-format",
            "obj",
        ],
        &dir,
    ));
    let loaded = default_loaded();
    let seg = segment_with_core(&loaded, &FiedlerParams::default());
    assert_eq!(seg.count, 3);
    // The parts, read back, hold every face of the input once, at its own position.
    let mut faces = Vec::new();
    for s in 0..seg.count {
        let part = read_mesh(&dir.join(format!("parts/segment_{s}.obj"))).unwrap();
        for t in &part.triangles {
            faces.push(t.map(|v| part.positions[v as usize].map(|c| c as f32)));
        }
        assert_eq!(
            part.triangles.len(),
            seg.face_labels.iter().filter(|&&l| l as usize == s).count()
        );
    }
    let mut expected: Vec<_> = loaded
        .triangles
        .iter()
        .map(|t| t.map(|v| loaded.positions[v as usize].map(|c| c as f32)))
        .collect();
    let key = |t: &[[f32; 3]; 3]| t.map(|p| p.map(f32::to_bits));
    faces.sort_by_key(key);
    expected.sort_by_key(key);
    assert!(faces == expected);
    // Three beads in a row: two closed cuts, 0|1 and 1|2.
    let text = std::fs::read_to_string(dir.join("parts/boundaries.obj")).unwrap();
    let comments: Vec<&str> = text
        .lines()
        .filter(|l| l.starts_with("# segments"))
        .collect();
    assert_eq!(comments, ["# segments 0 1 closed", "# segments 1 2 closed"]);
    let lines: Vec<Vec<usize>> = text
        .lines()
        .filter(|l| l.starts_with("l "))
        .map(|l| l[2..].split(' ').map(|i| i.parse().unwrap()).collect())
        .collect();
    assert_eq!(lines.len(), 2);
    for l in &lines {
        assert_eq!(l.first(), l.last());
    }
    let n_v = text.lines().filter(|l| l.starts_with("v ")).count();
    assert_eq!(n_v, lines.iter().map(|l| l.len() - 1).sum::<usize>());
    // PLY, the default format.
    ok(&gcfseg(
        &[
            "segment",
            "--method",
            "fiedler",
            "--quiet",
            "--export-segments",
            "ply",
        ],
        &dir,
    ));
    for s in 0..3 {
        assert!(dir.join(format!("ply/segment_{s}.ply")).is_file());
    }
}

#[test]
fn quality_compares_a_labeling_with_a_ground_truth() {
    let dir = scratch("quality");
    let bunny = bunny();
    let b = bunny.to_str().unwrap();
    for (k, out) in [("0", "auto"), ("4", "four")] {
        ok(&gcfseg(
            &[
                "segment", "--method", "fiedler", b, "-k", k, "-q", "--out", out,
            ],
            &dir,
        ));
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("auto/summary.json")).unwrap())
            .unwrap();
    let c = &summary["components"]["list"][0];
    let auto_count = read_labels(&dir.join("auto/labels.seg"))
        .iter()
        .max()
        .map_or(0, |m| m + 1) as u64;
    assert_eq!(c["automatic_k"].as_u64(), Some(auto_count));
    assert!(
        c["peak_prominences"]
            .as_array()
            .is_some_and(|p| !p.is_empty())
    );

    let same = ok(&gcfseg(
        &[
            "quality",
            b,
            "four/labels.seg",
            "--ground-truth",
            "four/labels.seg",
            "--json",
        ],
        &dir,
    ));
    let j: serde_json::Value = serde_json::from_str(&same).unwrap();
    for key in [
        "rand_index_error",
        "hamming_distance",
        "gce",
        "lce",
        "cut_discrepancy",
    ] {
        assert_eq!(j[key].as_f64(), Some(0.0), "{key}");
    }
    let text = ok(&gcfseg(
        &[
            "quality",
            b,
            "auto/labels.seg",
            "--ground-truth",
            "four/labels.seg",
        ],
        &dir,
    ));
    assert!(text.contains("rand index error: "), "{text}");
    assert!(
        text.contains("segments: ") && text.contains("(ground truth: 4)"),
        "{text}"
    );

    std::fs::write(dir.join("short.seg"), "0\n1\n").unwrap();
    let bad = gcfseg(
        &[
            "quality",
            b,
            "short.seg",
            "--ground-truth",
            "four/labels.seg",
        ],
        &dir,
    );
    assert_eq!(bad.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&bad.stderr);
    assert!(stderr.contains("2 labels but the mesh has"), "{stderr}");
    std::fs::write(dir.join("word.seg"), "0\nx\n").unwrap();
    let bad = gcfseg(
        &[
            "quality",
            b,
            "word.seg",
            "--ground-truth",
            "four/labels.seg",
        ],
        &dir,
    );
    assert_eq!(bad.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("word.seg:2"));
}
