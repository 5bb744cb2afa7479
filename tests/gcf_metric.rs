//! The GCF metric and segmentation on generated shapes with known answers: the paper's central
//! property (Fig. 1: the flow flattens a bulb and piles level sets into the neck), heat
//! distances against exact geodesics, R's symmetry, determinism over threads, invariance to
//! scale and refinement, boundaries, several components, landmark against exact.
mod support;

use gcfseg::eval::quality::matched_agreement;
use gcfseg::gcf::curvature_flow::FlowParams;
use gcfseg::gcf::metric::{GcfMetric, MetricMode, MetricParams, compute_gcf_metric, gcf_distance};
use gcfseg::gcf::segmentation::{GcfParams, component_sigma, gcf_segment};
use gcfseg::gcf::spectral_embedding::{embed_landmarks, landmark_kernel_width};
use gcfseg::geometry::geodesic_distance::InitialMetric;
use gcfseg::{ErrorKind, Mesh, Progress, Segmentation};
use support::RawMesh;

fn distance(mesh: &Mesh, source: usize, initial: InitialMetric, iterations: u32) -> Vec<f64> {
    let params = MetricParams {
        initial,
        flow: FlowParams {
            iterations,
            ..FlowParams::default()
        },
        ..MetricParams::default()
    };
    gcf_distance(mesh, source, &params, usize::MAX, &mut Progress::none()).unwrap()
}

fn params(k: usize, mode: MetricMode, iterations: u32) -> GcfParams {
    let mut p = GcfParams {
        k,
        ..GcfParams::default()
    };
    p.metric.mode = mode;
    p.metric.landmarks = 24;
    p.metric.flow.iterations = iterations;
    p
}

fn metric(mesh: &Mesh, p: &GcfParams) -> GcfMetric {
    compute_gcf_metric(mesh, &p.metric, usize::MAX, &mut Progress::none()).unwrap()
}

fn segment(mesh: &Mesh, p: &GcfParams) -> Segmentation {
    let m = metric(mesh, p);
    gcf_segment(mesh, &m, p, usize::MAX, &mut Progress::none()).unwrap()
}

/// Three beads (radii 1, 0.8, 1) on thin necks, about `step` apart: three obvious parts.
fn beads(step: f64) -> RawMesh {
    support::beads(&[1.0, 0.8, 1.0], 0.6, 0.2, step, 0)
}

/// Which bead a z coordinate belongs to (centres 0, 2.4, 4.8; necks between).
fn bead_of(z: f64) -> Option<usize> {
    [0.0, 2.4, 4.8].iter().position(|c| (z - c).abs() < 0.6)
}

/// Every bead is one segment, and different beads different segments (by vertex).
fn beads_are_segments(raw: &RawMesh, labels: &[u32]) -> bool {
    let mut hist = std::collections::BTreeMap::new();
    for (p, &l) in raw.positions.iter().zip(labels) {
        *hist.entry((bead_of(p[2]), l)).or_insert(0) += 1;
    }
    let mut of_bead = [None; 3];
    let mut split = false;
    for (p, &l) in raw.positions.iter().zip(labels) {
        if let Some(b) = bead_of(p[2]) {
            match of_bead[b] {
                None => of_bead[b] = Some(l),
                Some(x) if x != l => split = true,
                _ => {}
            }
        }
    }
    let ok = !split
        && of_bead.iter().all(|x| x.is_some())
        && of_bead[0] != of_bead[1]
        && of_bead[1] != of_bead[2]
        && of_bead[0] != of_bead[2];
    if !ok {
        println!("(bead, label) → vertices: {hist:?}");
    }
    ok
}

