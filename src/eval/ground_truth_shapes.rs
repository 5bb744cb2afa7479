//! Ground truth for the segmentation quality measures: shapes generated in code with
//! a known part label on every face, each one closed, manifold, connected surface on which the
//! parts meet at real necks and creases (not separate primitives touching).
//!
//! - **Organic shapes** (a torso with head and four limbs, a table, a mug with a handle) are
//!   the zero set of a signed distance function: each named part is a union of primitives
//!   (spheres, ellipsoids, capsules, rounded boxes and cylinders, a torus), the parts are
//!   joined by a polynomial smooth minimum (fillets at the joints), the surface is extracted by
//!   marching tetrahedra on a regular grid, cleaned with the core's isotropic remesher
//!   ([`crate::geometry::isotropic_remeshing`]) and projected back onto the zero set by Newton steps.
//!   A face belongs to the part whose distance is smallest at its centroid, so the boundary
//!   between two parts runs through the middle of the fillet that joins them.
//! - **CAD brackets** (an L bracket: base plate and wall; a U bracket: base and two walls) are
//!   exact polyhedra: unions of axis-aligned boxes on a rectilinear grid, each grid face between
//!   the solid and the outside split into two triangles, so every crease is sharp and exact.
//!   A face belongs to the plate its centroid lies in; where two plates overlap (the corner
//!   block) the mitre plane from the inner to the outer corner decides.
//!
//! Every shape comes in several triangulations ([`Sampling`]): isotropic at a given edge
//! length, anisotropic (remeshed in space stretched 3× along one axis, then unstretched:
//! triangles three times shorter along that axis), and adaptively refined (red–green
//! refinement, twice, of the faces in one half of the shape: edges 4× shorter there). For the
//! brackets the non-uniform variants are CAD-like tessellations of the grid itself: long thin
//! triangles (the extrusion direction 5× coarser) and a geometrically graded grid.
//!
//! Not part of the C API: the Rust quality report, the tests and the CLI use it.
//!
//! Why one long file: the shapes share the signed-distance primitives, the surface extraction
//! and the samplings; each shape is a short function at the end.

use crate::error::{Error, Result};
use crate::geometry::isotropic_remeshing::{RemeshParams, isotropic_remesh};
use crate::geometry::mesh::Mesh;
use glam::DVec3;
use std::collections::HashMap;
use std::collections::hash_map::Entry;

/// A mesh with a ground-truth part per face.
#[derive(Clone, Debug)]
pub struct LabelledShape {
    /// "torso uniform h=0.05" and the like.
    pub name: String,
    pub mesh: Mesh,
    /// Part of each face, an index into `part_names`.
    pub face_parts: Vec<u32>,
    pub part_names: Vec<&'static str>,
}

impl LabelledShape {
    pub fn n_parts(&self) -> usize {
        self.part_names.len()
    }
}

/// How a shape is triangulated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sampling {
    /// Isotropic triangles of about the given edge length (creases of the brackets kept).
    Uniform,
    /// Triangles 3× shorter along one axis than across it (brackets: the raw grid with the
    /// extrusion direction 5× coarser, long thin CAD triangles).
    Anisotropic,
    /// Edges 2× shorter in one half of the shape than in the other (brackets: the raw grid
    /// graded geometrically away from the corner, 0.25 × to about 3 × the edge length).
    Adaptive,
}

impl Sampling {
    fn name(self) -> &'static str {
        match self {
            Sampling::Uniform => "uniform",
            Sampling::Anisotropic => "anisotropic",
            Sampling::Adaptive => "adaptive",
        }
    }
}

// ---- signed distances -----------------------------------------------------------------

/// A signed distance (or a bound of one): negative inside.
type Sdf = Box<dyn Fn(DVec3) -> f64 + Send + Sync>;

fn sphere(c: DVec3, r: f64) -> Sdf {
    Box::new(move |p| (p - c).length() - r)
}

/// Inigo Quilez's bound for an ellipsoid (exact on the surface, a distance estimate off it).
fn ellipsoid(c: DVec3, radii: DVec3) -> Sdf {
    Box::new(move |p| {
        let q = p - c;
        let k0 = (q / radii).length();
        let k1 = (q / (radii * radii)).length();
        if k1 == 0.0 {
            -radii.min_element()
        } else {
            k0 * (k0 - 1.0) / k1
        }
    })
}

