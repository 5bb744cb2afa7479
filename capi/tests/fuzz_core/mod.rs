//! A structure-aware property-testing loop over the C API (`gcfseg`, the C API crate), shared by the
//! bounded benchmark-style run (`examples/fuzz_ffi.rs`, `bench/run_fuzz.sh --seconds N`) and
//! the short deterministic run in the test suite (`tests/fuzz_ffi.rs`).
//!
//! cargo-fuzz needs a nightly toolchain, which this project does not use, so this is a plain
//! seeded loop: iteration `i` of seed `s` draws everything from its own SplitMix64 stream
//! (seeded from `s` and `i`), so any failing iteration is reproduced alone with
//! `--seed s --only i`. No crate: a 10-line RNG is all it needs (proptest's shrinking would
//! not apply to calls whose outcome depends on a whole mesh).
//!
//! Each iteration builds a near-valid mesh (tetrahedra, open grids, strips, UV spheres large
//! enough for the sparse solver, several components, triangle soups), mutates it (corrupted
//! indices and coordinates, NaN/inf/huge/denormal values, repeated indices, duplicate and
//! dropped faces, unreferenced vertices, coincident vertices, counts shorter than the arrays,
//! NULL arrays), and calls the API with random parameters (k, window, weights, filter,
//! thresholds, split, struct_size, memory limit, a progress callback that may cancel, refine
//! with random segment ids, getters with random buffer lengths). Buffers are always as long
//! as the lengths passed (the caller's side of the contract); everything else is fair game.
//!
//! Oracles: no crash, no panic (GCFSEG_INTERNAL_ERROR is a finding), every status a known
//! code, a message after every failure and none after a success, `*out == NULL` after a failed
//! `gcfseg_mesh_new`, labels in range (vertex labels `GCFSEG_NO_LABEL` exactly on unreferenced
//! vertices), getters never writing past the needed length, profile scalars consistent, the
//! same labels on a second handle (determinism), results kept after a failed or cancelled call.
#![allow(dead_code)]
// The oracles' `!(a <= b)` deliberately count NaN as out of order.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use gcfseg_capi::*;
use std::ffi::{CStr, c_char, c_void};

pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64, iteration: u64) -> Rng {
        let mut r =
            Rng(seed ^ iteration.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0x5851_F42D_4C95_7F2D);
        r.next();
        r
    }
    pub fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in 0..n (n > 0).
    pub fn below(&mut self, n: u64) -> u64 {
        self.next() % n.max(1)
    }
    pub fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
    pub fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn pick<T: Copy>(&mut self, items: &[T]) -> T {
        items[self.below(items.len() as u64) as usize]
    }
}

#[derive(Clone, Default)]
pub struct RawMesh {
    pub pos: Vec<f64>,
    pub tri: Vec<u32>,
}

impl RawMesh {
    fn nv(&self) -> usize {
        self.pos.len() / 3
    }
    fn nt(&self) -> usize {
        self.tri.len() / 3
    }
    fn vertex(&mut self, x: f64, y: f64, z: f64) -> u32 {
        self.pos.extend([x, y, z]);
        (self.nv() - 1) as u32
    }
    fn face(&mut self, a: u32, b: u32, c: u32) {
        self.tri.extend([a, b, c]);
    }
    fn tet(&mut self, off: [f64; 3]) {
        let b = self.nv() as u32;
        for p in [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ] {
            self.vertex(p[0] + off[0], p[1] + off[1], p[2] + off[2]);
        }
        for t in [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]] {
            self.face(b + t[0], b + t[1], b + t[2]);
        }
    }
    fn grid(&mut self, nx: u32, ny: u32, off: f64) {
        let b = self.nv() as u32;
        for j in 0..ny {
            for i in 0..nx {
                self.vertex(i as f64 + off, j as f64, 0.0);
            }
        }
        for j in 0..ny - 1 {
            for i in 0..nx - 1 {
                let a = b + j * nx + i;
                self.face(a, a + 1, a + nx + 1);
                self.face(a, a + nx + 1, a + nx);
            }
        }
    }
    /// A UV sphere (closed): `rings` >= 1 rings of `segs` >= 3 vertices plus two poles.
    fn sphere(&mut self, rings: u32, segs: u32, off: f64, stretch: f64) {
        let b = self.nv() as u32;
        self.vertex(off, 0.0, -stretch);
        for r in 0..rings {
            let phi = std::f64::consts::PI * (r + 1) as f64 / (rings + 1) as f64;
            for s in 0..segs {
                let th = 2.0 * std::f64::consts::PI * s as f64 / segs as f64;
                self.vertex(
                    off + phi.sin() * th.cos(),
                    phi.sin() * th.sin(),
                    -stretch * phi.cos(),
                );
            }
        }
        let top = self.vertex(off, 0.0, stretch);
        let ring = |r: u32, s: u32| b + 1 + r * segs + s % segs;
        for s in 0..segs {
            self.face(b, ring(0, s + 1), ring(0, s));
            self.face(top, ring(rings - 1, s), ring(rings - 1, s + 1));
        }
        for r in 0..rings - 1 {
            for s in 0..segs {
                self.face(ring(r, s), ring(r, s + 1), ring(r + 1, s + 1));
                self.face(ring(r, s), ring(r + 1, s + 1), ring(r + 1, s));
            }
        }
    }
}

fn base_mesh(rng: &mut Rng) -> RawMesh {
    let mut m = RawMesh::default();
    match rng.below(8) {
        0 => m.tet([0.0; 3]),
        1 => {
            let nx = 2 + rng.below(12) as u32;
            let ny = 2 + rng.below(6) as u32;
            m.grid(nx, ny, 0.0)
        }
        2 => m.grid(2 + rng.below(60) as u32, 2, 0.0), // a strip: boundary only
        3 => {
            let rings = 1 + rng.below(12) as u32;
            let segs = 3 + rng.below(14) as u32;
            m.sphere(rings, segs, 0.0, 1.0 + 3.0 * rng.unit())
        }
        4 => m.sphere(20 + rng.below(8) as u32, 24 + rng.below(8) as u32, 0.0, 3.0), // sparse path
        5 => {
            for c in 0..1 + rng.below(40) {
                m.tet([3.0 * c as f64, 0.0, 0.0]);
            }
        }
        6 => {
            // several components of different kinds
            m.sphere(4, 6, 0.0, 2.0);
            m.grid(4, 3, 10.0);
            m.tet([20.0, 0.0, 0.0]);
            let a = m.vertex(30.0, 0.0, 0.0);
            let b = m.vertex(31.0, 0.0, 0.0);
            let c = m.vertex(30.0, 1.0, 0.0);
            m.face(a, b, c);
        }
        _ => {
            // a triangle soup over a few vertices
            let nv = 3 + rng.below(30) as u32;
            for _ in 0..nv {
                m.vertex(rng.unit(), rng.unit(), rng.unit());
            }
            for _ in 0..1 + rng.below(60) {
                m.face(
                    rng.below(nv as u64) as u32,
                    rng.below(nv as u64) as u32,
                    rng.below(nv as u64) as u32,
                );
            }
        }
    }
    m
}

fn odd_value(rng: &mut Rng) -> f64 {
    rng.pick(&[
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        1e300,
        -1e300,
        1e154,
        1e-310,
        5e-324,
        -0.0,
        0.0,
        f64::MAX,
        f64::MIN_POSITIVE,
        1e38,
        3.5e38, // overflows f32
    ])
}