#[test]
fn flow_flattens_the_source_bulb_and_steepens_the_neck() {
    // Paper Fig. 1 and Sect. 4: level sets gather at the neck.
    let raw = support::dumbbell(0.3, 0.12, 0);
    let mesh = raw.to_mesh();
    let source = (0..raw.positions.len())
        .min_by(|&a, &b| raw.positions[a][2].total_cmp(&raw.positions[b][2]))
        .unwrap();
    let shape = |d: &[f64]| {
        let (mut lo, mut hi, mut far, mut nfar) = (f64::INFINITY, f64::NEG_INFINITY, 0.0, 0);
        for (p, &v) in raw.positions.iter().zip(d) {
            if p[2] < -1.2 {
                lo = lo.min(v);
                hi = hi.max(v);
            }
            if p[2] > 1.2 {
                far += v;
                nfar += 1;
            }
        }
        let far = far / nfar as f64;
        // Spread over the source's bulb, relative to the rise up to the other bulb.
        (hi - lo) / (far - lo)
    };
    let initial = shape(&distance(&mesh, source, InitialMetric::Heat, 0));
    let evolved = shape(&distance(&mesh, source, InitialMetric::Heat, 100));
    println!(
        "bulb spread / rise: initial {initial:.3}, evolved {evolved:.3} (n = {})",
        raw.positions.len()
    );
    assert!(initial > 0.3, "{initial}");
    assert!(
        evolved < 0.25 * initial,
        "initial {initial}, evolved {evolved}"
    );
    // Any initial metric improves (the paper's claim): Dijkstra and Euclidean too.
    for m in [InitialMetric::Dijkstra, InitialMetric::Euclidean] {
        let (a, b) = (
            shape(&distance(&mesh, source, m, 0)),
            shape(&distance(&mesh, source, m, 100)),
        );
        println!("{m:?}: initial {a:.3}, evolved {b:.3}");
        assert!(b < 0.5 * a, "{m:?}: initial {a}, evolved {b}");
    }
}

#[test]
fn heat_distance_matches_geodesics_on_sphere_and_plane() {
    // Unit sphere from the south pole: the geodesic distance is acos(−z).
    let raw = support::uv_sphere(40, 80);
    let mesh = raw.to_mesh();
    let d = distance(&mesh, 0, InitialMetric::Heat, 0);
    let err: Vec<f64> = raw
        .positions
        .iter()
        .zip(&d)
        .map(|(p, &v)| (v - (-p[2]).clamp(-1.0, 1.0).acos()).abs())
        .collect();
    let mean = err.iter().sum::<f64>() / err.len() as f64;
    let max = err.iter().fold(0.0f64, |a, &b| a.max(b));
    println!("sphere: mean abs error {mean:.4}, max {max:.4} (of π)");
    assert!(mean < 0.02 && max < 0.06, "mean {mean} max {max}");
    // Unit square from its centre: the Euclidean distance.
    let raw = support::grid(40, 40);
    let mesh = raw.to_mesh();
    let c = 20 * 41 + 20;
    let d = distance(&mesh, c, InitialMetric::Heat, 0);
    let err: Vec<f64> = raw
        .positions
        .iter()
        .zip(&d)
        .map(|(p, &v)| (v - ((p[0] - 0.5).powi(2) + (p[1] - 0.5).powi(2)).sqrt()).abs())
        .collect();
    let mean = err.iter().sum::<f64>() / err.len() as f64;
    let max = err.iter().fold(0.0f64, |a, &b| a.max(b));
    println!("plane: mean abs error {mean:.4}, max {max:.4} (of 0.71)");
    assert!(mean < 0.01 && max < 0.03, "mean {mean} max {max}");
}