/// Distance to the segment a–b minus r.
fn capsule(a: DVec3, b: DVec3, r: f64) -> Sdf {
    Box::new(move |p| {
        let (pa, ba) = (p - a, b - a);
        let t = (pa.dot(ba) / ba.dot(ba)).clamp(0.0, 1.0);
        (pa - ba * t).length() - r
    })
}

/// A box of half extents `half` whose edges are rounded with radius `r`.
fn round_box(c: DVec3, half: DVec3, r: f64) -> Sdf {
    Box::new(move |p| {
        let q = (p - c).abs() - (half - DVec3::splat(r));
        q.max(DVec3::ZERO).length() + q.max_element().min(0.0) - r
    })
}

/// A vertical cylinder (axis through (cx, cy), from z0 to z1, radius `radius`) whose rims are
/// rounded with radius `r`.
fn rounded_cylinder(cx: f64, cy: f64, z0: f64, z1: f64, radius: f64, r: f64) -> Sdf {
    Box::new(move |p| {
        let radial = ((p.x - cx).powi(2) + (p.y - cy).powi(2)).sqrt();
        let dx = radial - (radius - r);
        let dz = (p.z - 0.5 * (z0 + z1)).abs() - (0.5 * (z1 - z0) - r);
        dx.max(dz).min(0.0) + (dx.max(0.0).powi(2) + dz.max(0.0).powi(2)).sqrt() - r
    })
}

/// A torus around the axis parallel to y through `c`: major radius `major`, tube `minor`.
fn torus_y(c: DVec3, major: f64, minor: f64) -> Sdf {
    Box::new(move |p| {
        let q = p - c;
        let ring = (q.x * q.x + q.z * q.z).sqrt() - major;
        (ring * ring + q.y * q.y).sqrt() - minor
    })
}

/// Polynomial smooth minimum (Quilez): equals min(a, b) when |a − b| ≥ k, a fillet of about
/// k/4 where the two meet; k = 0 is the plain minimum.
fn smooth_min(a: f64, b: f64, k: f64) -> f64 {
    if k <= 0.0 {
        return a.min(b);
    }
    let h = (k - (a - b).abs()).max(0.0) / k;
    a.min(b) - h * h * k * 0.25
}

fn smooth_max(a: f64, b: f64, k: f64) -> f64 {
    -smooth_min(-a, -b, k)
}

/// A solid made of named parts, each the union (plain minimum) of its primitives, the parts
/// joined by the smooth minimum with radius `blend`.
struct SdfShape {
    parts: Vec<(&'static str, Vec<Sdf>)>,
    blend: f64,
    lo: DVec3,
    hi: DVec3,
}

impl SdfShape {
    fn part_distance(&self, part: usize, p: DVec3) -> f64 {
        self.parts[part]
            .1
            .iter()
            .map(|f| f(p))
            .fold(f64::INFINITY, f64::min)
    }

    fn value(&self, p: DVec3) -> f64 {
        (0..self.parts.len())
            .map(|i| self.part_distance(i, p))
            .reduce(|a, b| smooth_min(a, b, self.blend))
            .unwrap_or(f64::INFINITY)
    }

    /// The ground truth: the part nearest to `p` (the lowest index on ties).
    fn part_of(&self, p: DVec3) -> u32 {
        let mut best = (f64::INFINITY, 0u32);
        for i in 0..self.parts.len() {
            let d = self.part_distance(i, p);
            if d < best.0 {
                best = (d, i as u32);
            }
        }
        best.1
    }

    fn gradient(&self, p: DVec3, eps: f64) -> DVec3 {
        let d = |e: DVec3| (self.value(p + e) - self.value(p - e)) / (2.0 * eps);
        DVec3::new(d(DVec3::X * eps), d(DVec3::Y * eps), d(DVec3::Z * eps))
    }