fn mutate(rng: &mut Rng, m: &mut RawMesh) {
    for _ in 0..rng.below(4) {
        let nv = m.nv().max(1) as u64;
        let nt = m.nt().max(1) as u64;
        match rng.below(13) {
            0 if !m.tri.is_empty() => {
                // an index out of range, or at the edge of the range
                let i = rng.below(m.tri.len() as u64) as usize;
                let r = rng.next() as u32;
                m.tri[i] = rng.pick(&[nv as u32, nv as u32 + 1, u32::MAX, u32::MAX - 1, r]);
            }
            1 if !m.pos.is_empty() => {
                let i = rng.below(m.pos.len() as u64) as usize;
                m.pos[i] = odd_value(rng);
            }
            2 if !m.pos.is_empty() => {
                // scale everything: huge, tiny (denormal), or flatten to one point
                let s = rng.pick(&[1e300, 1e150, 1e-300, 1e-310, 0.0, -1.0]);
                m.pos.iter_mut().for_each(|x| *x *= s);
            }
            3 if !m.tri.is_empty() => {
                // a repeated index in a triangle
                let t = rng.below(nt) as usize * 3;
                m.tri[t + 1] = m.tri[t];
                if rng.chance(0.3) {
                    m.tri[t + 2] = m.tri[t];
                }
            }
            4 if !m.tri.is_empty() => {
                // duplicate faces (possibly reversed): non-manifold edges
                for _ in 0..1 + rng.below(3) {
                    let t = rng.below(m.nt() as u64) as usize * 3;
                    let f = [m.tri[t], m.tri[t + 1], m.tri[t + 2]];
                    if rng.chance(0.5) {
                        m.face(f[0], f[1], f[2]);
                    } else {
                        m.face(f[2], f[1], f[0]);
                    }
                }
            }
            5 if m.nt() > 1 => {
                // drop faces: holes, unreferenced vertices
                for _ in 0..1 + rng.below(m.nt() as u64 / 2 + 1) {
                    if m.nt() <= 1 {
                        break;
                    }
                    let t = rng.below(m.nt() as u64) as usize * 3;
                    m.tri.drain(t..t + 3);
                }
            }
            6 => {
                // unreferenced vertices
                for _ in 0..1 + rng.below(5) {
                    m.vertex(rng.unit(), rng.unit(), rng.unit());
                }
            }
            7 if m.nv() > 1 => {
                // coincident vertices
                let (a, b) = (rng.below(nv) as usize, rng.below(nv) as usize);
                for k in 0..3 {
                    m.pos[3 * b + k] = m.pos[3 * a + k];
                }
            }
            8 if m.nv() >= 2 => {
                // a fin: a third face on an edge (non-manifold edge), or a bow tie vertex
                let a = rng.below(nv) as u32;
                let b = rng.below(nv) as u32;
                let c = m.vertex(rng.unit() * 2.0, rng.unit(), 5.0);
                m.face(a, b, c);
            }
            9 if !m.pos.is_empty() => {
                // a needle: one vertex pushed far along an axis
                let v = rng.below(nv) as usize;
                m.pos[3 * v] += 1e9;
            }
            10 => {
                // many tiny components appended
                let base = m.nv() as u32;
                for c in 0..rng.below(200) as u32 {
                    let a = m.vertex(c as f64, 100.0, 0.0);
                    let b = m.vertex(c as f64 + 0.5, 100.0, 0.0);
                    let d = m.vertex(c as f64, 101.0, 0.0);
                    m.face(a, b, d);
                }
                let _ = base;
            }
            11 if !m.tri.is_empty() => {
                // permute faces
                let n = m.nt();
                for i in (1..n).rev() {
                    let j = rng.below(i as u64 + 1) as usize;
                    for k in 0..3 {
                        m.tri.swap(3 * i + k, 3 * j + k);
                    }
                }
            }
            _ => {}
        }
    }
}

/// A pure function of the arguments: a label is valid when in range, and `NO_LABEL` exactly
/// on the vertices no face among the first `nt` references.
fn referenced(tri: &[u32], nv: usize) -> Vec<bool> {
    let mut r = vec![false; nv];
    for &v in tri {
        if (v as usize) < nv {
            r[v as usize] = true;
        }
    }
    r
}

#[derive(Default)]
pub struct Stats {
    pub iterations: u64,
    pub by_status: [u64; 11],
    pub segmented: u64,
    pub findings: Vec<String>,
}

fn last_message() -> String {
    let n = unsafe { gcfseg_last_error_message(std::ptr::null_mut(), 0) };
    let mut buf = vec![0 as c_char; n + 1];
    unsafe { gcfseg_last_error_message(buf.as_mut_ptr(), buf.len()) };
    unsafe { CStr::from_ptr(buf.as_ptr()) }
        .to_string_lossy()
        .into_owned()
}

struct Ctx<'a> {
    seed: u64,
    iteration: u64,
    stats: &'a mut Stats,
}

impl Ctx<'_> {
    fn finding(&mut self, what: String) {
        let msg = format!("seed {} iteration {}: {what}", self.seed, self.iteration);
        eprintln!("FINDING {msg}");
        self.stats.findings.push(msg);
    }
    /// Records a status, checks it is a known code, not a panic, and that the message agrees.
    fn status(&mut self, call: &str, s: gcfseg_status) -> gcfseg_status {
        let code = s as i32;
        let message = last_message();
        if (0..=10).contains(&code) {
            self.stats.by_status[code as usize] += 1;
        } else {
            self.finding(format!("{call}: unknown status {code}"));
        }
        if s == gcfseg_status::GCFSEG_INTERNAL_ERROR {
            self.finding(format!("{call}: GCFSEG_INTERNAL_ERROR: {message}"));
        } else if s == gcfseg_status::GCFSEG_OK && !message.is_empty() {
            self.finding(format!("{call}: OK but the message is '{message}'"));
        } else if s != gcfseg_status::GCFSEG_OK && message.is_empty() {
            self.finding(format!("{call}: {s:?} without a message"));
        }
        s
    }
}

struct CancelAt {
    calls: u32,
    cancel_at: u32,
    bad_fraction: bool,
    null_stage: bool,
}

unsafe extern "C" fn progress(user: *mut c_void, fraction: f32, stage: *const c_char) -> bool {
    let c = unsafe { &mut *(user as *mut CancelAt) };
    c.calls += 1;
    if !(0.0..=1.0).contains(&fraction) {
        c.bad_fraction = true;
    }
    if stage.is_null() {
        c.null_stage = true;
    }
    !(c.cancel_at > 0 && c.calls >= c.cancel_at)
}