#[test]
fn exact_metric_is_symmetric_with_zero_diagonal_and_thread_independent() {
    let raw = beads(0.3);
    let mesh = raw.to_mesh();
    let mut p = params(3, MetricMode::Exact, 15);
    p.metric.threads = 1;
    let one = metric(&mesh, &p);
    p.metric.threads = 2;
    let two = metric(&mesh, &p);
    let c = &one.components[0];
    let n = c.vertices.len();
    assert_eq!(c.sources.len(), n);
    for a in 0..n {
        assert_eq!(c.rows[a * n + a], 0.0);
        for b in 0..a {
            assert_eq!(c.rows[a * n + b], c.rows[b * n + a]);
        }
    }
    assert!(c.rows.iter().all(|x| x.is_finite() && *x >= 0.0));
    assert_eq!(
        c.rows.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        two.components[0]
            .rows
            .iter()
            .map(|x| x.to_bits())
            .collect::<Vec<_>>()
    );
    let s1 = gcf_segment(&mesh, &one, &p, usize::MAX, &mut Progress::none()).unwrap();
    let s2 = gcf_segment(&mesh, &two, &p, usize::MAX, &mut Progress::none()).unwrap();
    assert_eq!(s1.vertex_labels, s2.vertex_labels);
    assert_eq!(s1.face_labels, s2.face_labels);
}

#[test]
fn beads_segment_into_beads_exact_and_landmark_agree() {
    let raw = beads(0.2);
    let mesh = raw.to_mesh();
    let exact = segment(&mesh, &params(3, MetricMode::Exact, 30));
    let landmark = segment(&mesh, &params(3, MetricMode::Landmark, 30));
    let a = matched_agreement(&exact.vertex_labels, &landmark.vertex_labels);
    println!(
        "n = {}: exact/landmark agreement {a:.4}",
        raw.positions.len()
    );
    assert_eq!(exact.count, 3);
    assert!(beads_are_segments(&raw, &exact.vertex_labels));
    assert!(beads_are_segments(&raw, &landmark.vertex_labels));
    assert!(a >= 0.98, "{a}");
    // Faces follow their corners: a face inside a bead has the bead's label.
    for (t, tri) in raw.triangles.iter().enumerate() {
        let l = tri.map(|v| exact.vertex_labels[v as usize]);
        if l[0] == l[1] && l[1] == l[2] {
            assert_eq!(exact.face_labels[t], l[0]);
        }
    }
}

/// Landmark mode against exact mode on the decimated knight (502 vertices, k = 6, the
/// default 100 flow steps), at 32, 64 (the default) and 128 landmarks. The flow is far from
/// symmetric there (Σ|R − Rᵀ|/ΣR = 0.53), and exact mode averages R(p, x) with R(x, p):
/// landmark rows without an estimate of the reverse values R(x, l) agreed on 0.936 / 0.783 /
/// 0.779 of the vertices; with it (`gcf_metric`'s reverse estimate) 0.994 / 0.998 / 1.0.
#[test]
fn knight_landmark_labels_agree_with_exact_ones() {
    let mesh = support::data_mesh("decimated-knight.off").to_mesh();
    // The metrics compared through their clusterings: the cuts as the clustering draws them.
    let mut p = GcfParams {
        k: 6,
        refine_boundaries: false,
        ..GcfParams::default()
    };
    p.metric.mode = MetricMode::Exact;
    let exact = segment(&mesh, &p);
    for m in [32, 64, 128] {
        let mut q = p;
        q.metric.mode = MetricMode::Landmark;
        q.metric.landmarks = m;
        let landmark = segment(&mesh, &q);
        let a = matched_agreement(&exact.vertex_labels, &landmark.vertex_labels);
        println!("{m} landmarks: exact/landmark agreement {a:.4}");
        assert!(a >= 0.98, "{m} landmarks: {a}");
    }
}

#[test]
fn labels_do_not_change_with_scale_or_refinement() {
    let raw = beads(0.25);
    let p = params(3, MetricMode::Landmark, 30);
    let base = segment(&raw.to_mesh(), &p);
    let scaled = RawMesh {
        positions: raw.positions.iter().map(|q| q.map(|x| 10.0 * x)).collect(),
        triangles: raw.triangles.clone(),
    };
    assert_eq!(
        segment(&scaled.to_mesh(), &p).vertex_labels,
        base.vertex_labels
    );
    // 4× the faces: the original vertices keep their parts.
    let fine = support::subdivide(&raw);
    let refined = segment(&fine.to_mesh(), &p);
    assert!(beads_are_segments(&fine, &refined.vertex_labels));
    let n = raw.positions.len();
    let a = matched_agreement(&base.vertex_labels, &refined.vertex_labels[..n]);
    println!("refined 4×: agreement on the original vertices {a:.4}");
    assert!(a > 0.97, "{a}");
}