    /// Newton steps p ← p − f ∇f / |∇f|² onto the zero set.
    fn project(&self, mut p: DVec3, eps: f64) -> DVec3 {
        for _ in 0..4 {
            let f = self.value(p);
            let g = self.gradient(p, eps);
            let g2 = g.length_squared();
            if g2 < 1e-12 {
                break;
            }
            p -= g * (f / g2);
            if f.abs() < 1e-10 {
                break;
            }
        }
        p
    }
}

// ---- marching tetrahedra ---------------------------------------------------------------

/// The zero set of `f` sampled on the grid of spacing `h` over [lo, hi] (which must hold the
/// solid with a margin), by marching tetrahedra on the Kuhn triangulation of each cube (six
/// tetrahedra around its main diagonal, the same diagonals on shared faces, so the pieces fit
/// together). The level set of a piecewise linear function with no value exactly 0 is a closed
/// 2-manifold, so the result is watertight; grid values at 0 are moved to a tiny positive
/// value. Triangles face outwards (towards f > 0); vertices on the same grid edge are shared.
fn marching_tetrahedra(
    f: &(dyn Fn(DVec3) -> f64 + Sync),
    lo: DVec3,
    hi: DVec3,
    h: f64,
) -> Result<(Vec<DVec3>, Vec<[u32; 3]>)> {
    let dims = ((hi - lo) / h).ceil().as_uvec3() + glam::UVec3::ONE;
    let (nx, ny, nz) = (dims.x as usize, dims.y as usize, dims.z as usize);
    if nx * ny * nz > 50_000_000 {
        return Err(Error::too_large(format!(
            "a {nx} x {ny} x {nz} grid is too fine for the generator"
        )));
    }
    let node = |i: usize, j: usize, k: usize| i + nx * (j + ny * k);
    let at = |i: usize, j: usize, k: usize| lo + DVec3::new(i as f64, j as f64, k as f64) * h;
    let mut values = vec![0.0; nx * ny * nz];
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let v = f(at(i, j, k));
                values[node(i, j, k)] = if v == 0.0 { 1e-12 * h } else { v };
            }
        }
    }
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    let mut on_edge: HashMap<(usize, usize), u32> = HashMap::new();
    // Kuhn tetrahedra: from corner 000 along the axes in each of the 6 orders to corner 111.
    const ORDERS: [[usize; 3]; 6] = [
        [0, 1, 2],
        [0, 2, 1],
        [1, 0, 2],
        [1, 2, 0],
        [2, 0, 1],
        [2, 1, 0],
    ];
    for k in 0..nz - 1 {
        for j in 0..ny - 1 {
            for i in 0..nx - 1 {
                for order in ORDERS {
                    let mut c = [i, j, k];
                    let mut tet = [[0usize; 3]; 4];
                    tet[0] = c;
                    for (s, &axis) in order.iter().enumerate() {
                        c[axis] += 1;
                        tet[s + 1] = c;
                    }
                    let ids = tet.map(|c| node(c[0], c[1], c[2]));
                    let inside = ids.map(|v| values[v] < 0.0);
                    let n_in = inside.iter().filter(|&&b| b).count();
                    if n_in == 0 || n_in == 4 {
                        continue;
                    }
                    let grid = tet.map(|c| DVec3::new(c[0] as f64, c[1] as f64, c[2] as f64));
                    let ins: Vec<usize> = (0..4).filter(|&a| inside[a]).collect();
                    let outs: Vec<usize> = (0..4).filter(|&a| !inside[a]).collect();
                    // Edge points as (inside corner, outside corner) pairs, in cyclic order.
                    let polygon: Vec<(usize, usize)> = match (ins.len(), outs.len()) {
                        (1, 3) => outs.iter().map(|&o| (ins[0], o)).collect(),
                        (3, 1) => ins.iter().map(|&a| (a, outs[0])).collect(),
                        _ => vec![
                            (ins[0], outs[0]),
                            (ins[0], outs[1]),
                            (ins[1], outs[1]),
                            (ins[1], outs[0]),
                        ],
                    };
                    let centre =
                        |s: &[usize]| s.iter().map(|&a| grid[a]).sum::<DVec3>() / s.len() as f64;
                    let outward = centre(&outs) - centre(&ins);
                    let mut vertex_of = |(a, b): (usize, usize)| -> u32 {
                        let key = (ids[a].min(ids[b]), ids[a].max(ids[b]));
                        *on_edge.entry(key).or_insert_with(|| {
                            let (fa, fb) = (values[ids[a]], values[ids[b]]);
                            // Kept off the corners, so that no two points coincide (the
                            // orientation argument below holds for any t in (0, 1)).
                            let t = (fa / (fa - fb)).clamp(1e-3, 1.0 - 1e-3);
                            let (pa, pb) = (
                                at(tet[a][0], tet[a][1], tet[a][2]),
                                at(tet[b][0], tet[b][1], tet[b][2]),
                            );
                            positions.push(pa + (pb - pa) * t);
                            (positions.len() - 1) as u32
                        })
                    };
                    // Orientation from the edge midpoints (exact in grid units): the midpoint
                    // polygon separates the inside corners from the outside ones, and the real
                    // polygon (t in (0, 1)) cannot flip without degenerating on the way.
                    let mid = |(a, b): (usize, usize)| 0.5 * (grid[a] + grid[b]);
                    let fans: &[[usize; 3]] = if polygon.len() == 3 {
                        &[[0, 1, 2]]
                    } else {
                        &[[0, 1, 2], [0, 2, 3]]
                    };
                    for fan in fans {
                        let m = fan.map(|s| mid(polygon[s]));
                        let normal = (m[1] - m[0]).cross(m[2] - m[0]);
                        let tri = fan.map(|s| vertex_of(polygon[s]));
                        triangles.push(if normal.dot(outward) > 0.0 {
                            tri
                        } else {
                            [tri[0], tri[2], tri[1]]
                        });
                    }
                }
            }
        }
    }
    if triangles.is_empty() {
        return Err(Error::invalid_mesh(
            "the signed distance has no zero set on the grid",
        ));
    }
    Ok((positions, triangles))
}

