//! `gcfseg segment --method gcf`, `--weights gcf` and `gcfseg distance`: the files they write
//! equal what the core API gives on the same mesh and parameters, the summary carries the GCF
//! parameters, and bad GCF options fail with one line. The knight (502 vertices) in landmark
//! mode with few flow steps keeps every run well under a second.

mod support;
use support::{fails, gcfseg, ok, read_labels, scratch, summary};

use gcfseg::gcf::curvature_flow::FlowParams;
use gcfseg::gcf::metric::{MetricMode, MetricParams, compute_gcf_metric, gcf_distance};
use gcfseg::gcf::segmentation::{GcfParams, gcf_laplacian, gcf_segment};
use gcfseg::geometry::geodesic_distance::InitialMetric;
use gcfseg::{FiedlerParams, Progress, SpectrumCache, Weights, fiedler_segment, refine_segment};
use gcfseg_cli::app::{core_mesh, outputs};
use gcfseg_cli::io::read_mesh;
use gcfseg_cli::palette;
use ply_rs_bw::parser::Parser;
use ply_rs_bw::ply::{DefaultElement, Property};
use std::path::PathBuf;

fn knight() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../tests/data/decimated-knight.off")
}

fn knight_mesh() -> gcfseg::Mesh {
    core_mesh(&read_mesh(&knight()).unwrap()).unwrap()
}

/// The parameters the CLI's `FAST` arguments stand for.
fn fast_params(k: usize) -> GcfParams {
    GcfParams {
        metric: MetricParams {
            initial: InitialMetric::Heat,
            flow: FlowParams {
                iterations: 12,
                ..FlowParams::default()
            },
            mode: MetricMode::Landmark,
            landmarks: 24,
            threads: 0,
            flow_vertices: 0,
        },
        k,
        ..GcfParams::default()
    }
}

const FAST: [&str; 6] = [
    "--mode",
    "landmark",
    "--landmarks",
    "24",
    "--iterations",
    "12",
];

fn core_gcf(mesh: &gcfseg::Mesh, p: &GcfParams) -> gcfseg::Segmentation {
    let metric = compute_gcf_metric(mesh, &p.metric, usize::MAX, &mut Progress::none()).unwrap();
    gcf_segment(mesh, &metric, p, usize::MAX, &mut Progress::none()).unwrap()
}