/// Random parameters; `buf` holds them (it is larger than the struct so that a struct_size
/// above sizeof is still a valid read); `thresholds` keeps the threshold array alive.
fn random_params(
    rng: &mut Rng,
    buf: &mut [u64; 32],
    thresholds: &mut Vec<f64>,
) -> *const gcfseg_fiedler_params {
    if rng.chance(0.08) {
        return std::ptr::null();
    }
    let p = buf.as_mut_ptr() as *mut gcfseg_fiedler_params;
    unsafe { gcfseg_fiedler_params_default(p) };
    let params = unsafe { &mut *p };
    params.k = match rng.below(10) {
        0 => 0,
        1 => rng.next() as u32,
        2 => u32::MAX,
        _ => 1 + rng.below(6) as u32,
    };
    if rng.chance(0.4) {
        params.window = match rng.below(8) {
            0 => f64::NAN,
            1 => 0.0,
            2 => 1.0,
            3 => -0.5,
            4 => 1e-300,
            5 => 0.999,
            6 => f64::INFINITY,
            _ => rng.unit(),
        };
    }
    if rng.chance(0.3) {
        params.weights = rng.below(4) as u32;
    } else if rng.chance(0.5) {
        params.weights = 1;
    }
    if rng.chance(0.15) {
        params.filter = rng.below(3) as u32;
    }
    if rng.chance(0.2) {
        params.split_connected = rng.pick(&[1, 7, u32::MAX]);
    }
    if rng.chance(0.25) {
        thresholds.clear();
        let n = rng.below(5) as usize;
        let mut t = -0.5 + rng.unit() * 0.2;
        for _ in 0..n {
            t += rng.unit() * 0.3;
            thresholds.push(if rng.chance(0.1) { odd_value(rng) } else { t });
        }
        if rng.chance(0.15) {
            thresholds.reverse();
        }
        params.thresholds = if n > 0 && rng.chance(0.05) {
            std::ptr::null()
        } else {
            thresholds.as_ptr()
        };
        params.n_thresholds = n;
    }
    if rng.chance(0.1) {
        let full = std::mem::size_of::<gcfseg_fiedler_params>();
        params.struct_size = rng.pick(&[0, 1, 7, 8, 12, 16, 24, full - 4, full, full + 8, 64]);
    }
    p
}

/// One iteration: a mesh, a handle, a few calls. Returns after checking every oracle.
pub fn run_one(seed: u64, iteration: u64, stats: &mut Stats) {
    let mut rng = Rng::new(seed, iteration);
    let mut ctx = Ctx {
        seed,
        iteration,
        stats,
    };
    ctx.stats.iterations += 1;
    let mut m = base_mesh(&mut rng);
    if rng.chance(0.7) {
        mutate(&mut rng, &mut m);
    }
    // The counts passed: usually the arrays' own, sometimes shorter (never longer: the
    // arrays must hold what the counts say), sometimes zero; NULL arrays now and then.
    let mut nv = m.nv();
    let mut nt = m.nt();
    if rng.chance(0.05) {
        nv = rng.below(nv as u64 + 1) as usize;
    }
    if rng.chance(0.05) {
        nt = rng.below(nt as u64 + 1) as usize;
    }
    let null_pos = rng.chance(0.02);
    let null_tri = rng.chance(0.02);
    let use_float = rng.chance(0.15);
    let pos32: Vec<f32> = m.pos.iter().map(|&x| x as f32).collect();
    let mut handle: *mut gcfseg_mesh = std::ptr::without_provenance_mut(0x1); // must be overwritten
    let tri_ptr = if null_tri {
        std::ptr::null()
    } else {
        m.tri.as_ptr()
    };
    let s = if use_float {
        let p = if null_pos {
            std::ptr::null()
        } else {
            pos32.as_ptr()
        };
        unsafe { gcfseg_mesh_new_float(p, nv, tri_ptr, nt, &mut handle) }
    } else {
        let p = if null_pos {
            std::ptr::null()
        } else {
            m.pos.as_ptr()
        };
        unsafe { gcfseg_mesh_new(p, nv, tri_ptr, nt, &mut handle) }
    };
    let s = ctx.status("gcfseg_mesh_new", s);
    if s != gcfseg_status::GCFSEG_OK {
        if !handle.is_null() {
            ctx.finding(format!(
                "gcfseg_mesh_new failed with {s:?} but *out is not NULL"
            ));
        }
        return;
    }
    if handle.is_null() {
        ctx.finding("gcfseg_mesh_new returned OK and a NULL handle".into());
        return;
    }
    let tri = &m.tri[..3 * nt];
    let refd = referenced(tri, nv);

    let mut info = gcfseg_mesh_stats {
        struct_size: std::mem::size_of::<gcfseg_mesh_stats>(),
        ..Default::default()
    };
    ctx.status("gcfseg_mesh_info", unsafe {
        gcfseg_mesh_info(handle, &mut info)
    });
    if info.n_vertices != nv || info.n_faces != nt {
        ctx.finding(format!(
            "mesh_info counts {} {} for {nv} {nt}",
            info.n_vertices, info.n_faces
        ));
    }
    if info.n_unreferenced_vertices != refd.iter().filter(|r| !**r).count() {
        ctx.finding("mesh_info: wrong unreferenced count".into());
    }

    if rng.chance(0.1) {
        let limit = rng.pick(&[1u64, 1000, 100_000, 1 << 20, 0, u64::MAX]);
        ctx.status("gcfseg_mesh_set_memory_limit", unsafe {
            gcfseg_mesh_set_memory_limit(handle, limit)
        });
    }
    // Shared with the callback through a raw pointer, so it lives in a Box read through it.
    let cancel_box = Box::into_raw(Box::new(CancelAt {
        calls: 0,
        cancel_at: 0,
        bad_fraction: false,
        null_stage: false,
    }));
    if rng.chance(0.3) {
        let at = if rng.chance(0.5) {
            0
        } else {
            1 + rng.below(6) as u32
        };
        unsafe { (*cancel_box).cancel_at = at };
        ctx.status("gcfseg_mesh_set_progress", unsafe {
            gcfseg_mesh_set_progress(handle, Some(progress), cancel_box as *mut c_void)
        });
    }

    let mut buf = [0u64; 32];
    let mut thresholds = Vec::new();
    let params = random_params(&mut rng, &mut buf, &mut thresholds);
    if std::env::var_os("FUZZ_DUMP").is_some() {
        eprintln!(
            "mesh: nv {nv} nt {nt} float {use_float}\n pos {:?}\n tri {:?}",
            &m.pos[..3 * nv],
            tri
        );
        if !params.is_null() {
            eprintln!(
                " params {:?}\n thresholds {:?}",
                unsafe { *params },
                thresholds
            );
        }
    }
    let s = ctx.status("gcfseg_fiedler_segment", unsafe {
        gcfseg_fiedler_segment(handle, params)
    });
    if unsafe { (*cancel_box).bad_fraction || (*cancel_box).null_stage } {
        ctx.finding("progress: a fraction outside [0, 1] or a NULL stage".into());
    }
    if s == gcfseg_status::GCFSEG_CANCELLED && unsafe { (*cancel_box).cancel_at } == 0 {
        ctx.finding("CANCELLED without the callback asking".into());
    }
    let mut count = usize::MAX;
    let cs = unsafe { gcfseg_segment_count(handle, &mut count) };
    if s == gcfseg_status::GCFSEG_OK {
        ctx.stats.segmented += 1;
        if cs != gcfseg_status::GCFSEG_OK || count == 0 {
            ctx.finding(format!("segment_count after OK: {cs:?} {count}"));
        }
        check_results(&mut ctx, &mut rng, handle, nv, nt, &refd, tri, count, false);
        // determinism: a second handle with the same input and parameters
        if rng.chance(0.15) && unsafe { (*cancel_box).cancel_at } == 0 {
            let mut other = std::ptr::null_mut();
            unsafe {
                if use_float {
                    gcfseg_mesh_new_float(pos32.as_ptr(), nv, m.tri.as_ptr(), nt, &mut other);
                } else {
                    gcfseg_mesh_new(m.pos.as_ptr(), nv, m.tri.as_ptr(), nt, &mut other);
                }
                let (mut a, mut b) = (vec![0u32; nt], vec![1u32; nt]);
                gcfseg_get_labels(handle, 2, a.as_mut_ptr(), nt);
                let s2 = gcfseg_fiedler_segment(other, params);
                gcfseg_get_labels(other, 2, b.as_mut_ptr(), nt);
                if s2 != gcfseg_status::GCFSEG_OK || a != b {
                    ctx.finding(format!("a second handle gives {s2:?} or other labels"));
                }
                gcfseg_mesh_free(other);
            }
        }
    } else if cs != gcfseg_status::GCFSEG_NOT_READY {
        ctx.finding(format!(
            "segment_count after a failed first segmentation: {cs:?}"
        ));
    }

    // refine, then getters again
    if s == gcfseg_status::GCFSEG_OK && rng.chance(0.5) {
        let seg = match rng.below(4) {
            0 => rng.next() as u32,
            1 => count as u32,
            _ => rng.below(count as u64) as u32,
        };
        let mut buf2 = [0u64; 32];
        let mut th2 = Vec::new();
        let p2 = random_params(&mut rng, &mut buf2, &mut th2);
        unsafe { (*cancel_box).calls = 0 };
        let rs = ctx.status("gcfseg_fiedler_refine", unsafe {
            gcfseg_fiedler_refine(handle, seg, p2)
        });
        let mut after = usize::MAX;
        unsafe { gcfseg_segment_count(handle, &mut after) };
        if rs == gcfseg_status::GCFSEG_OK {
            if after < count {
                ctx.finding(format!(
                    "refine OK but the count fell from {count} to {after}"
                ));
            }
            check_results(&mut ctx, &mut rng, handle, nv, nt, &refd, tri, after, true);
        } else if after != count {
            ctx.finding(format!(
                "refine failed ({rs:?}) but the count changed {count} -> {after}"
            ));
        }
    }
    // The GCF API, now and then on small meshes (the metric costs n sources x iterations).
    if nv <= 300 && rng.chance(0.12) {
        gcf_calls(&mut ctx, &mut rng, handle, nv, nt, &refd);
    }
    // Quality, peaks, segment export, remeshing and homogenised segmentations (drawn last, so
    // the earlier draws of an iteration, and the iterations kept as regressions, are what they
    // were).
    evaluation_and_export_calls(&mut ctx, &mut rng, handle, nv, nt, &refd, tri, cancel_box);
    unsafe {
        gcfseg_mesh_free(handle);
        drop(Box::from_raw(cancel_box));
    }
}