// ---- red–green refinement ----------------------------------------------------------------

/// One round of red–green refinement: the faces `marked` says yes to are split into four at
/// their edge midpoints (placed by `place`), faces with two split edges are split into four
/// too (repeated until none is left), faces with one split edge are bisected towards it. The
/// result is conforming, closed and manifold when the input is.
fn refine_red_green(
    positions: &mut Vec<DVec3>,
    triangles: &[[u32; 3]],
    marked: impl Fn(DVec3) -> bool,
    place: impl Fn(DVec3) -> DVec3,
) -> Vec<[u32; 3]> {
    let key = |a: u32, b: u32| (a.min(b), a.max(b));
    let mut split: HashMap<(u32, u32), u32> = HashMap::new();
    let mut red = vec![false; triangles.len()];
    let mut changed = true;
    let mut first = true;
    while changed {
        changed = false;
        for (f, t) in triangles.iter().enumerate() {
            if red[f] {
                continue;
            }
            let centroid = t.iter().map(|&v| positions[v as usize]).sum::<DVec3>() / 3.0;
            let n_split = (0..3)
                .filter(|&e| split.contains_key(&key(t[e], t[(e + 1) % 3])))
                .count();
            if (first && marked(centroid)) || n_split >= 2 {
                red[f] = true;
                changed = true;
                for e in 0..3 {
                    let (a, b) = (t[e], t[(e + 1) % 3]);
                    if let Entry::Vacant(slot) = split.entry(key(a, b)) {
                        let m = place(0.5 * (positions[a as usize] + positions[b as usize]));
                        positions.push(m);
                        slot.insert((positions.len() - 1) as u32);
                    }
                }
            }
        }
        first = false;
    }
    let mut out = Vec::with_capacity(triangles.len() * 2);
    for (f, &[a, b, c]) in triangles.iter().enumerate() {
        let m = |x: u32, y: u32| split.get(&key(x, y)).copied();
        if red[f] {
            let (ab, bc, ca) = (m(a, b).unwrap(), m(b, c).unwrap(), m(c, a).unwrap());
            out.extend([[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]);
            continue;
        }
        // At most one split edge (two would have made the face red): bisect towards it.
        let t = [a, b, c];
        match (0..3).find_map(|e| m(t[e], t[(e + 1) % 3]).map(|v| (e, v))) {
            Some((e, v)) => {
                let (p, q, r) = (t[e], t[(e + 1) % 3], t[(e + 2) % 3]);
                out.extend([[p, v, r], [v, q, r]]);
            }
            None => out.push(t),
        }
    }
    out
}

// ---- organic shapes ----------------------------------------------------------------------

/// Grid spacing of the extraction relative to the target edge length.
const GRID_PER_EDGE: f64 = 0.4;
/// Stretch of the anisotropic variant.
const ANISOTROPY: f64 = 3.0;

fn build_sdf_shape(
    name: &str,
    shape: &SdfShape,
    edge: f64,
    sampling: Sampling,
    stretch_axis: usize,
    refine_half: impl Fn(DVec3) -> bool,
) -> Result<LabelledShape> {
    if !(edge > 0.0 && edge.is_finite()) {
        return Err(Error::invalid_argument(format!(
            "edge length {edge}: it must be positive"
        )));
    }
    let extent = (shape.hi - shape.lo).max_element();
    let eps = 1e-5 * extent;
    // The remesher's target: `edge`, except in the stretched space of the anisotropic variant
    // (√3 · edge there: edge / √3 along the axis and √3 · edge across it once unstretched, about
    // as many vertices as the uniform mesh) and on the coarse side of the adaptive one
    // (√2 · edge, edge / √2 on the refined side).
    let target = match sampling {
        Sampling::Uniform => edge,
        Sampling::Anisotropic => ANISOTROPY.sqrt() * edge,
        Sampling::Adaptive => std::f64::consts::SQRT_2 * edge,
    };
    let h = GRID_PER_EDGE * edge;
    let (raw_pos, raw_tris) = marching_tetrahedra(&|p| shape.value(p), shape.lo, shape.hi, h)?;
    let mut scale = DVec3::ONE;
    if sampling == Sampling::Anisotropic {
        scale[stretch_axis] = ANISOTROPY;
    }
    let stretched: Vec<DVec3> = raw_pos.iter().map(|p| *p * scale).collect();
    let raw = Mesh::new(stretched, raw_tris)?;
    let remeshed = isotropic_remesh(
        &raw,
        &RemeshParams {
            target_edge_length: target,
            iterations: 10,
            // Smooth surfaces: no creases to keep (the extraction's facets are not features).
            feature_angle_deg: 180.0,
        },
    )?;
    let mut positions: Vec<DVec3> = remeshed
        .mesh
        .positions
        .iter()
        .map(|p| shape.project(*p / scale, eps))
        .collect();
    let mut triangles = remeshed.mesh.triangles;
    if sampling == Sampling::Adaptive {
        // A midpoint moves onto the surface by about the sagitta of its edge; one that would
        // jump much further (across a thin wall) stays where it is.
        let limit = 0.25 * target;
        triangles = refine_red_green(&mut positions, &triangles, &refine_half, |p| {
            let q = shape.project(p, eps);
            if q.distance(p) < limit { q } else { p }
        });
    }
    let mesh = Mesh::new(positions, triangles)?;
    let face_parts = (0..mesh.triangles.len())
        .map(|f| shape.part_of(mesh.corners(f).iter().sum::<DVec3>() / 3.0))
        .collect();
    Ok(LabelledShape {
        name: format!("{name} {} h={edge}", sampling.name()),
        mesh,
        face_parts,
        part_names: shape.parts.iter().map(|(n, _)| *n).collect(),
    })
}

/// Torso dimensions (z up, the figure 2.6 tall, facing −y).
const TORSO_RADII: DVec3 = DVec3::new(0.34, 0.22, 0.55);
const HEAD_CENTRE: DVec3 = DVec3::new(0.0, 0.0, 0.98);
const HEAD_RADIUS: f64 = 0.24;

/// A torso (ellipsoid) with a head (sphere on a neck capsule) and four limbs (capsules):
/// parts torso, head, left arm, right arm, left leg, right leg. Genus 0. The anisotropic
/// variant is stretched along z (the limbs' axis), the adaptive one refined where x > 0.
pub fn torso(edge: f64, sampling: Sampling) -> Result<LabelledShape> {
    let shape = SdfShape {
        parts: vec![
            ("torso", vec![ellipsoid(DVec3::ZERO, TORSO_RADII)]),
            (
                "head",
                vec![
                    sphere(HEAD_CENTRE, HEAD_RADIUS),
                    capsule(DVec3::new(0.0, 0.0, 0.45), HEAD_CENTRE, 0.09),
                ],
            ),
            (
                "left arm",
                vec![capsule(
                    DVec3::new(-0.22, 0.0, 0.32),
                    DVec3::new(-0.95, 0.0, -0.25),
                    0.085,
                )],
            ),
            (
                "right arm",
                vec![capsule(
                    DVec3::new(0.22, 0.0, 0.32),
                    DVec3::new(0.95, 0.0, -0.25),
                    0.085,
                )],
            ),
            (
                "left leg",
                vec![capsule(
                    DVec3::new(-0.14, 0.0, -0.35),
                    DVec3::new(-0.24, 0.0, -1.45),
                    0.11,
                )],
            ),
            (
                "right leg",
                vec![capsule(
                    DVec3::new(0.14, 0.0, -0.35),
                    DVec3::new(0.24, 0.0, -1.45),
                    0.11,
                )],
            ),
        ],
        blend: 0.06,
        lo: DVec3::new(-1.15, -0.35, -1.65),
        hi: DVec3::new(1.15, 0.35, 1.3),
    };
    build_sdf_shape("torso", &shape, edge, sampling, 2, |p| p.x > 0.0)
}

/// Table dimensions: the top's half extents and height, the legs' inset and radius.
const TABLE_TOP_HALF: DVec3 = DVec3::new(0.8, 0.5, 0.05);
const TABLE_TOP_Z: f64 = 0.75;
const TABLE_LEG: (f64, f64, f64) = (0.68, 0.38, 0.06);

/// A table: a rounded top and four legs (capsules) — parts top, leg 1 … leg 4 (legs at
/// (−,−), (+,−), (−,+), (+,+)). Genus 0. Anisotropic: stretched along x; adaptive: refined
/// where y > 0.
pub fn table(edge: f64, sampling: Sampling) -> Result<LabelledShape> {
    let (lx, ly, lr) = TABLE_LEG;
    let leg = |sx: f64, sy: f64| {
        vec![capsule(
            DVec3::new(sx * lx, sy * ly, lr),
            // Ends inside the top (whose faces are at TABLE_TOP_Z ± 0.05).
            DVec3::new(sx * lx, sy * ly, TABLE_TOP_Z - lr + 0.03),
            lr,
        )]
    };
    let shape = SdfShape {
        parts: vec![
            (
                "top",
                vec![round_box(
                    DVec3::new(0.0, 0.0, TABLE_TOP_Z),
                    TABLE_TOP_HALF,
                    0.03,
                )],
            ),
            ("leg 1", leg(-1.0, -1.0)),
            ("leg 2", leg(1.0, -1.0)),
            ("leg 3", leg(-1.0, 1.0)),
            ("leg 4", leg(1.0, 1.0)),
        ],
        blend: 0.05,
        lo: DVec3::new(-0.9, -0.6, -0.1),
        hi: DVec3::new(0.9, 0.6, 0.9),
    };
    build_sdf_shape("table", &shape, edge, sampling, 0, |p| p.y > 0.0)
}

/// Mug dimensions: outer and inner radius, height, bottom thickness; the handle's torus.
const MUG_OUTER: f64 = 0.5;
const MUG_INNER: f64 = 0.42;
const MUG_HEIGHT: f64 = 1.0;
const MUG_BOTTOM: f64 = 0.08;
const HANDLE_CENTRE: DVec3 = DVec3::new(0.56, 0.0, 0.5);
const HANDLE_MAJOR: f64 = 0.3;
const HANDLE_MINOR: f64 = 0.065;

/// A mug: a cup (rounded cylinder with a rounded cavity open at the top) and a handle (the
/// outer part of a torus) — parts body, handle. Genus 1 (the handle's loop). Anisotropic:
/// stretched along z; adaptive: refined where x > 0 (the handle's side).
pub fn mug(edge: f64, sampling: Sampling) -> Result<LabelledShape> {
    let outer = rounded_cylinder(0.0, 0.0, 0.0, MUG_HEIGHT, MUG_OUTER, 0.04);
    let cavity = rounded_cylinder(0.0, 0.0, MUG_BOTTOM, MUG_HEIGHT + 0.5, MUG_INNER, 0.03);
    let wall = MUG_OUTER - MUG_INNER;
    let body: Sdf = Box::new(move |p| smooth_max(outer(p), -cavity(p), 0.5 * wall));
    let ring = torus_y(HANDLE_CENTRE, HANDLE_MAJOR, HANDLE_MINOR);
    // Only the part outside the middle of the wall: nothing of the handle enters the cavity.
    let handle: Sdf = Box::new(move |p| {
        let radial = (p.x * p.x + p.y * p.y).sqrt();
        ring(p).max(0.5 * (MUG_OUTER + MUG_INNER) - radial)
    });
    let shape = SdfShape {
        parts: vec![("body", vec![body]), ("handle", vec![handle])],
        blend: 0.05,
        lo: DVec3::new(-0.6, -0.6, -0.1),
        hi: DVec3::new(1.0, 0.6, 1.1),
    };
    build_sdf_shape("mug", &shape, edge, sampling, 2, |p| p.x > 0.0)
}

// ---- CAD brackets --------------------------------------------------------------------------

/// Axis-aligned boxes [lo, hi].
type Cuboid = (DVec3, DVec3);

/// The surface of a union of boxes on the rectilinear grid with lines `lines[axis]` (which
/// include every box face): each grid face between a cell inside and one outside becomes two
/// triangles facing out. Closed and manifold when no two inside cells touch along an edge or
/// a corner only (true of plates joined face to face).
fn box_union_surface(boxes: &[Cuboid], lines: [Vec<f64>; 3]) -> (Vec<DVec3>, Vec<[u32; 3]>) {
    let n = [lines[0].len(), lines[1].len(), lines[2].len()];
    let cells = [n[0] - 1, n[1] - 1, n[2] - 1];
    let inside = |c: [isize; 3]| -> bool {
        if (0..3).any(|a| c[a] < 0 || c[a] as usize >= cells[a]) {
            return false;
        }
        let centre = DVec3::from_array(std::array::from_fn(|a| {
            0.5 * (lines[a][c[a] as usize] + lines[a][c[a] as usize + 1])
        }));
        boxes
            .iter()
            .any(|(lo, hi)| centre.cmpgt(*lo).all() && centre.cmplt(*hi).all())
    };
    let mut index: HashMap<[usize; 3], u32> = HashMap::new();
    let mut positions = Vec::new();
    let mut vertex = |g: [usize; 3]| -> u32 {
        *index.entry(g).or_insert_with(|| {
            positions.push(DVec3::new(lines[0][g[0]], lines[1][g[1]], lines[2][g[2]]));
            (positions.len() - 1) as u32
        })
    };
    let mut triangles = Vec::new();
    for k in 0..cells[2] {
        for j in 0..cells[1] {
            for i in 0..cells[0] {
                let c = [i as isize, j as isize, k as isize];
                if !inside(c) {
                    continue;
                }
                for axis in 0..3 {
                    let (b, cc) = ((axis + 1) % 3, (axis + 2) % 3);
                    for side in [0usize, 1] {
                        let mut neighbour = c;
                        neighbour[axis] += if side == 1 { 1 } else { -1 };
                        if inside(neighbour) {
                            continue;
                        }
                        // The face's corners in (b, c) order b0c0, b1c0, b1c1, b0c1: normal +axis.
                        let corner = |db: usize, dc: usize| {
                            let mut g = [i, j, k];
                            g[axis] += side;
                            g[b] += db;
                            g[cc] += dc;
                            g
                        };
                        let q = [corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)]
                            .map(&mut vertex);
                        if side == 1 {
                            triangles.push([q[0], q[1], q[2]]);
                            triangles.push([q[0], q[2], q[3]]);
                        } else {
                            triangles.push([q[0], q[2], q[1]]);
                            triangles.push([q[0], q[3], q[2]]);
                        }
                    }
                }
            }
        }
    }
    (positions, triangles)
}

