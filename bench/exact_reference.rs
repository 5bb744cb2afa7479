//! Long run (not a test, not part of the benchmark's default): the exact GCF metric of a mesh
//! and its labels, written to files, so that landmark variants can be compared with exact mode
//! on meshes where exact takes an hour (camelhead, 11k vertices: 11 381 flows of 100 steps).
//!
//!     cargo run --release --example exact_reference -- MESH K OUT_PREFIX
//!
//! Writes OUT_PREFIX.rows (the symmetrised R, n × n f64 little endian), OUT_PREFIX.labels
//! (the exact vertex labels for k, one per line), and prints the time and the agreement of the
//! default landmark segmentation with them. With an existing OUT_PREFIX.labels it only
//! compares the landmark labels.
#[path = "../tests/support/mod.rs"]
mod support;
use gcfseg::Progress;
use gcfseg::eval::quality::matched_agreement;
use gcfseg::gcf::metric::{MetricMode, compute_gcf_metric};
use gcfseg::gcf::segmentation::{GcfParams, gcf_segment};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let raw = support::read_mesh(std::path::Path::new(&args[1]));
    let k: usize = args[2].parse().unwrap();
    let prefix = &args[3];
    let mesh = raw.to_mesh();
    let mut p = GcfParams {
        k,
        refine_boundaries: false, // the clustering's labels, as stored exact ones are
        ..GcfParams::default()
    };
    let labels_path = format!("{prefix}.labels");
    let exact: Vec<u32> = if let Ok(text) = std::fs::read_to_string(&labels_path) {
        text.lines().map(|l| l.parse().unwrap()).collect()
    } else {
        p.metric.mode = MetricMode::Exact;
        let t = Instant::now();
        let last = std::cell::Cell::new(0u32);
        let mut report = |f: f32, _: &str| {
            let pct = (f * 100.0) as u32;
            if pct > last.get() {
                last.set(pct);
                eprintln!("{pct} % after {:.0} s", t.elapsed().as_secs_f64());
            }
            true
        };
        let mut progress = Progress::new(&mut report);
        let m = compute_gcf_metric(&mesh, &p.metric, usize::MAX, &mut progress).unwrap();
        println!("exact metric: {:.0} s", t.elapsed().as_secs_f64());
        let bytes: Vec<u8> = m.components[0]
            .rows
            .iter()
            .flat_map(|x| x.to_le_bytes())
            .collect();
        std::fs::write(format!("{prefix}.rows"), bytes).unwrap();
        let s = gcf_segment(&mesh, &m, &p, usize::MAX, &mut Progress::none()).unwrap();
        let text: String = s.vertex_labels.iter().map(|l| format!("{l}\n")).collect();
        std::fs::write(&labels_path, text).unwrap();
        s.vertex_labels
    };
    p.metric.mode = MetricMode::Landmark;
    let t = Instant::now();
    let m = compute_gcf_metric(&mesh, &p.metric, usize::MAX, &mut Progress::none()).unwrap();
    let s = gcf_segment(&mesh, &m, &p, usize::MAX, &mut Progress::none()).unwrap();
    println!(
        "landmark (default): {:.1} s, agreement with exact {:.4}",
        t.elapsed().as_secs_f64(),
        matched_agreement(&exact, &s.vertex_labels)
    );
}