/// Random GCF parameters (a short flow), a segmentation or a metric, and a distance field.
fn gcf_calls(
    ctx: &mut Ctx,
    rng: &mut Rng,
    handle: *mut gcfseg_mesh,
    nv: usize,
    nt: usize,
    refd: &[bool],
) {
    let mut p: gcfseg_gcf_params = unsafe { std::mem::zeroed() };
    unsafe { gcfseg_gcf_params_default(&mut p) };
    p.k = match rng.below(8) {
        0 => 0,
        1 => rng.next() as u32,
        _ => 1 + rng.below(5) as u32,
    };
    p.iterations = rng.below(4) as u32;
    p.threads = 1 + rng.below(2) as u32;
    if rng.chance(0.3) {
        p.initial_metric = rng.below(5) as u32;
    }
    if rng.chance(0.3) {
        p.mode = rng.below(4) as u32;
    }
    if rng.chance(0.2) {
        p.landmarks = rng.pick(&[1, 2, 3, 1000, u32::MAX]);
    }
    if rng.chance(0.15) {
        p.time_step = odd_value(rng);
    }
    if rng.chance(0.1) {
        p.sigma = odd_value(rng).abs();
    }
    if rng.chance(0.1) {
        p.tolerance = rng.pick(&[-1.0, 0.5, f64::NAN]);
    }
    if rng.chance(0.1) {
        p.dims = rng.pick(&[1, 2, 50, u32::MAX]);
    }
    if rng.chance(0.05) {
        p.struct_size = rng.pick(&[0, 8, std::mem::size_of::<gcfseg_gcf_params>() + 8]);
    }
    let metric_only = rng.chance(0.3);
    let s = if metric_only {
        ctx.status("gcfseg_compute_gcf_metric", unsafe {
            gcfseg_compute_gcf_metric(handle, &p)
        })
    } else {
        ctx.status("gcfseg_gcf_segment", unsafe {
            gcfseg_gcf_segment(handle, &p)
        })
    };
    if s == gcfseg_status::GCFSEG_OK {
        let mut count = 0usize;
        if unsafe { gcfseg_segment_count(handle, &mut count) } == gcfseg_status::GCFSEG_OK {
            let mut fl = vec![u32::MAX; nt];
            let mut vl = vec![u32::MAX; nv];
            unsafe {
                gcfseg_get_labels(handle, 2, fl.as_mut_ptr(), nt);
                gcfseg_get_labels(handle, 1, vl.as_mut_ptr(), nv);
            }
            if let Some(f) = fl.iter().position(|&l| l as usize >= count) {
                ctx.finding(format!("GCF: face {f} label {} of {count}", fl[f]));
            }
            if let Some(v) = (0..nv).find(|&v| {
                refd[v] != (vl[v] != NO_LABEL_U32) || (refd[v] && vl[v] as usize >= count)
            }) {
                ctx.finding(format!("GCF: vertex {v} label {} of {count}", vl[v]));
            }
        }
        if !metric_only {
            gcf_spectrum_calls(ctx, rng, handle, nv);
        }
    }
    let source = if rng.chance(0.2) {
        rng.next() as u32
    } else {
        rng.below(nv as u64) as u32
    };
    let len = if rng.chance(0.1) {
        rng.below(nv as u64) as usize
    } else {
        nv
    };
    let mut d = vec![-7.0f64; len + 2];
    let s = ctx.status("gcfseg_gcf_distance", unsafe {
        gcfseg_gcf_distance(handle, source, &p, d.as_mut_ptr(), len)
    });
    if d[len..].iter().any(|&x| x != -7.0) {
        ctx.finding("gcf_distance wrote past the buffer".into());
    }
    // Not checked: the sign. The heat method and the flow can leave small negative values
    // on triangle soups (seed 777 iterations 5511, 5936); NaN or -inf would be a finding.
    if s == gcfseg_status::GCFSEG_OK
        && d[..nv]
            .iter()
            .any(|&x| x.is_nan() || x == f64::NEG_INFINITY)
    {
        let v = d[..nv]
            .iter()
            .position(|&x| x.is_nan() || x == f64::NEG_INFINITY)
            .unwrap();
        ctx.finding(format!(
            "gcf_distance from {source}: {} at vertex {v} (iterations {}, metric {}, time_step {})",
            d[v], p.iterations, p.initial_metric, p.time_step
        ));
    }
}

/// Sentinel of the output buffers: whatever a call writes past a length is a finding.
const GUARD_U32: u32 = 0xDEAD_BEEF;

/// A random capacity around `needed`: exact, one short, zero or larger.
fn capacity(rng: &mut Rng, needed: usize) -> usize {
    match rng.below(6) {
        0 => needed.saturating_sub(1),
        1 => 0,
        2 => needed + 1 + rng.below(3) as usize,
        _ => needed,
    }
}