/// Grid lines through `stops` (sorted), each interval cut into pieces of at most `step`
/// (`grading` > 1: pieces growing by that factor away from `towards`, the first at most
/// `step`).
fn grid_lines(stops: &[f64], step: f64, grading: f64, towards: f64) -> Vec<f64> {
    let mut out = vec![stops[0]];
    for w in stops.windows(2) {
        let (a, b) = (w[0], w[1]);
        let len = b - a;
        if grading <= 1.0 {
            let pieces = (len / step).ceil().max(1.0) as usize;
            out.extend((1..=pieces).map(|i| a + len * i as f64 / pieces as f64));
            continue;
        }
        // Sizes step·g^i from the end nearer `towards`, scaled to fill the interval exactly.
        let mut sizes = vec![];
        let mut total = 0.0;
        while total < len - 1e-12 {
            let s = step * grading.powi(sizes.len() as i32);
            sizes.push(s);
            total += s;
        }
        let scale = len / total;
        if (a - towards).abs() > (b - towards).abs() {
            sizes.reverse();
        }
        let mut x = a;
        for (i, s) in sizes.iter().enumerate() {
            x = if i + 1 == sizes.len() {
                b
            } else {
                x + s * scale
            };
            out.push(x);
        }
    }
    out
}

/// Bracket dimensions: plate thickness, base length (x), depth (y), wall height (z).
const PLATE: f64 = 0.12;
const BASE_LENGTH: f64 = 1.2;
const DEPTH: f64 = 0.7;
const WALL_HEIGHT: f64 = 0.9;

