//! Segments as meshes of their own, and the cut curves between them.
//!
//! A segment's mesh is made of the faces carrying its label, in increasing face order, and of
//! the vertices those faces reference, in increasing vertex order, so its triangles are the
//! original ones re-indexed: `vertices[local]` is the caller's vertex id, `faces[i]` the
//! caller's face id of local triangle `i`. A vertex on a cut belongs to the mesh of every
//! segment that has a face around it (its vertex label names just one of them). Faces
//! labelled `NO_LABEL` belong to no segment.
//!
//! A boundary (cut curve) is a chain of mesh edges each of which separates faces of two
//! different labels `(a, b)`, `a < b`. An edge shared by faces of more than two labels (only
//! at non-manifold edges) lies on the curve of every pair of those labels. Edges of the mesh's
//! own border (one face) are not cuts. The edges of one label pair are chained into
//! polylines that stop at every vertex where the curve does not simply continue (a vertex
//! with other than two cut edges of that pair: where three segments meet, or where the cut
//! reaches the mesh border); the rest are closed loops. A closed loop lists each vertex once
//! (its last vertex joins back to the first); an open polyline lists `edges + 1` vertices.
//! Orientation: the first edge runs the way the winding of its face in segment `a` runs
//! through it, so on a consistently oriented mesh segment `a` lies to the left of the curve
//! seen from outside (an open polyline starts at whichever end that makes it). Curves are
//! ordered by label pair, then open before closed, then by their first vertex; a closed loop
//! starts at its smallest vertex. Degenerate faces with a repeated index contribute no edge
//! there; several components simply give curves on each.

use crate::error::{Result, try_vec};
use crate::geometry::mesh::{Mesh, NO_LABEL, edge_incidences};

/// One segment as a mesh of its own.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SegmentMesh {
    /// The caller's vertex ids, increasing: local vertex `i` is `vertices[i]`.
    pub vertices: Vec<u32>,
    /// The caller's face ids, increasing: local triangle `i` is face `faces[i]`.
    pub faces: Vec<u32>,
    /// The faces' triangles in local vertex indices.
    pub triangles: Vec<[u32; 3]>,
}

/// One cut curve between segments `labels[0] < labels[1]`.
#[derive(Clone, Debug, PartialEq)]
pub struct BoundaryCurve {
    pub labels: [u32; 2],
    /// The caller's vertex ids along the curve.
    pub vertices: Vec<u32>,
    /// True for a loop (the last vertex joins the first).
    pub closed: bool,
}

/// The mesh of segment `segment` given one label per face.
pub fn segment_mesh(mesh: &Mesh, face_labels: &[u32], segment: u32) -> Result<SegmentMesh> {
    let mut local = try_vec(mesh.n_vertices(), NO_LABEL, "vertex map")?;
    let faces: Vec<u32> = (0..face_labels.len() as u32)
        .filter(|&f| face_labels[f as usize] == segment && segment != NO_LABEL)
        .collect();
    for &f in &faces {
        for &v in &mesh.triangles[f as usize] {
            local[v as usize] = 0;
        }
    }
    let mut vertices = Vec::new();
    for (v, l) in local.iter_mut().enumerate() {
        if *l == 0 {
            *l = vertices.len() as u32;
            vertices.push(v as u32);
        }
    }
    let triangles = faces
        .iter()
        .map(|&f| mesh.triangles[f as usize].map(|v| local[v as usize]))
        .collect();
    Ok(SegmentMesh {
        vertices,
        faces,
        triangles,
    })
}

/// A directed cut edge: `from -> to` follows the winding of a face of segment `labels[0]`.
#[derive(Clone, Copy)]
struct CutEdge {
    labels: [u32; 2],
    from: u32,
    to: u32,
}