/// A struct_size: the right one usually, else 0, a few bytes, a prefix or larger.
fn struct_size(rng: &mut Rng, full: usize) -> usize {
    if rng.chance(0.85) {
        full
    } else {
        rng.pick(&[0, 1, 7, 8, 16, full - 8, full + 8])
    }
}

/// gcfseg_compare_segmentations, gcfseg_get_fiedler_peaks, gcfseg_get_segment_mesh,
/// gcfseg_get_boundaries, gcfseg_isotropic_remesh, gcfseg_mesh_get_geometry, the remesh
/// parameters and the two homogenised segmentations, with random arguments. Oracles: a known
/// status and a message as always, nothing written past a capacity or a struct_size, results
/// in range, `*out` NULL after a failed remeshing, a cancel only when the callback asked.
#[allow(clippy::too_many_arguments)]
fn evaluation_and_export_calls(
    ctx: &mut Ctx,
    rng: &mut Rng,
    handle: *mut gcfseg_mesh,
    nv: usize,
    nt: usize,
    refd: &[bool],
    tri: &[u32],
    cancel_box: *mut CancelAt,
) {
    use gcfseg_status::*;
    // Quality: labels of any values, counts off by one, NULL arrays, struct sizes.
    if rng.chance(0.3) {
        let n = match rng.below(8) {
            0 => nt.saturating_sub(1),
            1 => nt + 1,
            _ => nt,
        };
        let labels = |rng: &mut Rng| -> Vec<u32> {
            let k = 1 + rng.below(4) as u32;
            (0..n.max(1))
                .map(|_| {
                    if rng.chance(0.02) {
                        rng.next() as u32
                    } else {
                        rng.below(k as u64) as u32
                    }
                })
                .collect()
        };
        let (a, b) = (labels(rng), labels(rng));
        let full = std::mem::size_of::<gcfseg_quality>();
        let mut buf = vec![0xA5u8; full + 16];
        let size = struct_size(rng, full);
        unsafe { *(buf.as_mut_ptr() as *mut usize) = size };
        let pa = if rng.chance(0.03) {
            std::ptr::null()
        } else {
            a.as_ptr()
        };
        let out = if rng.chance(0.03) {
            std::ptr::null_mut()
        } else {
            buf.as_mut_ptr() as *mut gcfseg_quality
        };
        let s = ctx.status("gcfseg_compare_segmentations", unsafe {
            gcfseg_compare_segmentations(handle, pa, b.as_ptr(), n, out)
        });
        let written = size.min(full).max(std::mem::size_of::<usize>());
        if buf[written..].iter().any(|&x| x != 0xA5) {
            ctx.finding(format!("compare: written past struct_size {size}"));
        }
        if s == GCFSEG_OK {
            if n != nt || pa.is_null() || size < 8 {
                ctx.finding(format!(
                    "compare OK with n {n} of {nt}, NULL a {}, size {size}",
                    pa.is_null()
                ));
            }
            if size == full {
                let q = unsafe { &*(buf.as_ptr() as *const gcfseg_quality) };
                let unit = |x: f64| (0.0..=1.0 + 1e-12).contains(&x);
                if !(unit(q.rand_index_error)
                    && unit(q.hamming_distance)
                    && unit(q.gce)
                    && unit(q.lce)
                    && q.lce <= q.gce + 1e-12
                    && q.cut_discrepancy >= 0.0)
                {
                    ctx.finding(format!(
                        "compare: measures out of range: RI {} H {} GCE {} LCE {} CD {}",
                        q.rand_index_error, q.hamming_distance, q.gce, q.lce, q.cut_discrepancy
                    ));
                }
                if a == b
                    && (q.rand_index_error != 0.0
                        || q.hamming_distance != 0.0
                        || q.cut_discrepancy != 0.0)
                {
                    ctx.finding("compare: identical labelings not at 0".into());
                }
            }
        } else if s == GCFSEG_INTERNAL_ERROR {
            // reported by ctx.status
        } else if n == nt && !pa.is_null() && !out.is_null() && size >= 8 {
            ctx.finding(format!("compare of valid arguments: {s:?}"));
        }
    }

    let mut count = 0usize;
    let segmented = unsafe { gcfseg_segment_count(handle, &mut count) } == GCFSEG_OK;

    // Peaks of a random component, with a random capacity.
    if rng.chance(0.2) {
        let mut pk: gcfseg_fiedler_peaks = unsafe { std::mem::zeroed() };
        pk.struct_size = std::mem::size_of::<gcfseg_fiedler_peaks>();
        let c = if rng.chance(0.8) {
            0
        } else {
            rng.pick(&[1, 2, usize::MAX])
        };
        let s = ctx.status("gcfseg_get_fiedler_peaks", unsafe {
            gcfseg_get_fiedler_peaks(handle, c, &mut pk)
        });
        if s == GCFSEG_OK {
            let n = pk.n_peaks;
            let cap = capacity(rng, n);
            let mut pos = vec![GUARD_U32; cap + 1];
            let mut prom = vec![-7.0f64; cap + 1];
            pk.capacity = cap;
            pk.positions = pos.as_mut_ptr();
            pk.prominences = prom.as_mut_ptr();
            let s = ctx.status("gcfseg_get_fiedler_peaks", unsafe {
                gcfseg_get_fiedler_peaks(handle, c, &mut pk)
            });
            if (s == GCFSEG_OK) != (cap >= n) {
                ctx.finding(format!("peaks with capacity {cap} of {n}: {s:?}"));
            }
            if pos[n.min(cap)..].iter().any(|&x| x != GUARD_U32)
                || prom[n.min(cap)..].iter().any(|&x| x != -7.0)
            {
                ctx.finding("peaks written past the needed length".into());
            }
            if s == GCFSEG_OK && prom[..n].windows(2).any(|w| !(w[1] <= w[0])) {
                ctx.finding(format!(
                    "peaks: prominences not non-increasing: {:?}",
                    &prom[..n]
                ));
            }
        }
    }

    // One segment as a mesh, with random capacities.
    if segmented && rng.chance(0.3) {
        let seg = if rng.chance(0.85) {
            rng.below(count as u64) as u32
        } else {
            rng.pick(&[count as u32, u32::MAX])
        };
        let mut sm: gcfseg_segment_mesh = unsafe { std::mem::zeroed() };
        sm.struct_size = struct_size(rng, std::mem::size_of::<gcfseg_segment_mesh>());
        let s = ctx.status("gcfseg_get_segment_mesh", unsafe {
            gcfseg_get_segment_mesh(handle, seg, &mut sm)
        });
        if (s == GCFSEG_OK) != ((seg as usize) < count && sm.struct_size >= 8) {
            ctx.finding(format!(
                "segment_mesh {seg} of {count}, struct_size {}: {s:?}",
                sm.struct_size
            ));
        }
        if s == GCFSEG_OK && sm.struct_size == std::mem::size_of::<gcfseg_segment_mesh>() {
            let (n_v, n_f) = (sm.n_vertices, sm.n_faces);
            let (cv, cf) = (capacity(rng, n_v), capacity(rng, n_f));
            let mut v = vec![GUARD_U32; cv + 1];
            let mut f = vec![GUARD_U32; cf + 1];
            let mut t = vec![GUARD_U32; 3 * cf + 3];
            sm.vertices = v.as_mut_ptr();
            sm.vertex_capacity = cv;
            sm.faces = f.as_mut_ptr();
            sm.triangles = t.as_mut_ptr();
            sm.face_capacity = cf;
            let s = ctx.status("gcfseg_get_segment_mesh", unsafe {
                gcfseg_get_segment_mesh(handle, seg, &mut sm)
            });
            if (s == GCFSEG_OK) != (cv >= n_v && cf >= n_f) {
                ctx.finding(format!(
                    "segment_mesh capacities {cv}/{n_v} {cf}/{n_f}: {s:?}"
                ));
            }
            if s != GCFSEG_OK {
                if v[0] != GUARD_U32 || f[0] != GUARD_U32 || t[0] != GUARD_U32 {
                    ctx.finding("segment_mesh wrote arrays on a failure".into());
                }
            } else {
                if v[n_v..].iter().any(|&x| x != GUARD_U32)
                    || f[n_f..].iter().any(|&x| x != GUARD_U32)
                    || t[3 * n_f..].iter().any(|&x| x != GUARD_U32)
                {
                    ctx.finding("segment_mesh written past the counts".into());
                }
                let mut fl = vec![u32::MAX; nt];
                unsafe { gcfseg_get_labels(handle, 2, fl.as_mut_ptr(), nt) };
                if v[..n_v]
                    .iter()
                    .any(|&x| x as usize >= nv || !refd[x as usize])
                    || v[..n_v].windows(2).any(|w| w[0] >= w[1])
                    || f[..n_f]
                        .iter()
                        .any(|&x| x as usize >= nt || fl[x as usize] != seg)
                    || t[..3 * n_f].iter().any(|&x| x as usize >= n_v)
                {
                    ctx.finding(format!("segment_mesh {seg}: ids out of range or order"));
                } else {
                    // Re-indexed triangles are the caller's triangles.
                    for (j, &face) in f[..n_f].iter().enumerate() {
                        for k in 0..3 {
                            if v[t[3 * j + k] as usize] != tri[3 * face as usize + k] {
                                ctx.finding(format!(
                                    "segment_mesh {seg}: face {face} re-indexed wrongly"
                                ));
                                break;
                            }
                        }
                    }
                }
            }
        }
    }

    // The cut curves, with random capacities.
    if segmented && rng.chance(0.3) {
        let mut bd: gcfseg_boundaries = unsafe { std::mem::zeroed() };
        bd.struct_size = std::mem::size_of::<gcfseg_boundaries>();
        let s = ctx.status("gcfseg_get_boundaries", unsafe {
            gcfseg_get_boundaries(handle, &mut bd)
        });
        if s == GCFSEG_OK {
            let (n_c, n_p) = (bd.n_curves, bd.n_points);
            let (cc, cp) = (capacity(rng, n_c), capacity(rng, n_p));
            let mut labels = vec![GUARD_U32; 2 * cc + 2];
            let mut closed = vec![GUARD_U32; cc + 1];
            let mut counts = vec![usize::MAX; cc + 1];
            let mut points = vec![GUARD_U32; cp + 1];
            bd.labels = labels.as_mut_ptr();
            bd.closed = closed.as_mut_ptr();
            bd.point_counts = counts.as_mut_ptr();
            bd.curve_capacity = cc;
            bd.points = points.as_mut_ptr();
            bd.point_capacity = cp;
            let s = ctx.status("gcfseg_get_boundaries", unsafe {
                gcfseg_get_boundaries(handle, &mut bd)
            });
            if (s == GCFSEG_OK) != (cc >= n_c && cp >= n_p) {
                ctx.finding(format!(
                    "boundaries capacities {cc}/{n_c} {cp}/{n_p}: {s:?}"
                ));
            }
            if s == GCFSEG_OK {
                if labels[2 * n_c..].iter().any(|&x| x != GUARD_U32)
                    || points[n_p..].iter().any(|&x| x != GUARD_U32)
                    || counts[n_c..].iter().any(|&x| x != usize::MAX)
                {
                    ctx.finding("boundaries written past the counts".into());
                }
                if counts[..n_c].iter().sum::<usize>() != n_p
                    || (0..n_c).any(|i| {
                        !(labels[2 * i] < labels[2 * i + 1] && (labels[2 * i + 1] as usize) < count)
                            || closed[i] > 1
                    })
                    || points[..n_p]
                        .iter()
                        .any(|&x| x as usize >= nv || !refd[x as usize])
                {
                    ctx.finding("boundaries: counts, labels or points out of range".into());
                }
            } else if labels[0] != GUARD_U32 || points[0] != GUARD_U32 {
                ctx.finding("boundaries wrote arrays on a failure".into());
            }
        }
    }

    // Remeshing, and the homogenised segmentations, on small meshes (the remesher's cost
    // grows with the surface at L; L is drawn relative to the mesh's size).
    if nv > 400 || !rng.chance(0.12) {
        return;
    }
    let mut rp: gcfseg_remesh_params = unsafe { std::mem::zeroed() };
    unsafe {
        gcfseg_remesh_params_default_sized(&mut rp, std::mem::size_of::<gcfseg_remesh_params>())
    };
    let mut info = gcfseg_mesh_stats {
        struct_size: std::mem::size_of::<gcfseg_mesh_stats>(),
        ..Default::default()
    };
    unsafe { gcfseg_mesh_info(handle, &mut info) };
    let diag = info.bbox_diagonal;
    // A limit of 8 MB (about 40 000 expected faces) keeps each call short: a needle to a
    // coordinate of 1e9 remeshed at the default length is a legitimate job of millions of
    // faces (seed 11 iteration 2106), which the limit refuses before allocating.
    if rng.chance(0.9) {
        unsafe { gcfseg_mesh_set_memory_limit(handle, 8 << 20) };
    }
    rp.target_edge_length = match rng.below(10) {
        0 => 0.0,
        1 => odd_value(rng),
        2 => -1.0,
        3 => 1e-300,
        _ => diag * (0.08 + 0.3 * rng.unit()),
    };
    rp.iterations = match rng.below(10) {
        0 => 0,
        // Cancelled below, or refused by the size check: never run to the end.
        1 if unsafe { (*cancel_box).cancel_at } > 0 => u32::MAX,
        _ => 1 + rng.below(3) as u32,
    };
    if rng.chance(0.15) {
        rp.feature_angle_deg = rng.pick(&[f64::NAN, -1.0, 0.0, 180.0, 181.0, f64::INFINITY]);
    }
    rp.struct_size = struct_size(rng, std::mem::size_of::<gcfseg_remesh_params>());
    let valid =
        rp.struct_size >= 8 && rp.struct_size <= std::mem::size_of::<gcfseg_remesh_params>();
    unsafe { (*cancel_box).calls = 0 };
    let forever = rp.iterations == u32::MAX && rp.struct_size >= 24;
    if std::env::var_os("FUZZ_DUMP").is_some() {
        eprintln!(" remesh params {rp:?}");
    }
    match rng.below(3) {
        0 => {
            let mut out: *mut gcfseg_mesh = std::ptr::without_provenance_mut(0x1);
            let s = ctx.status("gcfseg_isotropic_remesh", unsafe {
                gcfseg_isotropic_remesh(handle, &rp, &mut out)
            });
            if s != GCFSEG_OK {
                if !out.is_null() {
                    ctx.finding(format!(
                        "isotropic_remesh failed ({s:?}) but *out is not NULL"
                    ));
                }
            } else if out.is_null() {
                ctx.finding("isotropic_remesh OK with a NULL handle".into());
            } else {
                if forever {
                    ctx.finding("isotropic_remesh of u32::MAX rounds returned OK".into());
                }
                let mut ri = gcfseg_mesh_stats {
                    struct_size: std::mem::size_of::<gcfseg_mesh_stats>(),
                    ..Default::default()
                };
                ctx.status("gcfseg_mesh_info", unsafe {
                    gcfseg_mesh_info(out, &mut ri)
                });
                let mut pos = vec![f64::NAN; 3 * ri.n_vertices + 1];
                let mut t = vec![GUARD_U32; 3 * ri.n_faces + 1];
                let short = rng.chance(0.2) as usize;
                let s = ctx.status("gcfseg_mesh_get_geometry", unsafe {
                    gcfseg_mesh_get_geometry(
                        out,
                        pos.as_mut_ptr(),
                        3 * ri.n_vertices - short,
                        t.as_mut_ptr(),
                        3 * ri.n_faces,
                    )
                });
                if (s == GCFSEG_OK) == (short == 1) {
                    ctx.finding(format!("get_geometry with a buffer {short} short: {s:?}"));
                }
                if s == GCFSEG_OK
                    && (pos[..3 * ri.n_vertices].iter().any(|x| !x.is_finite())
                        || t[..3 * ri.n_faces]
                            .iter()
                            .any(|&x| x as usize >= ri.n_vertices)
                        || t[3 * ri.n_faces] != GUARD_U32
                        || ri.n_unreferenced_vertices != 0)
                {
                    ctx.finding(
                        "remeshed geometry: non-finite, out of range or unreferenced".into(),
                    );
                }
                unsafe { gcfseg_mesh_free(out) };
            }
        }
        1 => {
            let mut buf = [0u64; 32];
            let mut th = Vec::new();
            let p = random_params(rng, &mut buf, &mut th);
            let s = ctx.status("gcfseg_fiedler_segment_homogenised", unsafe {
                gcfseg_fiedler_segment_homogenised(handle, p, &rp)
            });
            homogenised_result(
                ctx, handle, nv, nt, refd, s, segmented, count, forever, "fiedler",
            );
        }
        _ => {
            let mut p: gcfseg_gcf_params = unsafe { std::mem::zeroed() };
            unsafe { gcfseg_gcf_params_default(&mut p) };
            p.k = match rng.below(6) {
                0 => 0,
                1 => u32::MAX,
                _ => 1 + rng.below(4) as u32,
            };
            p.mode = if rng.chance(0.9) {
                gcfseg_metric_mode::GCFSEG_MODE_LANDMARK as u32
            } else {
                rng.below(4) as u32
            };
            p.landmarks = 1 + rng.below(8) as u32;
            p.iterations = rng.below(3) as u32;
            p.threads = 1 + rng.below(2) as u32;
            if rng.chance(0.1) {
                p.time_step = odd_value(rng);
            }
            let s = ctx.status("gcfseg_gcf_segment_homogenised", unsafe {
                gcfseg_gcf_segment_homogenised(handle, &p, &rp)
            });
            homogenised_result(
                ctx, handle, nv, nt, refd, s, segmented, count, forever, "gcf",
            );
        }
    }
    if !valid && unsafe { (*cancel_box).calls } > 0 {
        ctx.finding(format!(
            "remesh params of struct_size {} reached the work",
            rp.struct_size
        ));
    }
}