fn build_bracket(
    name: &str,
    boxes: &[Cuboid],
    part_names: Vec<&'static str>,
    part_of: impl Fn(DVec3) -> u32,
    edge: f64,
    sampling: Sampling,
) -> Result<LabelledShape> {
    if !(edge > 0.0 && edge.is_finite()) {
        return Err(Error::invalid_argument(format!(
            "edge length {edge}: it must be positive"
        )));
    }
    let stops = |axis: usize| {
        let mut s: Vec<f64> = boxes.iter().flat_map(|b| [b.0[axis], b.1[axis]]).collect();
        s.sort_by(f64::total_cmp);
        s.dedup();
        s
    };
    let lines = match sampling {
        Sampling::Uniform => [0, 1, 2].map(|a| grid_lines(&stops(a), edge, 1.0, 0.0)),
        Sampling::Anisotropic => [
            grid_lines(&stops(0), edge, 1.0, 0.0),
            grid_lines(&stops(1), 5.0 * edge, 1.0, 0.0),
            grid_lines(&stops(2), edge, 1.0, 0.0),
        ],
        Sampling::Adaptive => [
            grid_lines(&stops(0), 0.25 * edge, 1.3, 0.0),
            grid_lines(&stops(1), edge, 1.0, 0.0),
            grid_lines(&stops(2), 0.25 * edge, 1.3, 0.0),
        ],
    };
    let (positions, triangles) = box_union_surface(boxes, lines);
    let mut mesh = Mesh::new(positions, triangles)?;
    if sampling == Sampling::Uniform {
        // Isotropic triangles; the 90° creases are features (30°) and stay exact.
        mesh = isotropic_remesh(
            &mesh,
            &RemeshParams {
                target_edge_length: edge,
                iterations: 10,
                feature_angle_deg: 30.0,
            },
        )?
        .mesh;
    }
    let face_parts = (0..mesh.triangles.len())
        .map(|f| part_of(mesh.corners(f).iter().sum::<DVec3>() / 3.0))
        .collect();
    Ok(LabelledShape {
        name: format!("{name} {} h={edge}", sampling.name()),
        mesh,
        face_parts,
        part_names,
    })
}