#[test]
fn open_mesh_and_two_components() {
    // Beads with the last cap cut off: a boundary loop (Neumann boundary, eq. 3.4).
    let raw = beads(0.25);
    let cut: Vec<[u32; 3]> = raw
        .triangles
        .iter()
        .copied()
        .filter(|t| t.iter().all(|&v| raw.positions[v as usize][2] < 5.5))
        .collect();
    let open = RawMesh {
        positions: raw.positions.clone(),
        triangles: cut,
    };
    let mesh = open.to_mesh();
    let info = &mesh.topology.info;
    assert!(info.n_boundary_edges > 0);
    let p = params(3, MetricMode::Landmark, 30);
    let s = segment(&mesh, &p);
    assert_eq!(s.count, 3);
    assert!(beads_are_segments(&open, &s.vertex_labels));
    // Two copies side by side: k segments in each, numbered by component.
    let mut two = RawMesh {
        positions: raw.positions.clone(),
        triangles: raw.triangles.clone(),
    };
    let off = raw.positions.len() as u32;
    two.positions
        .extend(raw.positions.iter().map(|q| [q[0] + 5.0, q[1], q[2]]));
    two.triangles
        .extend(raw.triangles.iter().map(|t| t.map(|v| v + off)));
    let s = segment(&two.to_mesh(), &p);
    assert_eq!(s.count, 6);
    let n = raw.positions.len();
    assert!(s.vertex_labels[..n].iter().all(|&l| l < 3));
    assert!(s.vertex_labels[n..].iter().all(|&l| (3..6).contains(&l)));
    let first = segment(&raw.to_mesh(), &p);
    assert_eq!(&s.vertex_labels[..n], &first.vertex_labels[..]);
}

#[test]
fn too_large_cancel_and_bad_parameters() {
    let raw = beads(0.3);
    let mesh = raw.to_mesh();
    let p = params(3, MetricMode::Exact, 10);
    let n = raw.positions.len();
    let e = compute_gcf_metric(&mesh, &p.metric, 8 * n * n - 1, &mut Progress::none())
        .err()
        .unwrap();
    assert_eq!(e.kind, ErrorKind::TooLarge);
    assert!(e.message.contains("landmark"), "{}", e.message);
    let mut calls = 0;
    let mut cancel = |_: f32, _: &str| {
        calls += 1;
        calls < 5
    };
    let e = compute_gcf_metric(
        &mesh,
        &p.metric,
        usize::MAX,
        &mut Progress::new(&mut cancel),
    )
    .err()
    .unwrap();
    assert_eq!(e.kind, ErrorKind::Cancelled);
    // The callback that said stop is not called again, whatever the thread count.
    for threads in [1, 2] {
        // Stop at the third report, inside the flow (the first ones are setup and start).
        let (mut calls, mut calls_after_cancel) = (0, 0);
        let mut cb = |_: f32, _: &str| {
            calls += 1;
            if calls > 3 {
                calls_after_cancel += 1;
            }
            calls < 3
        };
        let mut q = p.metric;
        q.threads = threads;
        let e = compute_gcf_metric(&mesh, &q, usize::MAX, &mut Progress::new(&mut cb))
            .err()
            .unwrap();
        assert_eq!(e.kind, ErrorKind::Cancelled);
        assert_eq!(calls_after_cancel, 0, "threads = {threads}");
    }
    let m = metric(&mesh, &params(3, MetricMode::Landmark, 5));
    for bad in [
        // (k = 0 is the automatic k: tests/quality.rs.)
        GcfParams { dims: 1001, ..p },
        GcfParams {
            sigma: f64::NAN,
            ..p
        },
        GcfParams { sigma: -1.0, ..p },
    ] {
        let e = gcf_segment(&mesh, &m, &bad, usize::MAX, &mut Progress::none())
            .err()
            .unwrap();
        assert_eq!(e.kind, ErrorKind::InvalidArgument, "{bad:?}");
    }
    let mut bad = p;
    bad.metric.flow.time_step = 0.0;
    let e = compute_gcf_metric(&mesh, &bad.metric, usize::MAX, &mut Progress::none())
        .err()
        .unwrap();
    assert!(e.message.contains("time_step"));
    let mut bad = p;
    bad.metric.flow_vertices = 199;
    let e = compute_gcf_metric(&mesh, &bad.metric, usize::MAX, &mut Progress::none())
        .err()
        .unwrap();
    assert_eq!(e.kind, ErrorKind::InvalidArgument);
    assert!(e.message.contains("flow_vertices"), "{}", e.message);
}