/// After a homogenised segmentation: labels in range on success, the earlier result kept on
/// failure.
#[allow(clippy::too_many_arguments)]
fn homogenised_result(
    ctx: &mut Ctx,
    handle: *mut gcfseg_mesh,
    nv: usize,
    nt: usize,
    refd: &[bool],
    s: gcfseg_status,
    segmented_before: bool,
    count_before: usize,
    forever: bool,
    which: &str,
) {
    let mut count = 0usize;
    let cs = unsafe { gcfseg_segment_count(handle, &mut count) };
    if s == gcfseg_status::GCFSEG_OK {
        if forever {
            ctx.finding(format!(
                "{which} homogenised of u32::MAX rounds returned OK"
            ));
        }
        let mut fl = vec![u32::MAX; nt];
        let mut vl = vec![u32::MAX; nv];
        unsafe {
            gcfseg_get_labels(handle, 2, fl.as_mut_ptr(), nt);
            gcfseg_get_labels(handle, 1, vl.as_mut_ptr(), nv);
        }
        if cs != gcfseg_status::GCFSEG_OK
            || count == 0
            || fl.iter().any(|&l| l as usize >= count)
            || (0..nv)
                .any(|v| refd[v] != (vl[v] != NO_LABEL_U32) || (refd[v] && vl[v] as usize >= count))
        {
            ctx.finding(format!(
                "{which} homogenised: labels out of range ({count} segments)"
            ));
        }
        let mut seen = vec![false; count];
        fl.iter().for_each(|&l| seen[l as usize] = true);
        if seen.iter().any(|&x| !x) {
            ctx.finding(format!("{which} homogenised: a segment without a face"));
        }
    } else if (cs == gcfseg_status::GCFSEG_OK) != segmented_before
        || (segmented_before && count != count_before)
    {
        ctx.finding(format!(
            "{which} homogenised failed ({s:?}) and changed the result"
        ));
    }
}

