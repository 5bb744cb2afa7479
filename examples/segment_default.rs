//! The README's main job until the command-line tool lands: segments a built-in mesh (three
//! beads — spheres of radii 1, 0.8, 0.6 joined by thin necks, generated here) or a mesh file
//! (OFF, OBJ, binary PLY) given as the
//! first argument, and writes into `out/` what a person can open:
//!   segmented.ply   the mesh with a colour per face (MeshLab, Blender, pymeshlab open it);
//!   labels.seg      one label per face, in the input's face order (Princeton benchmark format);
//!   profile.csv     sorted Fiedler values, second differences, filtered differences (Fig. 8);
//!   summary.txt     parameters, segment sizes, λ2, cuts and timings.
//!
//!   cargo run --release --example segment_default [-- MESH [k]]
use gcfseg::{FiedlerParams, Mesh, Progress, SpectrumCache, fiedler_segment};
use glam::DVec3;
use std::fmt::Write as _;
use std::io::Write as _;

#[path = "../tests/support/mod.rs"]
mod support;

const PALETTE: [[u8; 3]; 10] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [127, 127, 127],
    [188, 189, 34],
    [23, 190, 207],
];

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (name, raw) = match args.first() {
        Some(path) => (path.clone(), support::read_mesh(std::path::Path::new(path))),
        None => (
            "built-in beads (spheres of radii 1, 0.8, 0.6 joined by necks of radius 0.15)"
                .to_string(),
            support::beads(&[1.0, 0.8, 0.6], 0.5, 0.15, 0.05, 64),
        ),
    };
    let k: usize = args.get(1).map(|s| s.parse()).transpose()?.unwrap_or(3);
    let t0 = std::time::Instant::now();
    let mesh = Mesh::new(
        raw.positions
            .iter()
            .map(|p| DVec3::from_array(*p))
            .collect(),
        raw.triangles.clone(),
    )?;
    let t_mesh = t0.elapsed();
    let params = FiedlerParams {
        k,
        ..FiedlerParams::default()
    };
    let t1 = std::time::Instant::now();
    let mut last = -1i32;
    let mut bar = |f: f32, stage: &str| {
        let pct = (f * 100.0) as i32;
        if pct / 10 != last / 10 {
            eprint!("\r{stage:>10} {pct:3}%");
            last = pct;
        }
        true
    };
    let seg = fiedler_segment(
        &mesh,
        &params,
        &mut SpectrumCache::default(),
        usize::MAX,
        &mut Progress::new(&mut bar),
    )?;
    eprintln!();
    let t_seg = t1.elapsed();

    let out = std::path::Path::new("out");
    std::fs::create_dir_all(out)?;
    write_coloured_ply(&out.join("segmented.ply"), &raw, &seg.face_labels)?;
    let mut seg_file = String::new();
    for l in &seg.face_labels {
        writeln!(seg_file, "{l}")?;
    }
    std::fs::write(out.join("labels.seg"), seg_file)?;
    let c = &seg.components[0];
    let mut csv =
        String::from("index,vertex,sorted_fiedler,second_diff,filtered_second_diff,cut\n");
    for i in 0..c.profile.sorted.len() {
        let v = c.spectrum.vertices[c.profile.order[i] as usize];
        let cut = c.cuts.positions.contains(&i) as u8;
        writeln!(
            csv,
            "{i},{v},{:e},{:e},{:e},{cut}",
            c.profile.sorted[i], c.profile.second_diff[i], c.profile.filtered[i]
        )?;
    }
    std::fs::write(out.join("profile.csv"), csv)?;
    let sizes = gcfseg::labels::label_sizes(&seg.face_labels, seg.count);
    let info = mesh.topology.info;
    let summary = format!(
        "input: {name}\nvertices: {}  faces: {}  components: {}  boundary edges: {}\nparameters: k = {k}, window = {}, weights = {:?}\nsegments: {}  faces per segment: {sizes:?}\nlambda2 = {:e}, lambda3 = {:e} (multiplicity {})\ncut positions: {:?}\nthresholds: {:?}\ntime: mesh {:?}, segmentation {:?}\n",
        info.n_vertices,
        info.n_faces,
        info.n_components,
        info.n_boundary_edges,
        params.window,
        params.weights,
        seg.count,
        c.spectrum.eigenvalues[0],
        c.spectrum.eigenvalues.get(1).copied().unwrap_or(f64::NAN),
        c.spectrum.multiplicity,
        c.cuts.positions,
        c.cuts.thresholds,
        t_mesh,
        t_seg
    );
    std::fs::write(out.join("summary.txt"), &summary)?;
    print!("{summary}");
    println!("wrote out/segmented.ply, out/labels.seg, out/profile.csv, out/summary.txt");
    Ok(())
}

/// Binary little-endian PLY with per-face colours.
fn write_coloured_ply(
    path: &std::path::Path,
    raw: &support::RawMesh,
    labels: &[u32],
) -> std::io::Result<()> {
    let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
    write!(
        f,
        "ply\nformat binary_little_endian 1.0\ncomment gcfseg Fiedler segmentation\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\nelement face {}\nproperty list uchar int vertex_indices\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nproperty int segment\nend_header\n",
        raw.positions.len(),
        raw.triangles.len()
    )?;
    for p in &raw.positions {
        for c in p {
            f.write_all(&(*c as f32).to_le_bytes())?;
        }
    }
    for (t, &l) in raw.triangles.iter().zip(labels) {
        f.write_all(&[3u8])?;
        for v in t {
            f.write_all(&(*v as i32).to_le_bytes())?;
        }
        f.write_all(&PALETTE[l as usize % PALETTE.len()])?;
        f.write_all(&(l as i32).to_le_bytes())?;
    }
    f.flush()
}