/// Landmark flows on a proxy (an isotropic remesh of about `flow_vertices` vertices): the rows
/// still belong to the caller's vertices, the proxy has about the size asked for, the beads
/// are still the segments and the labels those of the flows on the mesh itself; and the
/// result does not depend on the threads.
#[test]
fn landmark_flows_on_a_proxy_agree_with_full_resolution() {
    let raw = beads(0.1);
    let mesh = raw.to_mesh();
    let n = mesh.n_vertices();
    let mut full = params(3, MetricMode::Landmark, 30);
    full.metric.flow_vertices = usize::MAX;
    let proxy = GcfParams {
        metric: MetricParams {
            flow_vertices: 700,
            ..full.metric
        },
        ..full
    };
    assert!(n > 2 * 700, "the mesh must be larger than its proxy: {n}");
    let mf = metric(&mesh, &full);
    let mp = metric(&mesh, &proxy);
    assert_eq!(mf.components[0].flow_vertices, n);
    let c = &mp.components[0];
    println!("n = {n}, proxy {} vertices", c.flow_vertices);
    assert!(
        (500..=1000).contains(&c.flow_vertices),
        "{}",
        c.flow_vertices
    );
    assert_eq!(c.sources.len(), 24);
    assert_eq!(c.rows.len(), 24 * n);
    assert!(c.sources.iter().all(|&s| (s as usize) < n));
    assert!(c.rows.iter().all(|r| r.is_finite() && *r >= 0.0));
    // Every vertex of the mesh stands in exactly one landmark's cell (for the default σ).
    assert_eq!(c.source_weights.len(), 24);
    assert_eq!(c.source_weights.iter().sum::<f64>(), n as f64);
    assert!(
        c.source_weights
            .iter()
            .all(|&w| w >= 0.0 && w.fract() == 0.0)
    );
    let lf = gcf_segment(&mesh, &mf, &full, usize::MAX, &mut Progress::none()).unwrap();
    let lp = gcf_segment(&mesh, &mp, &proxy, usize::MAX, &mut Progress::none()).unwrap();
    assert!(beads_are_segments(&raw, &lp.vertex_labels));
    let a = matched_agreement(&lf.vertex_labels, &lp.vertex_labels);
    println!("proxy against full-resolution landmark labels: {a:.4}");
    assert!(a > 0.97, "{a}");
    for threads in [1, 2] {
        let mut q = proxy.metric;
        q.threads = threads;
        let m = compute_gcf_metric(&mesh, &q, usize::MAX, &mut Progress::none()).unwrap();
        assert_eq!(m.components[0].rows, c.rows, "threads = {threads}");
        assert_eq!(m.components[0].sources, c.sources);
    }
}

