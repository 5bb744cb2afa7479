//! Segments a mesh read from an OFF file with the Rust API: the Fiedler method (automatic k)
//! and the GCF method (automatic k), then writes one face label per line.
//!
//!     cargo run --release --example segment -- tests/data/decimated-knight.off knight.labels
//!
//! In your own crate: `gcfseg = { path = "..." }` (or a git dependency) in Cargo.toml, and the
//! same code. The `gcfseg-cli` crate has full readers for OFF, OBJ, PLY and STL.

use gcfseg::{FiedlerParams, GcfParams, Mesh, Progress, Session};
use std::error::Error;
use std::io::Write;

/// A small OFF reader: "OFF", the counts, n vertex lines, then faces as "N i0 i1 ... iN-1"
/// (polygons are fanned into triangles). Comments start with '#'.
fn read_off(path: &str) -> Result<Mesh, Box<dyn Error>> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    let mut tokens = text
        .lines()
        .map(|line| line.split('#').next().unwrap_or(""))
        .flat_map(str::split_whitespace);
    if tokens.next() != Some("OFF") {
        return Err(format!("{path}: not an OFF file").into());
    }
    let mut next = || tokens.next().ok_or(format!("{path}: file ends early"));
    let n_vertices: usize = next()?.parse()?;
    let n_faces: usize = next()?.parse()?;
    next()?; // the edge count, unused
    let mut positions = Vec::with_capacity(n_vertices);
    for _ in 0..n_vertices {
        let (x, y, z) = (next()?.parse()?, next()?.parse()?, next()?.parse()?);
        positions.push(glam::DVec3::new(x, y, z));
    }
    let mut triangles = Vec::with_capacity(n_faces);
    for _ in 0..n_faces {
        let corners: usize = next()?.parse()?;
        let face: Vec<u32> = (0..corners)
            .map(|_| Ok(next()?.parse()?))
            .collect::<Result<_, Box<dyn Error>>>()?;
        for i in 1..corners.saturating_sub(1) {
            triangles.push([face[0], face[i], face[i + 1]]);
        }
    }
    // Mesh::new checks the indices and builds the topology.
    Ok(Mesh::new(positions, triangles)?)
}

fn main() -> std::process::ExitCode {
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run() -> Result<(), Box<dyn Error>> {
    let args: Vec<String> = std::env::args().collect();
    let input = args
        .get(1)
        .map_or("tests/data/decimated-knight.off", String::as_str);
    let output = args.get(2).map_or("segment.labels", String::as_str);

    let mesh = read_off(input)?;
    println!(
        "{input}: {} vertices, {} faces",
        mesh.n_vertices(),
        mesh.triangles.len()
    );

    // A Session keeps what it computed (spectra, the GCF metric) for later calls; the memory
    // limit caps what one computation allocates (4 GiB, the C API's default).
    let mut session = Session::new(mesh, 4 << 30);

    // The Fiedler method, k = 0: the number of cuts is chosen per connected component.
    let fiedler = FiedlerParams {
        k: 0,
        ..FiedlerParams::default()
    };
    let count = session
        .fiedler_segment(&fiedler, &mut Progress::none())?
        .count;
    println!("Fiedler: {count} segments");

    // The GCF method, k = 0 (automatic), with a progress callback (return false to cancel);
    // it is called often, so it prints only when the stage changes.
    let gcf = GcfParams {
        k: 0,
        ..GcfParams::default()
    };
    let mut last_stage = String::new();
    let mut report = |fraction: f32, stage: &str| {
        if stage != last_stage {
            eprintln!("{:3.0}% {stage}", 100.0 * fraction);
            last_stage = stage.to_string();
        }
        true
    };
    let segmentation = session.gcf_segment(&gcf, &mut Progress::new(&mut report))?;
    println!("GCF: {} segments", segmentation.count);
    for warning in &segmentation.warnings {
        println!("warning: {warning}");
    }
    if count == 0 || segmentation.count == 0 {
        return Err("no segment found".into());
    }

    // One label per face, in the file's face order (of triangles, for polygon files).
    let mut file = std::io::BufWriter::new(std::fs::File::create(output)?);
    for label in &segmentation.face_labels {
        writeln!(file, "{label}")?;
    }
    file.flush()?;
    println!("wrote {output}");
    Ok(())
}