/// After a GCF segmentation: the component count and each component's spectrum (the evidence
/// of its k) into buffers with guard words, sometimes too short.
fn gcf_spectrum_calls(ctx: &mut Ctx, rng: &mut Rng, handle: *mut gcfseg_mesh, nv: usize) {
    let mut count = 0usize;
    let s = ctx.status("gcfseg_gcf_component_count", unsafe {
        gcfseg_gcf_component_count(handle, &mut count)
    });
    if s != gcfseg_status::GCFSEG_OK {
        ctx.finding(format!(
            "gcf_component_count after a GCF segmentation: {s:?}"
        ));
        return;
    }
    for c in 0..count.min(3) + 1 {
        const GUARD: f64 = -12345.0;
        let capacity = if rng.chance(0.2) {
            rng.below(11) as usize
        } else {
            64
        };
        let mut ev = vec![GUARD; capacity + 2];
        let mut gaps = vec![GUARD; capacity + 2];
        let mut sp: gcfseg_gcf_spectrum = unsafe { std::mem::zeroed() };
        sp.struct_size = std::mem::size_of::<gcfseg_gcf_spectrum>();
        sp.capacity = capacity;
        sp.eigenvalues = ev.as_mut_ptr();
        sp.gaps = gaps.as_mut_ptr();
        let s = ctx.status("gcfseg_get_gcf_spectrum", unsafe {
            gcfseg_get_gcf_spectrum(handle, c, &mut sp)
        });
        if ev[capacity..]
            .iter()
            .chain(&gaps[capacity..])
            .any(|&x| x != GUARD)
        {
            ctx.finding("get_gcf_spectrum wrote past the buffer".into());
        }
        let expected = if c == count {
            gcfseg_status::GCFSEG_INVALID_ARGUMENT
        } else if capacity < sp.n_eigenvalues {
            gcfseg_status::GCFSEG_BUFFER_TOO_SMALL
        } else {
            gcfseg_status::GCFSEG_OK
        };
        if s != expected {
            ctx.finding(format!(
                "get_gcf_spectrum({c} of {count}): {s:?}, expected {expected:?}"
            ));
        } else if s == gcfseg_status::GCFSEG_OK
            && (sp.k == 0
                || sp.k > sp.n_vertices
                || sp.n_vertices > nv
                || sp.automatic_k > sp.k
                || sp.eigengap_k == 0
                || sp.eigengap_k > sp.max_k.max(1)
                || ev[..sp.n_eigenvalues].iter().any(|x| !x.is_finite()))
        {
            ctx.finding(format!(
                "get_gcf_spectrum({c}): k {} automatic {} eigengap {} of {} vertices, eigenvalues {:?}",
                sp.k,
                sp.automatic_k,
                sp.eigengap_k,
                sp.n_vertices,
                &ev[..sp.n_eigenvalues.min(capacity)]
            ));
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn check_results(
    ctx: &mut Ctx,
    rng: &mut Rng,
    handle: *mut gcfseg_mesh,
    nv: usize,
    nt: usize,
    refd: &[bool],
    tri: &[u32],
    count: usize,
    refined: bool,
) {
    const GUARD: u32 = 0xDEAD_BEEF;
    // labels: exact length plus guard words, or a random shorter length
    let mut vl = vec![GUARD; nv + 4];
    let short = rng.chance(0.1) && nv > 0;
    let len = if short {
        rng.below(nv as u64) as usize
    } else {
        nv
    };
    let s = ctx.status("gcfseg_get_labels", unsafe {
        gcfseg_get_labels(handle, 1, vl.as_mut_ptr(), len)
    });
    if short {
        if s != gcfseg_status::GCFSEG_BUFFER_TOO_SMALL || vl.iter().any(|&l| l != GUARD) {
            ctx.finding(format!("get_labels into {len} < {nv}: {s:?} or written"));
        }
    } else if s != gcfseg_status::GCFSEG_OK || vl[nv..].iter().any(|&l| l != GUARD) {
        ctx.finding(format!("get_labels(vertex): {s:?} or written past the end"));
    } else {
        for v in 0..nv {
            let l = vl[v];
            if refd[v] != (l != NO_LABEL_U32) || (l != NO_LABEL_U32 && l as usize >= count) {
                ctx.finding(format!(
                    "vertex {v} label {l} (referenced {}, count {count})",
                    refd[v]
                ));
                break;
            }
        }
    }
    let mut fl = vec![GUARD; nt + 4];
    let s = ctx.status("gcfseg_get_labels", unsafe {
        gcfseg_get_labels(handle, 2, fl.as_mut_ptr(), nt)
    });
    if s != gcfseg_status::GCFSEG_OK || fl[nt..].iter().any(|&l| l != GUARD) {
        ctx.finding(format!("get_labels(face): {s:?} or written past the end"));
    } else if let Some(f) = (0..nt).find(|&f| fl[f] as usize >= count) {
        ctx.finding(format!("face {f} label {} >= count {count}", fl[f]));
    }
    let _ = tri;
    let mut fv = vec![f64::from_bits(0x7FF8_DEAD_BEEF_0000); nv + 2];
    let s = ctx.status("gcfseg_get_fiedler_vector", unsafe {
        gcfseg_get_fiedler_vector(handle, fv.as_mut_ptr(), nv)
    });
    if s != gcfseg_status::GCFSEG_OK
        || fv[nv..]
            .iter()
            .any(|x| x.to_bits() != 0x7FF8_DEAD_BEEF_0000)
    {
        ctx.finding(format!("get_fiedler_vector: {s:?} or written past the end"));
    } else if !refined {
        // finite exactly on the referenced vertices (after a refinement: NaN outside it)
        if let Some(v) = (0..nv).find(|&v| fv[v].is_finite() != refd[v]) {
            ctx.finding(format!(
                "Fiedler value {} at vertex {v} (referenced {})",
                fv[v], refd[v]
            ));
        }
    }
    let mut nc = 0usize;
    ctx.status("gcfseg_fiedler_component_count", unsafe {
        gcfseg_fiedler_component_count(handle, &mut nc)
    });
    let c = if rng.chance(0.1) {
        nc + rng.below(3) as usize
    } else {
        rng.below(nc.max(1) as u64) as usize
    };
    let mut prof: gcfseg_fiedler_profile = unsafe { std::mem::zeroed() };
    prof.struct_size = std::mem::size_of::<gcfseg_fiedler_profile>();
    let s = ctx.status("gcfseg_get_fiedler_profile", unsafe {
        gcfseg_get_fiedler_profile(handle, c, &mut prof)
    });
    if c >= nc {
        if s != gcfseg_status::GCFSEG_INVALID_ARGUMENT {
            ctx.finding(format!("profile of component {c} of {nc}: {s:?}"));
        }
        return;
    }
    if s != gcfseg_status::GCFSEG_OK
        || prof.n_vertices == 0
        || prof.n_vertices > nv
        || prof.window == 0
    {
        ctx.finding(format!(
            "profile scalars: {s:?} n {} window {}",
            prof.n_vertices, prof.window
        ));
        return;
    }
    let n = prof.n_vertices;
    let cap = if rng.chance(0.15) {
        rng.below(n as u64) as usize
    } else {
        n
    };
    let mut verts = vec![u32::MAX; cap + 1];
    let mut sorted = vec![0.0; cap + 1];
    let mut cuts = vec![u32::MAX; prof.n_cuts + 1];
    let mut th = vec![0.0; prof.n_cuts + 1];
    prof.capacity = cap;
    prof.vertices = verts.as_mut_ptr();
    prof.sorted = sorted.as_mut_ptr();
    prof.cut_capacity = prof.n_cuts;
    prof.cut_positions = cuts.as_mut_ptr();
    prof.thresholds = th.as_mut_ptr();
    let s = ctx.status("gcfseg_get_fiedler_profile", unsafe {
        gcfseg_get_fiedler_profile(handle, c, &mut prof)
    });
    if cap < n {
        if s != gcfseg_status::GCFSEG_BUFFER_TOO_SMALL {
            ctx.finding(format!("profile capacity {cap} < {n}: {s:?}"));
        }
    } else if s != gcfseg_status::GCFSEG_OK {
        ctx.finding(format!("profile arrays: {s:?}"));
    } else {
        if verts[..n]
            .iter()
            .any(|&v| v as usize >= nv || !refd[v as usize])
            || verts[n] != u32::MAX
        {
            ctx.finding("profile vertices out of range or written past the capacity".into());
        }
        if sorted[..n].windows(2).any(|w| !(w[0] <= w[1])) {
            ctx.finding(format!(
                "profile: sorted values not sorted (or NaN): {:?}",
                &sorted[..n.min(12)]
            ));
        }
        if cuts[..prof.n_cuts].iter().any(|&p| p as usize >= n) || cuts[prof.n_cuts] != u32::MAX {
            ctx.finding("profile cut positions out of range".into());
        }
    }
}

const NO_LABEL_U32: u32 = GCFSEG_NO_LABEL;

/// Runs iterations `first..` of `seed` until `iterations` ran or `seconds` passed.
pub fn run(seed: u64, first: u64, iterations: u64, seconds: f64, stats: &mut Stats) {
    let start = std::time::Instant::now();
    let mut i = first;
    while i - first < iterations && start.elapsed().as_secs_f64() < seconds {
        run_one(seed, i, stats);
        i += 1;
    }
}