#[test]
fn gcf_segment_writes_the_core_labels_and_a_gcf_summary() {
    let dir = scratch("segment");
    let k = knight();
    let mut args = vec!["segment", k.to_str().unwrap(), "--method", "gcf", "-k", "4"];
    args.extend(FAST);
    let stdout = ok(&gcfseg(&args, &dir));
    assert!(stdout.contains("segments: 4"), "{stdout}");
    let out = dir.join("out");
    let mesh = knight_mesh();
    let seg = core_gcf(&mesh, &fast_params(4));
    assert_eq!(
        read_labels(&out.join(outputs::FACE_LABELS)),
        seg.face_labels
    );
    assert_eq!(
        read_labels(&out.join(outputs::VERTEX_LABELS)),
        seg.vertex_labels
    );
    // No Fiedler profile for a GCF segmentation.
    assert!(!out.join(outputs::PROFILE).exists());
    assert!(out.join(outputs::PICTURE).is_file());
    let s = summary(&out);
    assert_eq!(s["method"], "gcf");
    let g = &s["parameters"]["gcf"];
    assert_eq!(g["metric"], "heat");
    assert_eq!(g["mode"], "landmark");
    assert_eq!(g["landmarks"], 24);
    assert_eq!(g["iterations"], 12);
    assert_eq!(g["time_step"], FlowParams::default().time_step);
    assert_eq!(s["parameters"]["k"], 4);
    assert_eq!(s["segments"]["count"], 4);
    let m = &s["gcf_metric"]["list"][0];
    assert_eq!(m["vertices"], 502);
    assert_eq!(m["exact"], false);
    assert_eq!(m["sources"], 24);
    assert_eq!(m["flow_steps"], 24 * 12);
    let timings = s["timings_seconds"].as_object().unwrap();
    for stage in [
        "read",
        "mesh",
        "gcf-flow",
        "k-means",
        "write_ply",
        "render",
        "total",
    ] {
        assert!(timings.contains_key(stage), "{stage} not in {timings:?}");
    }
    let files: Vec<&str> = s["outputs"]["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_str().unwrap())
        .collect();
    assert!(!files.contains(&outputs::PROFILE), "{files:?}");
    // The PLY: the same labels as face quality (what MeshLab reads).
    let ply = Parser::<DefaultElement>::new()
        .read_ply(&mut std::fs::File::open(out.join(outputs::PLY)).unwrap())
        .unwrap();
    let quality: Vec<u32> = ply.payload["face"]
        .iter()
        .map(|f| match f["quality"] {
            Property::Float(q) => q as u32,
            ref other => panic!("{other:?}"),
        })
        .collect();
    assert_eq!(quality, seg.face_labels);
    let comment = ply.header.comments.join(" ");
    assert!(comment.contains("GCF segmentation"), "{comment}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `-k 0` with the GCF method: the core's automatic k, and its evidence in summary.json.
#[test]
fn gcf_automatic_k_and_its_evidence_in_the_summary() {
    let dir = scratch("automatic");
    let k = knight();
    let mut args = vec!["segment", k.to_str().unwrap(), "--method", "gcf", "-k", "0"];
    args.extend(FAST);
    ok(&gcfseg(&args, &dir));
    let out = dir.join("out");
    let seg = core_gcf(&knight_mesh(), &fast_params(0));
    assert_eq!(
        read_labels(&out.join(outputs::FACE_LABELS)),
        seg.face_labels
    );
    let s = summary(&out);
    assert_eq!(s["parameters"]["k"], 0);
    assert!(s["components"].is_null());
    let g = &s["gcf_components"];
    assert_eq!(g["count"], 1);
    let c = &g["list"][0];
    let core = &seg.gcf_components[0];
    assert_eq!(c["vertices"], 502);
    assert_eq!(c["automatic_k"], core.automatic_k);
    assert_eq!(c["automatic_k"], seg.count);
    assert_eq!(c["eigengap_k"], core.eigengap_k);
    assert_eq!(c["k"], core.k);
    assert_eq!(s["segments"]["count"], seg.count);
    // The merge's evidence: every boundary of the over-segmentation, merged or kept.
    let b = &g["boundaries"];
    assert_eq!(b["count"], seg.merged_boundaries.len());
    let merged = seg.merged_boundaries.iter().filter(|x| x.merged).count();
    // (A cluster that labels no face is dropped after the merge.)
    assert!(
        merged > 0 && merged + seg.count <= core.k,
        "{merged} {}",
        core.k
    );
    for (j, x) in seg.merged_boundaries.iter().take(50).enumerate() {
        assert_eq!(b["list"][j]["merged"], x.merged);
        assert_eq!(b["list"][j]["segments"][0], x.a);
        assert_eq!(b["list"][j]["segments"][1], x.b);
    }
    let ev: Vec<f64> = c["eigenvalues"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    // (serde_json's parser may be off in the last bit.)
    assert_eq!(ev.len(), core.eigenvalues.len());
    for (a, b) in ev.iter().zip(&core.eigenvalues) {
        assert!(
            (a - b).abs() <= 1e-15 * b.abs().max(1e-300),
            "{ev:?} {:?}",
            core.eigenvalues
        );
    }
    let gaps = c["eigengaps"].as_array().unwrap();
    assert_eq!(gaps.len(), ev.len());
    // The chosen k has the largest gap among 2..=10.
    let best = (2..=10)
        .map(|k| gaps[k - 1].as_f64().unwrap())
        .fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(gaps[core.eigengap_k - 1].as_f64().unwrap(), best);
    assert!(g["eigengap_k_rule"].as_str().unwrap().contains("logit"));
    assert!(g["automatic_k_rule"].as_str().unwrap().contains("concav"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Command-line options and the change they make to the core's parameters.
type OptionCase<'a> = (Vec<&'a str>, Box<dyn Fn(&mut GcfParams)>);

#[test]
fn gcf_options_reach_the_core() {
    let dir = scratch("options");
    let k = knight();
    let base = |p: &mut GcfParams| p.metric.flow.iterations = 6;
    let cases: Vec<OptionCase> = vec![
        (
            vec!["--metric", "dijkstra", "--sigma", "0.05"],
            Box::new(|p: &mut GcfParams| {
                p.metric.initial = InitialMetric::Dijkstra;
                p.sigma = 0.05;
            }),
        ),
        (
            vec![
                "--metric",
                "euclidean",
                "--time-step",
                "0.02",
                "--split-connected",
            ],
            Box::new(|p: &mut GcfParams| {
                p.metric.initial = InitialMetric::Euclidean;
                p.metric.flow.time_step = 0.02;
                p.split_connected = true;
            }),
        ),
        (
            vec![
                "--metric",
                "gps",
                "--feature-weight",
                "1",
                "--tolerance",
                "1e-4",
            ],
            Box::new(|p: &mut GcfParams| {
                p.metric.initial = InitialMetric::Gps;
                p.metric.flow.feature_weight = 1.0;
                p.metric.flow.tolerance = 1e-4;
            }),
        ),
        (
            vec!["--iterations", "2", "--mode", "exact", "--threads", "1"],
            Box::new(|p: &mut GcfParams| {
                p.metric.mode = MetricMode::Exact;
                p.metric.flow.iterations = 2;
            }),
        ),
    ];
    let mesh = knight_mesh();
    for (i, (extra, change)) in cases.iter().enumerate() {
        let out = format!("o{i}");
        let mut args = vec![
            "segment",
            k.to_str().unwrap(),
            "--method",
            "gcf",
            "-k",
            "3",
            "-q",
            "--out",
            &out,
        ];
        args.extend(["--landmarks", "24"]);
        if !extra.contains(&"--mode") {
            args.extend(["--mode", "landmark"]);
        }
        if !extra.contains(&"--iterations") {
            args.extend(["--iterations", "6"]);
        }
        args.extend(extra.iter().copied());
        ok(&gcfseg(&args, &dir));
        let mut p = fast_params(3);
        base(&mut p);
        change(&mut p);
        let seg = core_gcf(&mesh, &p);
        assert_eq!(
            read_labels(&dir.join(&out).join(outputs::FACE_LABELS)),
            seg.face_labels,
            "{extra:?}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn gcf_then_refine_and_fiedler_on_gcf_weights_match_the_core() {
    let dir = scratch("refine");
    let k = knight();
    let mesh = knight_mesh();
    // A GCF segmentation, segment 1 cut again by its Fiedler vector.
    let mut args = vec![
        "segment",
        k.to_str().unwrap(),
        "--method",
        "gcf",
        "-k",
        "3",
        "--refine",
        "1",
        "-q",
        "--out",
        "r",
    ];
    args.extend(FAST);
    ok(&gcfseg(&args, &dir));
    let first = core_gcf(&mesh, &fast_params(3));
    let refined = refine_segment(
        &mesh,
        &first,
        1,
        &FiedlerParams {
            k: 2,
            ..FiedlerParams::default()
        },
        usize::MAX,
        &mut Progress::none(),
    )
    .unwrap();
    assert_eq!(
        read_labels(&dir.join("r").join(outputs::FACE_LABELS)),
        refined.face_labels
    );
    assert!(!dir.join("r").join(outputs::PROFILE).exists());
    assert!(dir.join("r").join(outputs::REFINED_PROFILE).is_file());
    assert_eq!(summary(&dir.join("r"))["segments"]["count"], 4);

    // The Fiedler method on the GCF affinity.
    let mut args = vec![
        "segment",
        k.to_str().unwrap(),
        "--method",
        "fiedler",
        "--weights",
        "gcf",
        "-k",
        "3",
        "-q",
        "--out",
        "w",
    ];
    args.extend(FAST);
    ok(&gcfseg(&args, &dir));
    let p = fast_params(3);
    let metric = compute_gcf_metric(&mesh, &p.metric, usize::MAX, &mut Progress::none()).unwrap();
    let mut cache = SpectrumCache::default();
    cache.set_gcf_laplacian(gcf_laplacian(&mesh, &metric).unwrap());
    let seg = fiedler_segment(
        &mesh,
        &FiedlerParams {
            k: 3,
            weights: Weights::Gcf,
            ..FiedlerParams::default()
        },
        &mut cache,
        usize::MAX,
        &mut Progress::none(),
    )
    .unwrap();
    let w = dir.join("w");
    assert_eq!(read_labels(&w.join(outputs::FACE_LABELS)), seg.face_labels);
    assert!(w.join(outputs::PROFILE).is_file());
    let s = summary(&w);
    assert_eq!(s["method"], "fiedler");
    assert_eq!(s["parameters"]["weights"], "gcf");
    assert_eq!(s["parameters"]["gcf"]["landmarks"], 24);
    assert_eq!(s["gcf_metric"]["list"][0]["sources"], 24);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn distance_writes_the_core_field_as_vertex_quality() {
    let dir = scratch("distance");
    let k = knight();
    let mesh = knight_mesh();
    for (iterations, metric, initial) in [
        ("0", "heat", InitialMetric::Heat),
        ("10", "heat", InitialMetric::Heat),
        ("3", "dijkstra", InitialMetric::Dijkstra),
    ] {
        let out = format!("d{iterations}{metric}");
        let stdout = ok(&gcfseg(
            &[
                "distance",
                k.to_str().unwrap(),
                "--source",
                "123",
                "--iterations",
                iterations,
                "--metric",
                metric,
                "--out",
                &out,
            ],
            &dir,
        ));
        assert!(stdout.contains("distance from vertex 123"), "{stdout}");
        let params = MetricParams {
            initial,
            flow: FlowParams {
                iterations: iterations.parse().unwrap(),
                ..FlowParams::default()
            },
            ..MetricParams::default()
        };
        let field = gcf_distance(&mesh, 123, &params, usize::MAX, &mut Progress::none()).unwrap();
        // distance.txt: every value, bit for bit (shortest round-trip decimal).
        let text: Vec<f64> = std::fs::read_to_string(dir.join(&out).join(outputs::DISTANCE_TXT))
            .unwrap()
            .lines()
            .map(|l| l.parse().unwrap())
            .collect();
        assert_eq!(text, field);
        // distance.ply: the field as float vertex quality, coloured near (blue) to far (red).
        let ply = Parser::<DefaultElement>::new()
            .read_ply(&mut std::fs::File::open(dir.join(&out).join(outputs::DISTANCE_PLY)).unwrap())
            .unwrap();
        let vertices = &ply.payload["vertex"];
        assert_eq!(vertices.len(), 502);
        assert_eq!(ply.payload["face"].len(), 1000);
        for (v, &d) in vertices.iter().zip(&field) {
            match v["quality"] {
                Property::Float(q) => assert_eq!(q, d as f32),
                ref other => panic!("{other:?}"),
            }
        }
        let colour = |i: usize| match (&vertices[i]["red"], &vertices[i]["blue"]) {
            (Property::UChar(r), Property::UChar(b)) => (*r, *b),
            other => panic!("{other:?}"),
        };
        let (near, far) = (
            (0..502)
                .min_by(|&a, &b| field[a].total_cmp(&field[b]))
                .unwrap(),
            (0..502)
                .max_by(|&a, &b| field[a].total_cmp(&field[b]))
                .unwrap(),
        );
        assert!(colour(near).1 > colour(near).0, "nearest vertex not blue");
        assert!(colour(far).0 > colour(far).1, "farthest vertex not red");
        if iterations == "0" {
            assert_eq!(field[123], 0.0f64.max(field[123]));
            assert_eq!(near, 123);
        }
    }
    fails(
        &[
            "distance",
            k.to_str().unwrap(),
            "--source",
            "502",
            "--out",
            "x",
        ],
        &dir,
        2,
        "source vertex 502 is out of range",
    );
    fails(&["distance", k.to_str().unwrap()], &dir, 2, "--source");
    fails(
        &[
            "distance",
            k.to_str().unwrap(),
            "--source",
            "1",
            "--time-step",
            "-1",
        ],
        &dir,
        2,
        "bad parameter",
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_gcf_options_fail_with_one_line() {
    let dir = scratch("bad");
    let k = knight();
    let kn = k.to_str().unwrap();
    // (-k 503, above the knight's vertices, is best effort, not a failure.)
    fails(
        &["segment", kn, "--method", "gcf", "--metric", "geodesic"],
        &dir,
        2,
        "possible values: heat, dijkstra, euclidean, gps",
    );
    fails(
        &["segment", kn, "--method", "gcf", "--mode", "fast"],
        &dir,
        2,
        "possible values: auto, exact, landmark",
    );
    fails(
        &["segment", kn, "--method", "gcf", "--time-step", "-1"],
        &dir,
        2,
        "bad parameter",
    );
    fails(
        &["segment", kn, "--method", "gcf", "--sigma", "-1"],
        &dir,
        2,
        "sigma",
    );
    fails(
        &["segment", kn, "--method", "gcf", "--iterations=-3"],
        &dir,
        2,
        "invalid value '-3'",
    );
    fails(
        &["segment", kn, "--method", "gcf", "--thresholds", "0.1"],
        &dir,
        2,
        "needs --method fiedler",
    );
    fails(
        &[
            "segment",
            kn,
            "--method",
            "gcf",
            "--mode",
            "exact",
            "--iterations",
            "1",
            "--memory-limit",
            "1M",
        ],
        &dir,
        1,
        "landmark mode",
    );
    fails(
        &[
            "segment",
            kn,
            "--method",
            "fiedler",
            "--weights",
            "gcf",
            "--time-step",
            "-1",
        ],
        &dir,
        2,
        "bad parameter",
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn gcf_picture_shows_every_segment() {
    let dir = scratch("picture");
    let k = knight();
    let mut args = vec![
        "segment",
        k.to_str().unwrap(),
        "--method",
        "gcf",
        "-k",
        "3",
        "-q",
    ];
    args.extend(FAST);
    ok(&gcfseg(&args, &dir));
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(dir.join("out").join(outputs::PICTURE)).unwrap(),
    ));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.width, 960);
    buf.truncate(info.buffer_size());
    // The legend's swatches at least: every segment's palette colour appears unshaded.
    for s in 0..3 {
        let c = palette::colour(s);
        assert!(
            buf.chunks(3).any(|px| px == c),
            "segment {s}'s colour missing"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn homogenise_labels_the_input_as_the_core_does() {
    use gcfseg::geometry::isotropic_remeshing::RemeshParams;
    use gcfseg::segmentation::homogenised::{fiedler_segment_homogenised, gcf_segment_homogenised};
    let dir = scratch("homogenise");
    let k = knight();
    let mesh = knight_mesh();
    // Fiedler, the default L (`--homogenise` without a value), then a refinement.
    let args = [
        "segment",
        k.to_str().unwrap(),
        "--method",
        "fiedler",
        "-k",
        "3",
        "--homogenise",
        "--refine",
        "0",
        "--out",
        "fiedler",
    ];
    let stdout = ok(&gcfseg(&args, &dir));
    assert!(stdout.contains("segments: 4"), "{stdout}");
    let h = fiedler_segment_homogenised(
        &mesh,
        &FiedlerParams {
            k: 3,
            ..FiedlerParams::default()
        },
        &RemeshParams::default(),
        usize::MAX,
        &mut Progress::none(),
    )
    .unwrap();
    let refined = refine_segment(
        &mesh,
        &h.segmentation,
        0,
        &FiedlerParams {
            k: 2,
            ..FiedlerParams::default()
        },
        usize::MAX,
        &mut Progress::none(),
    )
    .unwrap();
    let out = dir.join("fiedler");
    assert_eq!(
        read_labels(&out.join(outputs::FACE_LABELS)),
        refined.face_labels
    );
    // The first segmentation's profile is the remeshed mesh's: not drawn; the refined one's is.
    assert!(!out.join(outputs::PROFILE).exists());
    assert!(out.join(outputs::REFINED_PROFILE).is_file());
    let s = summary(&out);
    let hs = &s["parameters"]["homogenise"];
    assert_eq!(hs["target_edge_length"], 0.0);
    assert_eq!(hs["target_edge_length_used"], h.remeshed.target_edge_length);
    assert_eq!(hs["remeshed_vertices"], h.remeshed.mesh.n_vertices());
    assert_eq!(hs["iterations"], 10);

    // GCF with an explicit L.
    let l = 0.05 * mesh.topology.info.bbox_diagonal;
    let flag = format!("--homogenise={l}");
    let mut args = vec![
        "segment",
        k.to_str().unwrap(),
        "--method",
        "gcf",
        "-k",
        "3",
        &flag,
        "--out",
        "gcf",
    ];
    args.extend(FAST);
    ok(&gcfseg(&args, &dir));
    let h = gcf_segment_homogenised(
        &mesh,
        &fast_params(3),
        &RemeshParams {
            target_edge_length: l,
            ..RemeshParams::default()
        },
        usize::MAX,
        &mut Progress::none(),
    )
    .unwrap();
    let out = dir.join("gcf");
    assert_eq!(
        read_labels(&out.join(outputs::FACE_LABELS)),
        h.segmentation.face_labels
    );
    assert_eq!(
        read_labels(&out.join(outputs::VERTEX_LABELS)),
        h.segmentation.vertex_labels
    );
    let s = summary(&out);
    assert_eq!(s["parameters"]["homogenise"]["target_edge_length"], l);
    assert!(s["gcf_metric"].is_null()); // the remeshed mesh's, not kept
    // Without the flag there is no "homogenise" entry's content.
    let plain = [
        "segment",
        k.to_str().unwrap(),
        "-k",
        "2",
        "--quiet",
        "--out",
        "plain",
    ];
    ok(&gcfseg(&plain, &dir));
    assert!(summary(&dir.join("plain"))["parameters"]["homogenise"].is_null());

    // Bad uses: one line, exit 2.
    let kk = k.to_str().unwrap();
    fails(
        &[
            "segment",
            kk,
            "--method",
            "fiedler",
            "--homogenise",
            "--weights",
            "gcf",
        ],
        &dir,
        2,
        "--homogenise segments a remeshed mesh",
    );
    fails(
        &["segment", kk, "--homogenise=-1"],
        &dir,
        2,
        "target edge length -1",
    );
    fails(&["segment", kk, "--homogenise=abc"], &dir, 2, "abc");
}