/// A proxy that would not be smaller than the mesh is not used: with the curvature weight on,
/// the proxy keeps every crease above 30°, and the knight's remesh asked for 300 vertices then
/// gives more than the knight's 502, so its flows run on the knight itself and the metric is
/// the full-resolution one, bit for bit. (Without the weight the proxy keeps creases above 90°
/// only, and has about the vertices asked for: 424 for 450.)
#[test]
fn a_proxy_larger_than_the_mesh_is_not_used() {
    let raw = support::read_mesh(&support::project_root().join("tests/data/decimated-knight.off"));
    let mesh = raw.to_mesh();
    let mut full = params(3, MetricMode::Landmark, 5);
    full.metric.landmarks = 8;
    full.metric.flow.feature_weight = 1.0;
    full.metric.flow_vertices = usize::MAX;
    let mut asked = full;
    asked.metric.flow_vertices = 300;
    let (mf, ma) = (metric(&mesh, &full), metric(&mesh, &asked));
    assert_eq!(ma.components[0].flow_vertices, mesh.n_vertices());
    assert_eq!(ma.components[0].rows, mf.components[0].rows);
}

#[test]
fn a_cluster_without_faces_is_merged() {
    // A tetrahedron asked for 3 segments: k-means can give a vertex a cluster of its own that
    // no face takes; every reported segment must label at least one face.
    let tet = RawMesh {
        positions: vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ],
        triangles: vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
    };
    for k in 1..=4 {
        let s = segment(&tet.to_mesh(), &params(k, MetricMode::Exact, 10));
        let sizes = gcfseg::segmentation::labels::label_sizes(&s.face_labels, s.count);
        assert!(sizes.iter().all(|&c| c > 0), "k = {k}: {sizes:?}");
        assert!(s.vertex_labels.iter().all(|&l| (l as usize) < s.count));
    }
}

/// More segments than the mesh allows is not refused: the most it allows, and a
/// warning that says why (more than the vertices; fewer distinct embedding points than k).
#[test]
fn k_more_than_the_mesh_allows_gives_the_most_it_allows_and_a_warning() {
    let raw = beads(0.3);
    let mesh = raw.to_mesh();
    let n = raw.positions.len();
    let p = params(3, MetricMode::Exact, 10);
    let m = metric(&mesh, &p);
    let run = |q: &GcfParams| gcf_segment(&mesh, &m, q, usize::MAX, &mut Progress::none());
    assert!(run(&p).unwrap().warnings.is_empty());
    for k in [n + 1, u32::MAX as usize] {
        let s = run(&GcfParams { k, ..p }).unwrap();
        assert!(s.count >= 3 && s.count <= n, "k = {k}: {}", s.count);
        assert!(s.face_labels.iter().all(|&l| (l as usize) < s.count));
        assert_eq!(s.warnings.len(), 1, "{:?}", s.warnings);
        let w = &s.warnings[0];
        assert!(
            w.starts_with(&format!(
                "k = {k} is more than the mesh allows: the mesh has only {n} vertices, so at most k = "
            )),
            "{w}"
        );
        assert!(
            w.ends_with(&format!("segmented with k = {}", s.count)),
            "{w}"
        );
    }
    // One embedding dimension: rows normalised to ±1, so k-means has at most 3 points.
    let s = run(&GcfParams { k: 5, dims: 1, ..p }).unwrap();
    assert!(s.count < 5);
    assert_eq!(s.warnings.len(), 1, "{:?}", s.warnings);
    let w = &s.warnings[0];
    assert!(
        w.contains(
            "k = 5 is more than the mesh allows: the 1-dimensional embedding of the mesh has only"
        ),
        "{w}"
    );
    assert!(
        w.contains("distinct points (dims >= k gives k-means more room)"),
        "{w}"
    );
    assert!(
        w.ends_with(&format!("segmented with k = {}", s.count)),
        "{w}"
    );
    // The automatic k never warns.
    assert!(run(&GcfParams { k: 0, ..p }).unwrap().warnings.is_empty());
}