/// An L bracket: a base plate along x and a wall along z, both `PLATE` thick, extruded along y
/// — parts base, wall. In the corner block a point belongs to the wall when z > x (the mitre
/// plane from the outer to the inner corner). Genus 0, every crease a right angle.
pub fn bracket_l(edge: f64, sampling: Sampling) -> Result<LabelledShape> {
    let boxes = [
        (DVec3::ZERO, DVec3::new(BASE_LENGTH, DEPTH, PLATE)),
        (DVec3::ZERO, DVec3::new(PLATE, DEPTH, WALL_HEIGHT)),
    ];
    build_bracket(
        "bracket-L",
        &boxes,
        vec!["base", "wall"],
        |p| (p.z > p.x) as u32,
        edge,
        sampling,
    )
}

/// A U bracket (channel): a base plate and a wall at each end — parts left wall, base, right
/// wall, split in the corner blocks by the mitre planes z = x and z = L − x.
pub fn bracket_u(edge: f64, sampling: Sampling) -> Result<LabelledShape> {
    let boxes = [
        (DVec3::ZERO, DVec3::new(BASE_LENGTH, DEPTH, PLATE)),
        (DVec3::ZERO, DVec3::new(PLATE, DEPTH, WALL_HEIGHT)),
        (
            DVec3::new(BASE_LENGTH - PLATE, 0.0, 0.0),
            DVec3::new(BASE_LENGTH, DEPTH, WALL_HEIGHT),
        ),
    ];
    build_bracket(
        "bracket-U",
        &boxes,
        vec!["left wall", "base", "right wall"],
        |p| {
            if p.z > p.x {
                0
            } else if p.z > BASE_LENGTH - p.x {
                2
            } else {
                1
            }
        },
        edge,
        sampling,
    )
}

