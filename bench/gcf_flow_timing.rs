//! Time of the GCF flow per source per iteration on a mesh (one thread), with the number of
//! numeric factorisations and PCG iterations it took.
//! cargo run --release --example gcf_flow_timing -- FILE [SOURCES]
//! With DUMP=TAG in the environment, each source's final field is written to
//! $TMPDIR/field_TAG_S.bin (f64, little endian) for comparing solver settings.
//! With GROUPED=1, exact mode's grouped flows instead (`grouped_curvature_flow`): SOURCES of
//! its source groups spread over the mesh; DISC=K makes each group a vertex and its K − 1
//! nearest neighbours instead (groups of any size up to 8, overlapping the real ones);
//! CHECK=1 also runs every member alone and prints the largest difference of the fields;
//! PER_GROUP=1 prints each group's time, factorisations and PCG iterations (camelhead, 40
//! groups, one thread: 1.4–7.3 ms per source and step, the dearest groups refactorising at
//! every step and still needing 9–25 PCG iterations from the fresh mean factor early on).
#[path = "../tests/support/mod.rs"]
mod support;
use gcfseg::Progress;
use gcfseg::gcf::curvature_flow::{Flow, FlowParams};
use gcfseg::geometry::geodesic_distance::{DistanceSolver, InitialMetric};
use gcfseg::geometry::surface_operators::SurfaceOperators;
use gcfseg::numerics::sparse_cholesky::CholeskyPattern;
use std::time::Instant;

fn main() {
    let path = std::env::args().nth(1).expect("mesh file");
    let sources: usize = std::env::args().nth(2).map_or(4, |s| s.parse().unwrap());
    let raw = support::read_mesh(std::path::Path::new(&path));
    let mesh = raw.to_mesh();
    let vertices: Vec<u32> = (0..mesh.n_vertices() as u32).collect();
    let ops = SurfaceOperators::new(&mesh, &vertices).unwrap();
    let pattern = CholeskyPattern::new(ops.n, &ops.edges, usize::MAX).unwrap();
    let solver = DistanceSolver::new(
        InitialMetric::Heat,
        &ops,
        &pattern,
        usize::MAX,
        &mut Progress::none(),
    )
    .unwrap();
    let params = FlowParams::default();
    let flow = Flow::new(&ops, &pattern, params);
    let mut ws = flow.workspace().unwrap();
    let mut row = vec![0.0; ops.n];
    if std::env::var("GROUPED").is_ok() {
        // Exact mode's grouped flows: `sources` groups spread over the mesh, each member's
        // field against its single-source flow.
        let groups = gcfseg::gcf::grouped_flow::source_groups(ops.n, &ops.edges).unwrap();
        let mut sizes = [0usize; 9];
        groups.iter().for_each(|g| sizes[g.len()] += 1);
        println!("group sizes (count of groups with 0..8 members): {sizes:?}");
        let mut gws = flow.group_workspace().unwrap();
        let mut rows: Vec<Vec<f64>> = Vec::new();
        let (mut members, mut steps, mut worst) = (0usize, 0u64, 0.0f64);
        let mut elapsed = 0.0;
        for s in 0..sources {
            let disc;
            let group = if std::env::var("DISC").is_ok() {
                let lead = s * ops.n / sources;
                let mut order = vec![lead as u32];
                let mut h = 0;
                let want: usize = std::env::var("DISC").unwrap().parse().unwrap_or(8);
                while order.len() < want {
                    let v = order[h];
                    h += 1;
                    for &[a, b] in &ops.edges {
                        let u = if a == v {
                            b
                        } else if b == v {
                            a
                        } else {
                            continue;
                        };
                        if !order.contains(&u) && order.len() < want {
                            order.push(u);
                        }
                    }
                }
                disc = order;
                &disc
            } else {
                &groups[s * groups.len() / sources]
            };
            rows.resize(group.len(), vec![0.0; ops.n]);
            for (row, &v) in rows.iter_mut().zip(group) {
                solver
                    .distances(&ops, v as usize, row, &mut gws.solve)
                    .unwrap();
            }
            let initial = rows.clone();
            let t = Instant::now();
            let (f0, p0) = (gws.factorizations, gws.pcg_iterations);
            let mut refs: Vec<&mut [f64]> = rows.iter_mut().map(|r| r.as_mut_slice()).collect();
            let group_steps = flow.evolve_group(&mut refs, &mut gws, &|| true).unwrap();
            steps += group_steps;
            let dt = t.elapsed().as_secs_f64();
            elapsed += dt;
            if std::env::var("PER_GROUP").is_ok() {
                println!(
                    "group lead {} size {} {:.3} ms per source per iteration, factorisations {}, PCG iterations per step {:.2}",
                    group[0],
                    group.len(),
                    dt * 1e3 / group_steps as f64,
                    gws.factorizations - f0,
                    (gws.pcg_iterations - p0) as f64 / (group_steps as f64 / group.len() as f64)
                );
            }
            members += group.len();
            if std::env::var("CHECK").is_ok() {
                for (mut single, grouped) in initial.into_iter().zip(&rows) {
                    let range = single.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
                        - single.iter().cloned().fold(f64::INFINITY, f64::min);
                    flow.evolve(&mut single, &mut ws, &|| true).unwrap();
                    let d = single
                        .iter()
                        .zip(grouped)
                        .map(|(a, b)| (a - b).abs())
                        .fold(0.0, f64::max);
                    worst = worst.max(d / range);
                }
            }
        }
        let st = steps as f64;
        println!(
            "n {} {sources} groups, {members} sources: {:.3} ms per source per iteration; factorisations per source step {:.3}, group PCG iterations per group step {:.2}, given up {}, finished alone {}{}",
            ops.n,
            elapsed * 1e3 / st,
            gws.factorizations as f64 / st,
            gws.pcg_iterations as f64 * (members as f64 / sources as f64) / st,
            gws.gave_up,
            gws.finished_alone,
            if std::env::var("CHECK").is_ok() {
                format!("; largest difference to single-source flows {worst:.2e} of the range")
            } else {
                String::new()
            }
        );
        return;
    }
    let t = Instant::now();
    for s in 0..sources {
        solver
            .distances(&ops, s * ops.n / sources, &mut row, &mut ws.solve)
            .unwrap();
        flow.evolve(&mut row, &mut ws, &|| true).unwrap();
        if let Ok(tag) = std::env::var("DUMP") {
            let bytes: Vec<u8> = row.iter().flat_map(|x| x.to_le_bytes()).collect();
            std::fs::write(
                std::env::temp_dir().join(format!("field_{tag}_{s}.bin")),
                bytes,
            )
            .unwrap();
        }
    }
    let el = t.elapsed().as_secs_f64();
    println!(
        "n {} sources {sources}: {:.3} ms per source per iteration; factorisations {} PCG iterations {} (per step {:.2}), given up {}",
        ops.n,
        el * 1e3 / (sources as f64 * params.iterations as f64),
        ws.factorizations,
        ws.pcg_iterations,
        ws.pcg_iterations as f64 / (sources as f64 * params.iterations as f64),
        ws.gave_up
    );
}