/// The default σ in landmark mode is the median of R over vertex pairs, as in exact mode:
/// each landmark row is weighted by the vertices of its cell (`default_sigma`). On a strip
/// whose vertices crowd towards one end (x ↦ x³), farthest-point landmarks are even over the
/// surface, so the plain median of their rows is too large.
#[test]
fn landmark_sigma_is_the_median_over_vertex_pairs() {
    let mut raw = support::grid(36, 12);
    raw.positions.iter_mut().for_each(|p| {
        p[0] = 3.0 * p[0] * p[0] * p[0];
    });
    let mesh = raw.to_mesh();
    let exact = metric(&mesh, &params(3, MetricMode::Exact, 30));
    let exact_sigma = component_sigma(&exact.components[0], 0.0);
    let mut landmark = metric(&mesh, &params(3, MetricMode::Landmark, 30));
    let c = &mut landmark.components[0];
    assert_eq!(
        c.source_weights.iter().sum::<f64>(),
        mesh.n_vertices() as f64
    );
    let weighted = component_sigma(c, 0.0);
    c.source_weights.iter_mut().for_each(|w| *w = 1.0);
    let plain = component_sigma(c, 0.0);
    println!("exact sigma {exact_sigma:.5}, landmark: weighted {weighted:.5}, plain {plain:.5}");
    // Measured: exact 0.0721, weighted 0.0771, plain 0.2099.
    assert!(
        (weighted / exact_sigma - 1.0).abs() < 0.15,
        "{weighted} {exact_sigma}"
    );
    assert!(plain > 2.0 * exact_sigma, "{plain} {exact_sigma}");
}