/// The cut edges, one per (edge, label pair), sorted by label pair then edge.
fn cut_edges(mesh: &Mesh, face_labels: &[u32]) -> Result<Vec<CutEdge>> {
    let inc = edge_incidences(&mesh.triangles)?;
    let mut cuts = Vec::new();
    let mut i = 0;
    while i < inc.len() {
        let (a, b) = (inc[i].0, inc[i].1);
        let mut j = i;
        while j < inc.len() && inc[j].0 == a && inc[j].1 == b {
            j += 1;
        }
        // (label, first face of that label around the edge), labels distinct and increasing.
        let mut labelled: Vec<(u32, u32)> = inc[i..j]
            .iter()
            .map(|&(_, _, f)| (face_labels[f as usize], f))
            .filter(|&(l, _)| l != NO_LABEL)
            .collect();
        labelled.sort_unstable();
        labelled.dedup_by_key(|x| x.0);
        for x in 0..labelled.len() {
            for y in x + 1..labelled.len() {
                let (la, fa) = labelled[x];
                let tri = mesh.triangles[fa as usize];
                // Does face fa's winding run a -> b?
                let forward = (0..3).any(|k| tri[k] == a && tri[(k + 1) % 3] == b);
                let (from, to) = if forward { (a, b) } else { (b, a) };
                cuts.push(CutEdge {
                    labels: [la, labelled[y].0],
                    from,
                    to,
                });
            }
        }
        i = j;
    }
    cuts.sort_by_key(|c| (c.labels, c.from.min(c.to), c.from.max(c.to)));
    Ok(cuts)
}

/// Every cut curve of a segmentation given one label per face (see the module doc).
pub fn segment_boundaries(mesh: &Mesh, face_labels: &[u32]) -> Result<Vec<BoundaryCurve>> {
    let cuts = cut_edges(mesh, face_labels)?;
    let mut curves = Vec::new();
    let mut g = 0;
    while g < cuts.len() {
        let mut h = g;
        while h < cuts.len() && cuts[h].labels == cuts[g].labels {
            h += 1;
        }
        chain_group(&cuts[g..h], &mut curves);
        g = h;
    }
    Ok(curves)
}

/// Chains the cut edges of one label pair into polylines and loops.
fn chain_group(edges: &[CutEdge], curves: &mut Vec<BoundaryCurve>) {
    let labels = edges[0].labels;
    // Incidence lists: (vertex, edge index), sorted by vertex.
    let mut at: Vec<(u32, usize)> = edges
        .iter()
        .enumerate()
        .flat_map(|(e, c)| [(c.from, e), (c.to, e)])
        .collect();
    at.sort_unstable();
    let incident = |v: u32| -> &[(u32, usize)] {
        let lo = at.partition_point(|x| x.0 < v);
        let hi = at.partition_point(|x| x.0 <= v);
        &at[lo..hi]
    };
    let mut used = vec![false; edges.len()];
    let other = |e: usize, v: u32| {
        if edges[e].from == v {
            edges[e].to
        } else {
            edges[e].from
        }
    };
    // Walks from `start` along edge `e` until a vertex of degree != 2 or the start again.
    let walk = |start: u32, mut e: usize, used: &mut Vec<bool>| -> (Vec<u32>, Vec<usize>, bool) {
        let mut verts = vec![start];
        let mut path = Vec::new();
        let mut v = start;
        loop {
            used[e] = true;
            path.push(e);
            v = other(e, v);
            if v == start {
                return (verts, path, true);
            }
            verts.push(v);
            let inc = incident(v);
            if inc.len() != 2 {
                return (verts, path, false);
            }
            let next = if inc[0].1 == e { inc[1].1 } else { inc[0].1 };
            if used[next] {
                return (verts, path, false);
            }
            e = next;
        }
    };
    let mut found = Vec::new();
    // Open polylines: from every end vertex (degree != 2), in increasing vertex order.
    let mut i = 0;
    while i < at.len() {
        let v = at[i].0;
        let inc = incident(v);
        if inc.len() != 2 {
            for &(_, e) in inc {
                if !used[e] {
                    let (mut verts, path, _) = walk(v, e, &mut used);
                    orient(&mut verts, edges[path[0]], false);
                    found.push(BoundaryCurve {
                        labels,
                        vertices: verts,
                        closed: false,
                    });
                }
            }
        }
        i += inc.len();
    }
    // Closed loops: from their smallest vertex (increasing order visits it first).
    for &(v, e) in &at {
        if !used[e] {
            let (mut verts, path, closed) = walk(v, e, &mut used);
            orient(&mut verts, edges[path[0]], closed);
            found.push(BoundaryCurve {
                labels,
                vertices: verts,
                closed,
            });
        }
    }
    found.sort_by_key(|c| (c.closed, c.vertices[0]));
    curves.extend(found);
}

/// Reverses the curve when its first edge (`first`, the one walked first from `verts[0]`)
/// runs against the winding of its face in segment `labels[0]`. Open curves then start at
/// whichever end that makes; closed ones keep their start vertex.
fn orient(verts: &mut [u32], first: CutEdge, closed: bool) {
    if verts[0] == first.from {
        return;
    }
    if closed {
        verts[1..].reverse();
    } else {
        verts.reverse();
    }
}