/// The quality report's set: every shape uniform at two resolutions and in its non-uniform
/// variants, at sizes the GCF method segments in seconds (about 1–3k vertices each).
pub fn ground_truth_set() -> Result<Vec<LabelledShape>> {
    use Sampling::*;
    let mut out = vec![];
    for (edge, sampling) in [
        (0.075, Uniform),
        (0.055, Uniform),
        (0.06, Anisotropic),
        (0.06, Adaptive),
    ] {
        out.push(torso(edge, sampling)?);
    }
    for (edge, sampling) in [
        (0.07, Uniform),
        (0.05, Uniform),
        (0.06, Anisotropic),
        (0.05, Adaptive),
    ] {
        out.push(table(edge, sampling)?);
    }
    for (edge, sampling) in [
        (0.07, Uniform),
        (0.055, Uniform),
        (0.06, Anisotropic),
        (0.06, Adaptive),
    ] {
        out.push(mug(edge, sampling)?);
    }
    for (edge, sampling) in [
        (0.06, Uniform),
        (0.04, Uniform),
        (0.04, Anisotropic),
        (0.08, Adaptive),
    ] {
        out.push(bracket_l(edge, sampling)?);
    }
    for (edge, sampling) in [(0.06, Uniform), (0.05, Anisotropic)] {
        out.push(bracket_u(edge, sampling)?);
    }
    Ok(out)
}