/// Landmark mode's uncut Gaussian, at the width calibrated on the landmark block
/// (`spectral_embedding::landmark_kernel_width`), has nearly exact mode's leading spectrum; at
/// exact mode's σ itself its eigenvalues past the first are lower (it leaks affinity between
/// parts that exact mode's 2σ cutoff removes).
#[test]
fn landmark_kernel_width_gives_exact_modes_spectrum() {
    let mesh = support::data_mesh("decimated-knight.off").to_mesh();
    let n = mesh.n_vertices();
    let mut p = GcfParams {
        k: 6,
        ..GcfParams::default()
    };
    p.metric.mode = MetricMode::Exact;
    let exact = segment(&mesh, &p).gcf_components[0].eigenvalues.clone();
    p.metric.mode = MetricMode::Landmark;
    let lm = metric(&mesh, &p);
    let c = &lm.components[0];
    let sigma = component_sigma(c, 0.0);
    let width = landmark_kernel_width(&c.rows, &c.sources, &c.source_weights, n, sigma).unwrap();
    let calibrated = gcf_segment(&mesh, &lm, &p, usize::MAX, &mut Progress::none())
        .unwrap()
        .gcf_components[0]
        .eigenvalues
        .clone();
    let uncalibrated = embed_landmarks(&c.rows, &c.sources, n, sigma, 11, &mut Progress::none())
        .unwrap()
        .eigenvalues;
    let mismatch = |e: &[f64]| -> f64 {
        e.iter()
            .zip(&exact)
            .take(p.k + 1)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    let (at_width, at_sigma) = (mismatch(&calibrated), mismatch(&uncalibrated));
    println!(
        "width {:.3} σ; exact {:.3?}\ncalibrated {:.3?} (off by {at_width:.4})\nat σ {:.3?} (off by {at_sigma:.4})",
        width / sigma,
        &exact[..p.k + 1],
        &calibrated[..p.k + 1],
        &uncalibrated[..p.k + 1]
    );
    assert!(width < sigma && width >= 0.5 * sigma, "{width} {sigma}");
    assert!(at_width < 0.5 * at_sigma, "{at_width} {at_sigma}");
}

/// horse10k (10k vertices, k = 6: head and neck, body, four hooves) against its stored exact
/// labels (exact mode takes 17 min there), with the flows on the default proxy and on the mesh
/// itself. At exact mode's σ, without the calibrated width, the flows on the mesh itself gave
/// labels that merged the two front hooves (64 % agreement).
#[test]
fn horse10k_landmark_labels_agree_with_stored_exact_ones() {
    let mesh = support::data_mesh("horse10k.off").to_mesh();
    let exact: Vec<u32> = std::fs::read_to_string(
        support::project_root().join("tests/data/horse10k_exact_k6.labels"),
    )
    .unwrap()
    .lines()
    .map(|l| l.parse().unwrap())
    .collect();
    assert_eq!(exact.len(), mesh.n_vertices());
    // The stored labels are the clustering's, before any boundary refinement.
    let mut p = GcfParams {
        k: 6,
        refine_boundaries: false,
        ..GcfParams::default()
    };
    p.metric.mode = MetricMode::Landmark;
    for flow_vertices in [0, usize::MAX] {
        p.metric.flow_vertices = flow_vertices;
        let a = matched_agreement(&exact, &segment(&mesh, &p).vertex_labels);
        println!("flow vertices {flow_vertices}: agreement with exact labels {a:.4}");
        assert!(a >= 0.98, "flow vertices {flow_vertices}: {a}");
    }
}

/// A big bead (radius 1) and a small one (0.3) at the ends of a long thin tube
/// (radius 0.08, length 3), with the defaults (landmark flows on a 4000-vertex proxy of the
/// 6083 vertices) and the automatic k. The flow flattens the big bead into one plateau, so σ
/// is tiny (about 1e-5 of the tube's length) while the tube and the small bead lie thousands
/// of σ away: Nyström degrees there came out 0 or denormal (1e-321), the old floor at the
/// smallest positive degree scaled them by 1e160, the products overflowed, and k-means got
/// NaN ("bad parameter: k-means: coordinate 0 of point 0 is not finite"), as on 15 PSB meshes
/// (cups, tables, busts, vases). Now: a segmentation, every stage finite, and the landmark
/// block carried back from the proxy symmetric with a zero diagonal (a landmark is its vertex).
#[test]
fn a_long_thin_tube_from_a_big_bead_segments_with_the_defaults() {
    let raw = support::beads(&[1.0, 0.3], 3.0, 0.08, 0.05, 0);
    let mesh = raw.to_mesh();
    let n = mesh.n_vertices();
    let p = GcfParams {
        k: 0,
        ..GcfParams::default()
    };
    let m = metric(&mesh, &p);
    let c = &m.components[0];
    assert!(
        c.flow_vertices < n,
        "the flows ran on a proxy: {}",
        c.flow_vertices
    );
    let sigma = component_sigma(c, 0.0);
    println!("n = {n}, proxy {} vertices, σ = {sigma:e}", c.flow_vertices);
    let seg = gcf_segment(&mesh, &m, &p, usize::MAX, &mut Progress::none()).unwrap();
    let spectrum = &seg.gcf_components[0];
    println!("eigenvalues {:?}, k = {}", spectrum.eigenvalues, spectrum.k);
    assert!(spectrum.eigenvalues.iter().all(|l| l.is_finite()));
    assert!(seg.count >= 2, "{}", seg.count);
    assert!(seg.vertex_labels.iter().all(|&l| (l as usize) < seg.count));
    assert!(seg.face_labels.iter().all(|&l| (l as usize) < seg.count));
    assert!(seg.warnings.is_empty(), "{:?}", seg.warnings);
    assert!(c.rows.iter().all(|r| r.is_finite() && *r >= 0.0));
    for (a, &la) in c.sources.iter().enumerate() {
        assert_eq!(c.rows[a * n + la as usize], 0.0, "R(landmark {a}, itself)");
        for &lb in &c.sources {
            let b = c.sources.iter().position(|&s| s == lb).unwrap();
            assert_eq!(c.rows[a * n + lb as usize], c.rows[b * n + la as usize]);
        }
    }
    // A given k as well.
    let p4 = GcfParams { k: 4, ..p };
    let seg = gcf_segment(&mesh, &m, &p4, usize::MAX, &mut Progress::none()).unwrap();
    assert_eq!(seg.count, 4);
}
