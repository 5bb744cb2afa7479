/*
 * C test suite of the gcfseg C API (include/gcfseg.h), linked against the cdylib.
 *
 * Every exported function is called and every gcfseg_status code is provoked at least once
 * (GCFSEG_INTERNAL_ERROR excepted: it is the status of a caught panic, which valid C calls
 * cannot cause; the panic boundary is covered by the Rust tests, and here only its
 * gcfseg_status_str is checked). The end of main() verifies that each of the other codes was
 * actually returned by some checked call.
 *
 * Meshes are generated here: a "dumbbell" (two unit spheres joined by a thin tube, a surface
 * of revolution) with a few thousand vertices for the sparse solver path (> 400 vertices) and a
 * small one for the dense path, an elliptical torus (whose middle Fiedler band is two arcs),
 * two ellipsoids plus a lone triangle in one mesh (several components), and small meshes with
 * known topology (open grid, non-manifold edge and vertex, duplicate, degenerate and
 * unreferenced elements).
 *
 * Output: one line per failed check (file:line, expression, expected and actual status, the
 * library's last error message), a heading per section, and finally "N passed, M failed".
 * The exit status is non-zero when any check failed.
 */
#define _POSIX_C_SOURCE 200809L

#include "gcfseg.h"

#include <math.h>
#include <pthread.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* ------------------------------------------------------------------------------------------ */
/* Checks                                                                                     */
/* ------------------------------------------------------------------------------------------ */

static int g_passed;
static int g_failed;
/* g_seen[s]: status s was returned by a call checked with CHECK_STATUS(s, ...). */
static int g_seen[GCFSEG_INTERNAL_ERROR + 1];

static const char *status_name(int s) {
    switch (s) {
    case GCFSEG_OK: return "GCFSEG_OK";
    case GCFSEG_NULL_POINTER: return "GCFSEG_NULL_POINTER";
    case GCFSEG_INVALID_MESH: return "GCFSEG_INVALID_MESH";
    case GCFSEG_INVALID_ARGUMENT: return "GCFSEG_INVALID_ARGUMENT";
    case GCFSEG_NOT_READY: return "GCFSEG_NOT_READY";
    case GCFSEG_BUFFER_TOO_SMALL: return "GCFSEG_BUFFER_TOO_SMALL";
    case GCFSEG_TOO_LARGE: return "GCFSEG_TOO_LARGE";
    case GCFSEG_NUMERICAL_FAILURE: return "GCFSEG_NUMERICAL_FAILURE";
    case GCFSEG_CANCELLED: return "GCFSEG_CANCELLED";
    case GCFSEG_BUSY: return "GCFSEG_BUSY";
    case GCFSEG_INTERNAL_ERROR: return "GCFSEG_INTERNAL_ERROR";
    default: return "(not a gcfseg_status)";
    }
}

static void last_error(char *buf, size_t len) {
    size_t n = gcfseg_last_error_message(buf, len);
    (void)n;
}

static int check_status_impl(const char *file, int line, const char *expr, int expected,
                             int actual) {
    if (expected == actual) {
        g_passed++;
        if (actual >= 0 && actual <= GCFSEG_INTERNAL_ERROR) {
            g_seen[actual] = 1;
        }
        return 1;
    }
    char msg[512];
    last_error(msg, sizeof msg);
    g_failed++;
    printf("FAIL %s:%d: %s\n    expected %s (%d), got %s (%d); last error: \"%s\"\n", file,
           line, expr, status_name(expected), expected, status_name(actual), actual, msg);
    fflush(stdout);
    return 0;
}

static int check_impl(const char *file, int line, const char *expr, int ok) {
    if (ok) {
        g_passed++;
        return 1;
    }
    char msg[512];
    last_error(msg, sizeof msg);
    g_failed++;
    printf("FAIL %s:%d: %s\n    (last error: \"%s\")\n", file, line, expr, msg);
    fflush(stdout);
    return 0;
}

/* CHECK_STATUS(expected, call): the call's status must be `expected`. Evaluates to 1/0. */
#define CHECK_STATUS(expected, call) \
    check_status_impl(__FILE__, __LINE__, #call, (int)(expected), (int)(call))
/* CHECK(cond): a condition that must hold. Evaluates to 1/0. */
#define CHECK(cond) check_impl(__FILE__, __LINE__, #cond, (cond) ? 1 : 0)

static void section(const char *name) {
    printf("== %s\n", name);
    fflush(stdout);
}

static void *xmalloc(size_t n) {
    void *p = malloc(n ? n : 1);
    if (!p) {
        fprintf(stderr, "out of memory\n");
        exit(2);
    }
    return p;
}

static void *xrealloc(void *p, size_t n) {
    void *q = realloc(p, n ? n : 1);
    if (!q) {
        fprintf(stderr, "out of memory\n");
        exit(2);
    }
    return q;
}

/* The current last error message, in a static buffer. */
static const char *errmsg(void) {
    static char buf[1024];
    last_error(buf, sizeof buf);
    return buf;
}

/* ------------------------------------------------------------------------------------------ */
/* Mesh generation                                                                            */
/* ------------------------------------------------------------------------------------------ */

typedef struct {
    double *pos;   /* 3 * nv */
    uint32_t *tri; /* 3 * nt */
    size_t nv, nt, cap_v, cap_t;
} mesh_t;

static uint32_t add_vertex(mesh_t *m, double x, double y, double z) {
    if (m->nv == m->cap_v) {
        m->cap_v = m->cap_v ? 2 * m->cap_v : 64;
        m->pos = xrealloc(m->pos, 3 * m->cap_v * sizeof(double));
    }
    m->pos[3 * m->nv + 0] = x;
    m->pos[3 * m->nv + 1] = y;
    m->pos[3 * m->nv + 2] = z;
    return (uint32_t)m->nv++;
}

static void add_tri(mesh_t *m, uint32_t a, uint32_t b, uint32_t c) {
    if (m->nt == m->cap_t) {
        m->cap_t = m->cap_t ? 2 * m->cap_t : 64;
        m->tri = xrealloc(m->tri, 3 * m->cap_t * sizeof(uint32_t));
    }
    m->tri[3 * m->nt + 0] = a;
    m->tri[3 * m->nt + 1] = b;
    m->tri[3 * m->nt + 2] = c;
    m->nt++;
}

static void mesh_clear(mesh_t *m) {
    free(m->pos);
    free(m->tri);
    memset(m, 0, sizeof *m);
}

/*
 * A closed surface of revolution around the vertical axis through (cx, cy): `rings` rings,
 * ring i with segs[i] >= 3 vertices at radius r[i] > 0 and height z[i] (bottom to top), closed
 * by two poles. Neighbouring rings with different vertex counts are stitched by angle. Faces
 * are oriented counter-clockwise seen from outside. Returns the first vertex index.
 */
static uint32_t add_revolution(mesh_t *m, const double *r, const double *z,
                               const unsigned *segs, size_t rings, double z_bottom,
                               double z_top, double cx, double cy) {
    uint32_t bottom = add_vertex(m, cx, cy, z_bottom);
    uint32_t *start = xmalloc(rings * sizeof(uint32_t));
    for (size_t i = 0; i < rings; i++) {
        start[i] = (uint32_t)m->nv;
        for (unsigned j = 0; j < segs[i]; j++) {
            double a = 2.0 * M_PI * (double)j / (double)segs[i];
            add_vertex(m, cx + r[i] * cos(a), cy + r[i] * sin(a), z[i]);
        }
    }
    uint32_t top = add_vertex(m, cx, cy, z_top);
    for (unsigned j = 0; j < segs[0]; j++) {
        add_tri(m, bottom, start[0] + (j + 1) % segs[0], start[0] + j);
    }
    for (size_t i = 0; i + 1 < rings; i++) {
        /* Stitch ring i (below, na vertices) to ring i + 1 (above, nb vertices). */
        unsigned na = segs[i], nb = segs[i + 1], a = 0, b = 0;
        while (a < na || b < nb) {
            /* advance below when its next vertex comes first by angle (cross-multiplied) */
            int below = a < na && (b >= nb || (uint64_t)(a + 1) * nb <= (uint64_t)(b + 1) * na);
            uint32_t a0 = start[i] + a % na, b0 = start[i + 1] + b % nb;
            if (below) {
                add_tri(m, a0, start[i] + (a + 1) % na, b0);
                a++;
            } else {
                add_tri(m, a0, start[i + 1] + (b + 1) % nb, b0);
                b++;
            }
        }
    }
    size_t l = rings - 1;
    for (unsigned j = 0; j < segs[l]; j++) {
        add_tri(m, top, start[l] + j, start[l] + (j + 1) % segs[l]);
    }
    free(start);
    return bottom;
}

/*
 * A dumbbell: two unit spheres centred at z = -c and z = +c joined by a tube of radius rt,
 * sampled with edges of about h along the profile and around each ring (so the tube has few
 * vertices per ring and is a bottleneck of the mesh graph too). Centred at (cx, 0).
 */
static uint32_t add_dumbbell(mesh_t *m, double h, double c, double rt, double cx) {
    double phi1 = M_PI - asin(rt);      /* polar angle where a sphere meets the tube */
    double z1 = -c + sqrt(1.0 - rt * rt); /* height of the lower junction */
    double len = 2.0 * phi1 + (-2.0 * z1);
    size_t n = (size_t)floor(len / h + 0.5);
    size_t rings = n - 1;
    double *r = xmalloc(rings * sizeof(double));
    double *z = xmalloc(rings * sizeof(double));
    unsigned *segs = xmalloc(rings * sizeof(unsigned));
    for (size_t i = 0; i < rings; i++) {
        double s = len * (double)(i + 1) / (double)n;
        if (s <= phi1) { /* lower sphere */
            r[i] = sin(s);
            z[i] = -c - cos(s);
        } else if (s >= len - phi1) { /* upper sphere */
            double t = len - s;
            r[i] = sin(t);
            z[i] = c + cos(t);
        } else { /* tube */
            r[i] = rt;
            z[i] = z1 + (s - phi1);
        }
        double k = floor(2.0 * M_PI * r[i] / h + 0.5);
        segs[i] = k < 6 ? 6u : (unsigned)k;
    }
    uint32_t first = add_revolution(m, r, z, segs, rings, -c - 1.0, c + 1.0, cx, 0.0);
    free(r);
    free(z);
    free(segs);
    return first;
}

/* An ellipsoid of revolution with radii (rx, rx, rz) centred at (cx, 0, 0). */
static uint32_t add_ellipsoid(mesh_t *m, unsigned n_segs, unsigned rings, double rx, double rz,
                              double cx) {
    double *r = xmalloc(rings * sizeof(double));
    double *z = xmalloc(rings * sizeof(double));
    unsigned *segs = xmalloc(rings * sizeof(unsigned));
    for (unsigned i = 0; i < rings; i++) {
        double phi = M_PI * (double)(i + 1) / (double)(rings + 1);
        r[i] = rx * sin(phi);
        z[i] = -rz * cos(phi);
        segs[i] = n_segs;
    }
    uint32_t first = add_revolution(m, r, z, segs, rings, -rz, rz, cx, 0.0);
    free(r);
    free(z);
    free(segs);
    return first;
}

/* An elliptical torus: centre curve (a cos u, b sin u, 0), tube radius rt; nu x nv vertices. */
static void add_torus(mesh_t *m, unsigned nu, unsigned nv, double a, double b, double rt) {
    uint32_t first = (uint32_t)m->nv;
    for (unsigned i = 0; i < nu; i++) {
        double u = 2.0 * M_PI * (double)i / (double)nu;
        for (unsigned j = 0; j < nv; j++) {
            double v = 2.0 * M_PI * (double)j / (double)nv;
            add_vertex(m, (a + rt * cos(v)) * cos(u), (b + rt * cos(v)) * sin(u), rt * sin(v));
        }
    }
#define TV(i, j) (first + (uint32_t)(((i) % nu) * nv + ((j) % nv)))
    for (unsigned i = 0; i < nu; i++) {
        for (unsigned j = 0; j < nv; j++) {
            add_tri(m, TV(i, j), TV(i + 1, j), TV(i + 1, j + 1));
            add_tri(m, TV(i, j), TV(i + 1, j + 1), TV(i, j + 1));
        }
    }
#undef TV
}

/* An open n x n grid of vertices in the plane z = 0. */
static void add_grid(mesh_t *m, unsigned n) {
    uint32_t first = (uint32_t)m->nv;
    for (unsigned i = 0; i < n; i++) {
        for (unsigned j = 0; j < n; j++) {
            add_vertex(m, (double)j, (double)i, 0.0);
        }
    }
    for (unsigned i = 0; i + 1 < n; i++) {
        for (unsigned j = 0; j + 1 < n; j++) {
            uint32_t a = first + i * n + j, b = a + 1, c = a + n + 1, d = a + n;
            add_tri(m, a, b, c);
            add_tri(m, a, c, d);
        }
    }
}

/* Big dumbbell, 2792 vertices: the sparse solver. */
static void make_big_dumbbell(mesh_t *m) { add_dumbbell(m, 0.1, 2.0, 0.25, 0.0); }
/* Small dumbbell, 182 vertices: the dense solver. */
static void make_small_dumbbell(mesh_t *m) { add_dumbbell(m, 0.4, 2.0, 0.3, 0.0); }

static gcfseg_mesh *new_handle(const mesh_t *m) {
    gcfseg_mesh *h = NULL;
    CHECK_STATUS(GCFSEG_OK, gcfseg_mesh_new(m->pos, m->nv, m->tri, m->nt, &h));
    CHECK(h != NULL);
    return h;
}

/* ------------------------------------------------------------------------------------------ */
/* Helpers on results                                                                         */
/* ------------------------------------------------------------------------------------------ */

static gcfseg_fiedler_params params_k(uint32_t k, uint32_t weights, uint32_t split) {
    gcfseg_fiedler_params p;
    memset(&p, 0xA5, sizeof p); /* garbage: the default function must fill every field */
    CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_params_default(&p));
    p.k = k;
    p.weights = weights;
    p.split_connected = split;
    return p;
}

static size_t segment_count(const gcfseg_mesh *h) {
    size_t n = (size_t)-1;
    CHECK_STATUS(GCFSEG_OK, gcfseg_segment_count(h, &n));
    return n;
}

static uint32_t *get_labels(const gcfseg_mesh *h, uint32_t element, size_t n) {
    uint32_t *l = xmalloc(n * sizeof(uint32_t));
    memset(l, 0xEE, n * sizeof(uint32_t));
    CHECK_STATUS(GCFSEG_OK, gcfseg_get_labels(h, element, l, n));
    return l;
}

static double *get_fiedler(const gcfseg_mesh *h, size_t n) {
    double *f = xmalloc(n * sizeof(double));
    CHECK_STATUS(GCFSEG_OK, gcfseg_get_fiedler_vector(h, f, n));
    return f;
}

/*
 * Labels in 0..count-1 (or GCFSEG_NO_LABEL where `unreferenced` says so), and every label in
 * 0..count-1 used by some element.
 */
static int labels_valid(const uint32_t *labels, size_t n, size_t count,
                        const unsigned char *unreferenced) {
    unsigned char *used = calloc(count ? count : 1, 1);
    int ok = 1;
    for (size_t i = 0; i < n; i++) {
        if (unreferenced && unreferenced[i]) {
            if (labels[i] != GCFSEG_NO_LABEL) ok = 0;
            continue;
        }
        if (labels[i] >= count) {
            ok = 0;
            continue;
        }
        used[labels[i]] = 1;
    }
    for (size_t c = 0; c < count; c++) {
        if (!used[c]) ok = 0;
    }
    free(used);
    return ok;
}

/* The labels of vertices with z < -zc, resp. z > zc (cx-centred dumbbell), each uniform. */
static int sphere_labels(const mesh_t *m, const uint32_t *vl, size_t first, size_t last,
                         double zc, uint32_t *lo, uint32_t *hi) {
    uint32_t a = GCFSEG_NO_LABEL, b = GCFSEG_NO_LABEL;
    int ok = 1;
    for (size_t v = first; v < last; v++) {
        double z = m->pos[3 * v + 2];
        if (z < -zc) {
            if (a == GCFSEG_NO_LABEL) a = vl[v];
            if (vl[v] != a) ok = 0;
        } else if (z > zc) {
            if (b == GCFSEG_NO_LABEL) b = vl[v];
            if (vl[v] != b) ok = 0;
        }
    }
    *lo = a;
    *hi = b;
    return ok && a != GCFSEG_NO_LABEL && b != GCFSEG_NO_LABEL;
}

/* Checks that both spheres of a dumbbell are each one segment, different ones, by vertex and
 * by face labels. */
static void check_dumbbell_parts(const mesh_t *m, const uint32_t *vl, const uint32_t *fl,
                                 double zc) {
    uint32_t lo = 0, hi = 0;
    CHECK(sphere_labels(m, vl, 0, m->nv, zc, &lo, &hi));
    CHECK(lo != hi);
    int faces_ok = 1;
    for (size_t f = 0; f < m->nt; f++) {
        int below = 1, above = 1;
        for (int k = 0; k < 3; k++) {
            double z = m->pos[3 * m->tri[3 * f + k] + 2];
            if (!(z < -zc)) below = 0;
            if (!(z > zc)) above = 0;
        }
        if (below && fl[f] != lo) faces_ok = 0;
        if (above && fl[f] != hi) faces_ok = 0;
    }
    CHECK(faces_ok);
}

/* Disjoint sets over faces. */
static uint32_t ds_find(uint32_t *parent, uint32_t x) {
    while (parent[x] != x) {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    return x;
}

typedef struct {
    uint32_t a, b, f;
} edge_inc;

static int cmp_edge_inc(const void *pa, const void *pb) {
    const edge_inc *x = pa, *y = pb;
    if (x->a != y->a) return x->a < y->a ? -1 : 1;
    if (x->b != y->b) return x->b < y->b ? -1 : 1;
    if (x->f != y->f) return x->f < y->f ? -1 : 1;
    return 0;
}

/* 1 when the faces of every label are connected through shared edges. */
static int segments_edge_connected(const mesh_t *m, const uint32_t *fl, size_t count) {
    size_t ni = 0;
    edge_inc *inc = xmalloc(3 * m->nt * sizeof(edge_inc));
    for (size_t f = 0; f < m->nt; f++) {
        for (int k = 0; k < 3; k++) {
            uint32_t a = m->tri[3 * f + k], b = m->tri[3 * f + (k + 1) % 3];
            if (a == b) continue;
            inc[ni].a = a < b ? a : b;
            inc[ni].b = a < b ? b : a;
            inc[ni].f = (uint32_t)f;
            ni++;
        }
    }
    qsort(inc, ni, sizeof(edge_inc), cmp_edge_inc);
    uint32_t *parent = xmalloc(m->nt * sizeof(uint32_t));
    for (size_t f = 0; f < m->nt; f++) parent[f] = (uint32_t)f;
    for (size_t i = 0; i < ni;) {
        size_t j = i + 1;
        while (j < ni && inc[j].a == inc[i].a && inc[j].b == inc[i].b) j++;
        for (size_t p = i; p < j; p++) {
            for (size_t q = p + 1; q < j; q++) {
                if (fl[inc[p].f] == fl[inc[q].f]) {
                    uint32_t rp = ds_find(parent, inc[p].f), rq = ds_find(parent, inc[q].f);
                    if (rp != rq) parent[rp > rq ? rp : rq] = rp > rq ? rq : rp;
                }
            }
        }
        i = j;
    }
    uint32_t *root_of_label = xmalloc((count ? count : 1) * sizeof(uint32_t));
    for (size_t c = 0; c < count; c++) root_of_label[c] = UINT32_MAX;
    int ok = 1;
    for (size_t f = 0; f < m->nt; f++) {
        uint32_t l = fl[f];
        if (l >= count) {
            ok = 0;
            continue;
        }
        uint32_t r = ds_find(parent, (uint32_t)f);
        if (root_of_label[l] == UINT32_MAX) root_of_label[l] = r;
        else if (root_of_label[l] != r) ok = 0;
    }
    free(root_of_label);
    free(parent);
    free(inc);
    return ok;
}

/* A profile fetched in two calls (sizes, then arrays). */
typedef struct {
    gcfseg_fiedler_profile p;
    uint32_t *vertices;
    double *sorted, *second_diff, *filtered;
    uint32_t *cut_positions;
    double *thresholds;
} profile_t;

static void profile_free(profile_t *pr) {
    free(pr->vertices);
    free(pr->sorted);
    free(pr->second_diff);
    free(pr->filtered);
    free(pr->cut_positions);
    free(pr->thresholds);
    memset(pr, 0, sizeof *pr);
}

static int get_profile(const gcfseg_mesh *h, size_t component, profile_t *pr) {
    memset(pr, 0, sizeof *pr);
    pr->p.struct_size = sizeof(gcfseg_fiedler_profile);
    if (!CHECK_STATUS(GCFSEG_OK, gcfseg_get_fiedler_profile(h, component, &pr->p))) return 0;
    CHECK(pr->p.struct_size == sizeof(gcfseg_fiedler_profile));
    size_t n = pr->p.n_vertices, nc = pr->p.n_cuts;
    pr->vertices = xmalloc(n * sizeof(uint32_t));
    pr->sorted = xmalloc(n * sizeof(double));
    pr->second_diff = xmalloc(n * sizeof(double));
    pr->filtered = xmalloc(n * sizeof(double));
    pr->cut_positions = xmalloc(nc * sizeof(uint32_t));
    pr->thresholds = xmalloc(nc * sizeof(double));
    pr->p.capacity = n;
    pr->p.vertices = pr->vertices;
    pr->p.sorted = pr->sorted;
    pr->p.second_diff = pr->second_diff;
    pr->p.filtered = pr->filtered;
    pr->p.cut_capacity = nc;
    pr->p.cut_positions = pr->cut_positions;
    pr->p.thresholds = pr->thresholds;
    if (!CHECK_STATUS(GCFSEG_OK, gcfseg_get_fiedler_profile(h, component, &pr->p))) return 0;
    CHECK(pr->p.n_vertices == n && pr->p.n_cuts == nc);
    return 1;
}

/*
 * Consistency of a profile with the Fiedler vector: `vertices` is a permutation of the
 * component's vertices (member[v] != 0), the sorted values are those of the vector at these
 * vertices, non-decreasing; the differences are non-negative with zero ends; cuts ascending
 * inside the array; thresholds ascending, inside the sorted range, and at their cut positions
 * (sorted[pos - 1] <= t <= sorted[pos]; for given thresholds sorted[pos - 1] < t).
 */
static void check_profile(const profile_t *pr, const double *fiedler, size_t nv,
                          const unsigned char *member, int automatic) {
    size_t n = pr->p.n_vertices, nc = pr->p.n_cuts;
    size_t members = 0;
    for (size_t v = 0; v < nv; v++) members += member[v] ? 1 : 0;
    CHECK(n == members);
    unsigned char *seen = calloc(nv ? nv : 1, 1);
    int perm_ok = 1, values_ok = 1, sorted_ok = 1, diff_ok = 1;
    for (size_t i = 0; i < n; i++) {
        uint32_t v = pr->vertices[i];
        if (v >= nv || !member[v] || seen[v]) {
            perm_ok = 0;
            continue;
        }
        seen[v] = 1;
        if (fiedler[v] != pr->sorted[i]) values_ok = 0;
        if (i > 0 && !(pr->sorted[i] >= pr->sorted[i - 1])) sorted_ok = 0;
        if (!(pr->second_diff[i] >= 0.0) || !(pr->filtered[i] >= 0.0)) diff_ok = 0;
    }
    free(seen);
    CHECK(perm_ok);
    CHECK(values_ok);
    CHECK(sorted_ok);
    CHECK(diff_ok);
    if (n >= 2) CHECK(pr->second_diff[0] == 0.0 && pr->second_diff[n - 1] == 0.0);
    int cuts_ok = 1;
    for (size_t j = 0; j < nc; j++) {
        uint32_t pos = pr->cut_positions[j];
        double t = pr->thresholds[j];
        if (pos == 0 || pos >= n) {
            cuts_ok = 0;
            continue;
        }
        if (j > 0 && !(pos > pr->cut_positions[j - 1] && t > pr->thresholds[j - 1])) cuts_ok = 0;
        if (!(t > pr->sorted[0] && t <= pr->sorted[n - 1])) cuts_ok = 0;
        /* The threshold is at its cut position: between the two sorted values there. */
        if (automatic) {
            if (!(pr->sorted[pos - 1] <= t && t <= pr->sorted[pos])) cuts_ok = 0;
        } else {
            if (!(pr->sorted[pos - 1] < t && t <= pr->sorted[pos])) cuts_ok = 0;
        }
    }
    CHECK(cuts_ok);
    CHECK(pr->p.window >= 1 && pr->p.window <= n);
    CHECK(pr->p.lambda2 > 0.0 && isfinite(pr->p.lambda2));
    CHECK(isnan(pr->p.lambda3) || pr->p.lambda3 >= pr->p.lambda2);
    CHECK(pr->p.multiplicity >= 1);
}

static unsigned char *all_members(size_t nv) {
    unsigned char *m = xmalloc(nv);
    memset(m, 1, nv);
    return m;
}

/* ------------------------------------------------------------------------------------------ */
/* Progress callbacks                                                                         */
/* ------------------------------------------------------------------------------------------ */

typedef struct {
    int calls;
    float first, last;
    int out_of_range, decreasing, null_stage, empty_stage;
    int cancel_at; /* return false on this call number (1-based); 0: never */
    /* probes into the running handle and into an idle one */
    gcfseg_mesh *busy_handle;
    gcfseg_mesh *idle_handle;
    int probes;
    int count_status, labels_status, info_status, progress_status, idle_status;
    char stages[2048]; /* the remesher names five stages per round */
} progress_log;

static bool progress_cb(void *user_data, float fraction, const char *stage) {
    progress_log *log = user_data;
    log->calls++;
    if (log->calls == 1) log->first = fraction;
    else if (fraction < log->last) log->decreasing++;
    log->last = fraction;
    if (!(fraction >= 0.0f && fraction <= 1.0f)) log->out_of_range++;
    if (!stage) {
        log->null_stage++;
    } else {
        if (!stage[0]) log->empty_stage++;
        /* Remember each new stage name once, in order. */
        const char *prev = strrchr(log->stages, ' ');
        prev = prev ? prev + 1 : log->stages;
        if (strcmp(prev, stage) != 0 &&
            strlen(log->stages) + strlen(stage) + 2 < sizeof log->stages) {
            strcat(log->stages, " ");
            strcat(log->stages, stage);
        }
    }
    if (log->busy_handle && log->probes == 0) {
        size_t count = 0;
        uint32_t label = 0;
        gcfseg_mesh_stats info;
        info.struct_size = sizeof info;
        log->probes++;
        log->count_status = (int)gcfseg_segment_count(log->busy_handle, &count);
        log->labels_status = (int)gcfseg_get_labels(log->busy_handle, GCFSEG_VERTEX, &label, 1);
        log->info_status = (int)gcfseg_mesh_info(log->busy_handle, &info);
        log->progress_status = (int)gcfseg_mesh_set_progress(log->busy_handle, NULL, NULL);
        if (log->idle_handle) log->idle_status = (int)gcfseg_mesh_info(log->idle_handle, &info);
    }
    return !(log->cancel_at > 0 && log->calls >= log->cancel_at);
}

/* ------------------------------------------------------------------------------------------ */
/* Sections                                                                                   */
/* ------------------------------------------------------------------------------------------ */

static void test_versions_and_strings(void) {
    section("versions and status strings");
    char expected[64];
    snprintf(expected, sizeof expected, "%d.%d.%d", GCFSEG_VERSION_MAJOR, GCFSEG_VERSION_MINOR,
             GCFSEG_VERSION_PATCH);
    const char *v = gcfseg_version();
    CHECK(v != NULL);
    CHECK(v && strcmp(v, expected) == 0);
    CHECK(gcfseg_abi_version() == GCFSEG_ABI_VERSION);
    CHECK(GCFSEG_NO_LABEL == UINT32_MAX);
    CHECK((uint64_t)GCFSEG_DEFAULT_MEMORY_LIMIT == (uint64_t)4294967296ULL);

    const char *names[GCFSEG_INTERNAL_ERROR + 1];
    for (int s = GCFSEG_OK; s <= GCFSEG_INTERNAL_ERROR; s++) {
        names[s] = gcfseg_status_str(s);
        CHECK(names[s] != NULL && names[s][0] != '\0');
        CHECK(names[s] && strcmp(names[s], "unknown status") != 0);
        CHECK(gcfseg_status_str(s) == names[s]); /* static */
    }
    int distinct = 1;
    for (int a = 0; a <= GCFSEG_INTERNAL_ERROR; a++) {
        for (int b = a + 1; b <= GCFSEG_INTERNAL_ERROR; b++) {
            if (names[a] && names[b] && strcmp(names[a], names[b]) == 0) distinct = 0;
        }
    }
    CHECK(distinct);
    CHECK(strstr(gcfseg_status_str(GCFSEG_OK), "ok") != NULL);
    CHECK(strstr(gcfseg_status_str(GCFSEG_BUSY), "busy") != NULL);
    /* GCFSEG_INTERNAL_ERROR (a caught panic) cannot be provoked through valid C calls: the
     * panic boundary is covered by the Rust tests. Its name is checked here. */
    CHECK(strstr(gcfseg_status_str(GCFSEG_INTERNAL_ERROR), "internal") != NULL);
    CHECK(strcmp(gcfseg_status_str(-1), "unknown status") == 0);
    CHECK(strcmp(gcfseg_status_str(GCFSEG_INTERNAL_ERROR + 1), "unknown status") == 0);
    CHECK(strcmp(gcfseg_status_str(1000), "unknown status") == 0);
    CHECK(strcmp(gcfseg_status_str(INT32_MIN), "unknown status") == 0);
}

static void test_last_error(void) {
    section("last error message");
    /* Provoke an error with a known message. */
    gcfseg_mesh *h = (gcfseg_mesh *)&h; /* non-NULL garbage: must become NULL */
    CHECK_STATUS(GCFSEG_INVALID_MESH, gcfseg_mesh_new(NULL, 0, NULL, 0, &h));
    CHECK(h == NULL);
    size_t len = gcfseg_last_error_message(NULL, 0);
    CHECK(len > 10);
    char *full = xmalloc(len + 1);
    memset(full, 'x', len + 1);
    CHECK(gcfseg_last_error_message(full, len + 1) == len);
    CHECK(full[len] == '\0' && strlen(full) == len);
    CHECK(strstr(full, "no vertices") != NULL);
    /* A large buffer: same message. */
    char big[1024];
    CHECK(gcfseg_last_error_message(big, sizeof big) == len);
    CHECK(strcmp(big, full) == 0);
    /* A short buffer: truncated to len - 1 bytes, NUL-terminated. */
    char shortbuf[8];
    memset(shortbuf, 'x', sizeof shortbuf);
    CHECK(gcfseg_last_error_message(shortbuf, sizeof shortbuf) == len);
    CHECK(shortbuf[7] == '\0' && strlen(shortbuf) == 7);
    CHECK(strncmp(shortbuf, full, 7) == 0);
    /* Length 1: only the NUL. Non-NULL buffer with length 0: untouched. */
    char one[2] = {'x', 'y'};
    CHECK(gcfseg_last_error_message(one, 1) == len);
    CHECK(one[0] == '\0' && one[1] == 'y');
    one[0] = 'x';
    CHECK(gcfseg_last_error_message(one, 0) == len);
    CHECK(one[0] == 'x');
    /* Reading the message does not clear it. */
    CHECK(gcfseg_last_error_message(NULL, 0) == len);
    free(full);

    /* Empty after a successful call. */
    gcfseg_fiedler_params p;
    CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_params_default(&p));
    CHECK(gcfseg_last_error_message(NULL, 0) == 0);
    memset(big, 'x', sizeof big);
    CHECK(gcfseg_last_error_message(big, sizeof big) == 0);
    CHECK(big[0] == '\0');
}

static void test_mesh_new(void) {
    section("gcfseg_mesh_new / gcfseg_mesh_new_float / gcfseg_mesh_free");
    const double tetra_pos[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
    const float tetra_posf[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
    const uint32_t tetra_tri[] = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
    gcfseg_mesh *h = NULL;
    int dummy;
    gcfseg_mesh *const garbage = (gcfseg_mesh *)(void *)&dummy;

    CHECK_STATUS(GCFSEG_OK, gcfseg_mesh_new(tetra_pos, 4, tetra_tri, 4, &h));
    CHECK(h != NULL);
    gcfseg_mesh_free(h);
    h = NULL;
    CHECK_STATUS(GCFSEG_OK, gcfseg_mesh_new_float(tetra_posf, 4, tetra_tri, 4, &h));
    CHECK(h != NULL);
    gcfseg_mesh_free(h);
    gcfseg_mesh_free(NULL); /* ignored */

    /* NULL out */
    CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_mesh_new(tetra_pos, 4, tetra_tri, 4, NULL));
    CHECK(strstr(errmsg(), "out") != NULL);
    CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_mesh_new_float(tetra_posf, 4, tetra_tri, 4, NULL));
    /* NULL arrays with non-zero counts */
    h = garbage;
    CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_mesh_new(NULL, 4, tetra_tri, 4, &h));
    CHECK(h == NULL);
    CHECK(strstr(errmsg(), "positions") != NULL);
    h = garbage;
    CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_mesh_new(tetra_pos, 4, NULL, 4, &h));
    CHECK(h == NULL);
    CHECK(strstr(errmsg(), "triangles") != NULL);
    h = garbage;
    CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_mesh_new_float(NULL, 4, tetra_tri, 4, &h));
    CHECK(h == NULL);
    /* zero vertices / zero triangles */
    h = garbage;
    CHECK_STATUS(GCFSEG_INVALID_MESH, gcfseg_mesh_new(tetra_pos, 0, tetra_tri, 4, &h));
    CHECK(h == NULL);
    h = garbage;
    CHECK_STATUS(GCFSEG_INVALID_MESH, gcfseg_mesh_new(tetra_pos, 4, tetra_tri, 0, &h));
    CHECK(h == NULL);
    h = garbage;
    CHECK_STATUS(GCFSEG_INVALID_MESH, gcfseg_mesh_new(tetra_pos, 4, NULL, 0, &h));
    CHECK(h == NULL);
    h = garbage;
    CHECK_STATUS(GCFSEG_INVALID_MESH, gcfseg_mesh_new_float(tetra_posf, 0, tetra_tri, 4, &h));
    CHECK(h == NULL);
    /* index out of range: the message names the triangle and the vertex */
    {
        const uint32_t bad[] = {0, 2, 1, 0, 1, 7, 0, 3, 2};
        h = garbage;
        CHECK_STATUS(GCFSEG_INVALID_MESH, gcfseg_mesh_new(tetra_pos, 4, bad, 3, &h));
        CHECK(h == NULL);
        const char *m = errmsg();
        CHECK(strstr(m, "triangle 1 ") != NULL);
        CHECK(strstr(m, "vertex 7 ") != NULL);
        const uint32_t bad2[] = {0, 2, 1, 0, 1, 3, 0, 3, 4};
        h = garbage;
        CHECK_STATUS(GCFSEG_INVALID_MESH, gcfseg_mesh_new_float(tetra_posf, 4, bad2, 3, &h));
        CHECK(h == NULL);
        CHECK(strstr(errmsg(), "triangle 2 ") != NULL && strstr(errmsg(), "vertex 4 ") != NULL);
    }
    /* non-finite coordinates */
    {
        double p[12];
        float pf[12];
        memcpy(p, tetra_pos, sizeof p);
        memcpy(pf, tetra_posf, sizeof pf);
        p[7] = NAN; /* vertex 2 */
        h = garbage;
        CHECK_STATUS(GCFSEG_INVALID_MESH, gcfseg_mesh_new(p, 4, tetra_tri, 4, &h));
        CHECK(h == NULL);
        CHECK(strstr(errmsg(), "vertex 2") != NULL);
        p[7] = 1.0;
        p[9] = -INFINITY; /* vertex 3 */
        h = garbage;
        CHECK_STATUS(GCFSEG_INVALID_MESH, gcfseg_mesh_new(p, 4, tetra_tri, 4, &h));
        CHECK(h == NULL);
        CHECK(strstr(errmsg(), "vertex 3") != NULL);
        pf[3] = NAN; /* vertex 1 */
        h = garbage;
        CHECK_STATUS(GCFSEG_INVALID_MESH, gcfseg_mesh_new_float(pf, 4, tetra_tri, 4, &h));
        CHECK(h == NULL);
        CHECK(strstr(errmsg(), "vertex 1") != NULL);
    }
    /* counts whose 3 * n overflows size_t */
    {
        size_t huge = SIZE_MAX / 3 + 1;
        h = garbage;
        CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_mesh_new(tetra_pos, huge, tetra_tri, 4, &h));
        CHECK(h == NULL);
        CHECK(strstr(errmsg(), "n_vertices") != NULL);
        h = garbage;
        CHECK_STATUS(GCFSEG_INVALID_ARGUMENT,
                     gcfseg_mesh_new_float(tetra_posf, SIZE_MAX, tetra_tri, 4, &h));
        CHECK(h == NULL);
        h = garbage;
        CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_mesh_new(tetra_pos, 4, tetra_tri, huge, &h));
        CHECK(h == NULL);
        CHECK(strstr(errmsg(), "n_triangles") != NULL);
        /* 3 * n fits but the byte size does not */
        h = garbage;
        CHECK_STATUS(GCFSEG_INVALID_ARGUMENT,
                     gcfseg_mesh_new(tetra_pos, SIZE_MAX / 4, tetra_tri, 4, &h));
        CHECK(h == NULL);
    }
    /* A later success clears the message. */
    CHECK_STATUS(GCFSEG_OK, gcfseg_mesh_new(tetra_pos, 4, tetra_tri, 4, &h));
    CHECK(gcfseg_last_error_message(NULL, 0) == 0);
    /* The input arrays are copied: overwriting them does not change the handle. */
    gcfseg_mesh_stats info;
    info.struct_size = sizeof info;
    CHECK_STATUS(GCFSEG_OK, gcfseg_mesh_info(h, &info));
    CHECK(info.n_vertices == 4 && info.n_faces == 4);
    gcfseg_mesh_free(h);
}

static void test_mesh_info(void) {
    section("gcfseg_mesh_stats");
    gcfseg_mesh_stats info;
    gcfseg_mesh *h;

    /* Closed dumbbell: genus 0. */
    {
        mesh_t m = {0};
        make_big_dumbbell(&m);
        h = new_handle(&m);
        memset(&info, 0xA5, sizeof info);
        info.struct_size = sizeof info;
        CHECK_STATUS(GCFSEG_OK, gcfseg_mesh_info(h, &info));
        CHECK(info.struct_size == sizeof info);
        CHECK(info.n_vertices == m.nv && info.n_faces == m.nt);
        printf("   big dumbbell: %zu vertices, %zu faces\n", m.nv, m.nt);
        CHECK(info.n_vertices > 2000 && info.n_vertices < 4000);
        CHECK(info.n_edges == m.nv + m.nt - 2); /* Euler: V - E + F = 2 */
        CHECK(info.n_components == 1);
        CHECK(info.n_boundary_edges == 0 && info.n_nonmanifold_edges == 0);
        CHECK(info.n_nonmanifold_vertices == 0);
        CHECK(info.n_degenerate_faces == 0 && info.n_duplicate_faces == 0);
        CHECK(info.n_unreferenced_vertices == 0);
        double area = 0, lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
        for (size_t f = 0; f < m.nt; f++) {
            const double *a = &m.pos[3 * m.tri[3 * f]], *b = &m.pos[3 * m.tri[3 * f + 1]],
                         *c = &m.pos[3 * m.tri[3 * f + 2]];
            double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
            double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
            double x = u[1] * v[2] - u[2] * v[1], y = u[2] * v[0] - u[0] * v[2],
                   z = u[0] * v[1] - u[1] * v[0];
            area += 0.5 * sqrt(x * x + y * y + z * z);
        }
        for (size_t v = 0; v < m.nv; v++) {
            for (int k = 0; k < 3; k++) {
                if (m.pos[3 * v + k] < lo[k]) lo[k] = m.pos[3 * v + k];
                if (m.pos[3 * v + k] > hi[k]) hi[k] = m.pos[3 * v + k];
            }
        }
        double diag = sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                           (hi[2] - lo[2]) * (hi[2] - lo[2]));
        CHECK(fabs(info.surface_area - area) <= 1e-9 * area);
        CHECK(info.surface_area > 20.0 && info.surface_area < 2 * 4 * M_PI + 4.0);
        CHECK(fabs(info.bbox_diagonal - diag) <= 1e-9 * diag);

        /* struct_size: too small is rejected; an older, shorter struct gets only its fields. */
        info.struct_size = 0;
        CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_mesh_info(h, &info));
        CHECK(strstr(errmsg(), "struct_size") != NULL);
        info.struct_size = sizeof(size_t) - 1;
        CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_mesh_info(h, &info));
        memset(&info, 0xA5, sizeof info);
        info.struct_size = offsetof(gcfseg_mesh_stats, n_edges);
        size_t sentinel = info.n_edges;
        CHECK_STATUS(GCFSEG_OK, gcfseg_mesh_info(h, &info));
        CHECK(info.struct_size == offsetof(gcfseg_mesh_stats, n_edges));
        CHECK(info.n_vertices == m.nv && info.n_faces == m.nt);
        CHECK(info.n_edges == sentinel); /* not written */
        /* NULL arguments */
        info.struct_size = sizeof info;
        CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_mesh_info(h, NULL));
        CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_mesh_info(NULL, &info));
        CHECK(strstr(errmsg(), "mesh") != NULL);
        gcfseg_mesh_free(h);
        mesh_clear(&m);
    }
    /* Torus: genus 1. */
    {
        mesh_t m = {0};
        add_torus(&m, 24, 8, 3.0, 2.0, 0.5);
        h = new_handle(&m);
        info.struct_size = sizeof info;
        CHECK_STATUS(GCFSEG_OK, gcfseg_mesh_info(h, &info));
        CHECK(info.n_edges == m.nv + m.nt); /* V - E + F = 0 */
        CHECK(info.n_components == 1 && info.n_boundary_edges == 0);
        gcfseg_mesh_free(h);
        mesh_clear(&m);
    }
    /* Open 5 x 5 grid. */
    {
        mesh_t m = {0};
        add_grid(&m, 5);
        h = new_handle(&m);
        info.struct_size = sizeof info;
        CHECK_STATUS(GCFSEG_OK, gcfseg_mesh_info(h, &info));
        CHECK(info.n_vertices == 25 && info.n_faces == 32);
        CHECK(info.n_edges == 56);
        CHECK(info.n_boundary_edges == 16);
        CHECK(info.n_nonmanifold_edges == 0 && info.n_nonmanifold_vertices == 0);
        CHECK(info.n_components == 1);
        CHECK(fabs(info.surface_area - 16.0) < 1e-12);
        CHECK(fabs(info.bbox_diagonal - sqrt(32.0)) < 1e-12);
        gcfseg_mesh_free(h);
        mesh_clear(&m);
    }
    /* Three triangles sharing the edge (0, 1). */
    {
        const double p[] = {0, 0, 0, 1, 0, 0, 0.5, 1, 0, 0.5, -1, 0, 0.5, 0, 1};
        const uint32_t t[] = {0, 1, 2, 1, 0, 3, 0, 1, 4};
        CHECK_STATUS(GCFSEG_OK, gcfseg_mesh_new(p, 5, t, 3, &h));
        info.struct_size = sizeof info;
        CHECK_STATUS(GCFSEG_OK, gcfseg_mesh_info(h, &info));
        CHECK(info.n_nonmanifold_edges == 1);
        CHECK(info.n_boundary_edges == 6);
        CHECK(info.n_edges == 7);
        CHECK(info.n_nonmanifold_vertices == 2); /* 0 and 1: three fans each */
        CHECK(info.n_components == 1);
        gcfseg_mesh_free(h);
    }
    /* Two triangles touching at one vertex (a bow tie). */
    {
        const double p[] = {0, 0, 0, 1, 1, 0, 1, -1, 0, -1, 1, 0, -1, -1, 0};
        const uint32_t t[] = {0, 1, 2, 0, 3, 4};
        CHECK_STATUS(GCFSEG_OK, gcfseg_mesh_new(p, 5, t, 2, &h));
        info.struct_size = sizeof info;
        CHECK_STATUS(GCFSEG_OK, gcfseg_mesh_info(h, &info));
        CHECK(info.n_nonmanifold_vertices == 1);
        CHECK(info.n_nonmanifold_edges == 0);
        CHECK(info.n_components == 1);
        gcfseg_mesh_free(h);
    }
    /* Duplicate, degenerate and unreferenced elements. */
    {
        const double pos[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, /* tetrahedron 0..3 */
                            2, 0, 0, 3, 0, 0, 4, 0, 0,          /* collinear 4..6 */
                            9, 9, 9, 8, 8, 8};                  /* unreferenced 7, 8 */
        const uint32_t t[] = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3,
                              1, 2, 0, /* duplicate of face 0 (other order) */
                              4, 5, 6, /* zero area */
                              0, 1, 1};/* repeated index */
        CHECK_STATUS(GCFSEG_OK, gcfseg_mesh_new(pos, 9, t, 7, &h));
        info.struct_size = sizeof info;
        CHECK_STATUS(GCFSEG_OK, gcfseg_mesh_info(h, &info));
        CHECK(info.n_vertices == 9 && info.n_faces == 7);
        CHECK(info.n_duplicate_faces == 1);
        CHECK(info.n_degenerate_faces == 2);
        CHECK(info.n_unreferenced_vertices == 2);
        CHECK(info.n_components == 2);
        CHECK(fabs(info.bbox_diagonal - sqrt(16.0 + 1.0 + 1.0)) < 1e-12);
        /* Such a mesh is accepted and segments (k = 1: its 4- and 3-vertex components are
         * too small to promise more). */
        gcfseg_fiedler_params p = params_k(1, GCFSEG_WEIGHTS_UNIT, 0);
        CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, &p));
        p.weights = GCFSEG_WEIGHTS_COTANGENT;
        CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, &p));
        CHECK(segment_count(h) == 2);
        uint32_t vl[9] = {0};
        CHECK_STATUS(GCFSEG_OK, gcfseg_get_labels(h, GCFSEG_VERTEX, vl, 9));
        CHECK(vl[7] == GCFSEG_NO_LABEL && vl[8] == GCFSEG_NO_LABEL);
        gcfseg_mesh_free(h);
    }
    /* The same mesh at the ends of the double range has the same counts and a
     * diagonal proportional to the scale (its faces are not degenerate at 1e300, its diagonal
     * is not 0 at 1e-300). */
    {
        mesh_t m = {0};
        add_torus(&m, 24, 8, 3.0, 2.0, 0.5);
        gcfseg_mesh_stats one = {0};
        one.struct_size = sizeof one;
        h = new_handle(&m);
        CHECK_STATUS(GCFSEG_OK, gcfseg_mesh_info(h, &one));
        gcfseg_mesh_free(h);
        const double scales[] = {1e300, 1e-300};
        for (int i = 0; i < 2; i++) {
            double *q = xmalloc(3 * m.nv * sizeof *q);
            for (size_t k = 0; k < 3 * m.nv; k++) q[k] = m.pos[k] * scales[i];
            CHECK_STATUS(GCFSEG_OK, gcfseg_mesh_new(q, m.nv, m.tri, m.nt, &h));
            info.struct_size = sizeof info;
            CHECK_STATUS(GCFSEG_OK, gcfseg_mesh_info(h, &info));
            CHECK(info.n_degenerate_faces == 0 && one.n_degenerate_faces == 0);
            CHECK(info.n_edges == one.n_edges && info.n_boundary_edges == one.n_boundary_edges);
            CHECK(info.n_nonmanifold_edges == one.n_nonmanifold_edges);
            CHECK(info.n_nonmanifold_vertices == one.n_nonmanifold_vertices);
            CHECK(info.n_components == one.n_components);
            CHECK(info.bbox_diagonal > 0 && isfinite(info.bbox_diagonal));
            CHECK(fabs(info.bbox_diagonal - one.bbox_diagonal * scales[i]) <=
                  1e-12 * one.bbox_diagonal * scales[i]);
            gcfseg_mesh_free(h);
            free(q);
        }
        mesh_clear(&m);
    }
    /* A repeated-index face on a boundary edge has no edges of its own: the edge
     * stays a boundary edge, nothing becomes non-manifold (header: "edges of repeated-index
     * faces excluded", non-manifold = "three or more incident faces"). */
    {
        const double p[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
        const uint32_t t[] = {0, 1, 2, 1, 3, 2, 0, 0, 1, 1, 1, 3};
        CHECK_STATUS(GCFSEG_OK, gcfseg_mesh_new(p, 4, t, 4, &h));
        info.struct_size = sizeof info;
        CHECK_STATUS(GCFSEG_OK, gcfseg_mesh_info(h, &info));
        CHECK(info.n_faces == 4 && info.n_degenerate_faces == 2);
        CHECK(info.n_edges == 5 && info.n_boundary_edges == 4);
        CHECK(info.n_nonmanifold_edges == 0 && info.n_nonmanifold_vertices == 0);
        gcfseg_mesh_free(h);
    }
}

static void test_params(void) {
    section("gcfseg_fiedler_params_default");
    gcfseg_fiedler_params p;
    memset(&p, 0xA5, sizeof p);
    CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_params_default(&p));
    CHECK(p.struct_size == sizeof p);
    CHECK(p.k == 3);
    CHECK(p.weights == GCFSEG_WEIGHTS_UNIT);
    CHECK(p.window == 0.05);
    CHECK(p.thresholds == NULL && p.n_thresholds == 0);
    CHECK(p.split_connected == 0);
    CHECK(p.filter == GCFSEG_FILTER_ABSOLUTE_THEN_AVERAGE);
    /* The unsized function behind the header's macro writes the whole struct too. */
    memset(&p, 0xA5, sizeof p);
    CHECK_STATUS(GCFSEG_OK, (gcfseg_fiedler_params_default)(&p));
    CHECK(p.struct_size == sizeof p && p.k == 3);
    CHECK_STATUS(GCFSEG_NULL_POINTER, (gcfseg_fiedler_params_default)(NULL));
    CHECK(strstr(errmsg(), "params") != NULL);
    /* A caller with an older, shorter struct: only its bytes are written. */
    memset(&p, 0xA5, sizeof p);
    size_t old_size = offsetof(gcfseg_fiedler_params, filter);
    CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_params_default_sized(&p, old_size));
    CHECK(p.struct_size == old_size && p.k == 3);
    CHECK(p.filter == 0xA5A5A5A5u);
    CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_fiedler_params_default_sized(&p, 3));
    CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_fiedler_params_default_sized(NULL, sizeof p));
}

/* Before any segmentation every result getter says NOT_READY. */
static void test_not_ready(void) {
    section("results before any segmentation: GCFSEG_NOT_READY");
    mesh_t m = {0};
    make_small_dumbbell(&m);
    gcfseg_mesh *h = new_handle(&m);
    size_t n = 12345;
    uint32_t *labels = xmalloc(m.nt * sizeof(uint32_t));
    double *fv = xmalloc(m.nv * sizeof(double));
    gcfseg_fiedler_profile prof = {.struct_size = sizeof(gcfseg_fiedler_profile)};
    CHECK_STATUS(GCFSEG_NOT_READY, gcfseg_segment_count(h, &n));
    CHECK(n == 12345);
    CHECK(strstr(errmsg(), "gcfseg_fiedler_segment") != NULL);
    CHECK_STATUS(GCFSEG_NOT_READY, gcfseg_get_labels(h, GCFSEG_VERTEX, labels, m.nv));
    CHECK_STATUS(GCFSEG_NOT_READY, gcfseg_get_labels(h, GCFSEG_FACE, labels, m.nt));
    CHECK_STATUS(GCFSEG_NOT_READY, gcfseg_get_fiedler_vector(h, fv, m.nv));
    CHECK_STATUS(GCFSEG_NOT_READY, gcfseg_get_fiedler_profile(h, 0, &prof));
    CHECK_STATUS(GCFSEG_NOT_READY, gcfseg_fiedler_component_count(h, &n));
    CHECK_STATUS(GCFSEG_NOT_READY, gcfseg_fiedler_refine(h, 0, NULL));
    /* NULL handle */
    CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_segment_count(NULL, &n));
    CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_get_labels(NULL, GCFSEG_VERTEX, labels, m.nv));
    CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_get_fiedler_vector(NULL, fv, m.nv));
    CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_get_fiedler_profile(NULL, 0, &prof));
    CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_fiedler_component_count(NULL, &n));
    CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_fiedler_segment(NULL, NULL));
    CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_fiedler_refine(NULL, 0, NULL));
    CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_mesh_set_progress(NULL, NULL, NULL));
    CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_mesh_set_memory_limit(NULL, 0));
    /* NULL outputs */
    CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_segment_count(h, NULL));
    CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_fiedler_component_count(h, NULL));
    CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_get_fiedler_profile(h, 0, NULL));
    free(labels);
    free(fv);
    gcfseg_mesh_free(h);
    mesh_clear(&m);
}

/* Parameter validation of gcfseg_fiedler_segment (and the earlier results are kept). */
static void test_segment_arguments(void) {
    section("gcfseg_fiedler_segment: argument validation");
    mesh_t m = {0};
    make_small_dumbbell(&m);
    gcfseg_mesh *h = new_handle(&m);
    gcfseg_fiedler_params p;

    CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, NULL)); /* defaults: k = 3 */
    size_t count = segment_count(h);
    CHECK(count == 3);
    uint32_t *before = get_labels(h, GCFSEG_FACE, m.nt);

    p = params_k(100000, GCFSEG_WEIGHTS_UNIT, 0); /* k = 0 is the automatic k */
    CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, &p)); /* best effort: below */
    CHECK(errmsg()[0] == '\0');
    p = params_k(3, GCFSEG_WEIGHTS_UNIT, 0);
    p.window = 0.0;
    CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_fiedler_segment(h, &p));
    CHECK(strstr(errmsg(), "window") != NULL);
    p.window = 1.0;
    CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_fiedler_segment(h, &p));
    p.window = -0.1;
    CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_fiedler_segment(h, &p));
    p.window = NAN;
    CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_fiedler_segment(h, &p));
    p.window = INFINITY;
    CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_fiedler_segment(h, &p));
    p = params_k(3, GCFSEG_WEIGHTS_GCF, 0);
    CHECK_STATUS(GCFSEG_NOT_READY, gcfseg_fiedler_segment(h, &p));
    CHECK(strstr(errmsg(), "GCF") != NULL);
    p = params_k(3, 99, 0);
    CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_fiedler_segment(h, &p));
    CHECK(strstr(errmsg(), "99") != NULL);
    p = params_k(3, GCFSEG_WEIGHTS_UNIT, 0);
    p.struct_size = 0;
    CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_fiedler_segment(h, &p));
    CHECK(strstr(errmsg(), "struct_size") != NULL);
    p.struct_size = sizeof p + 8;
    CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_fiedler_segment(h, &p));
    p.struct_size = 4;
    CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_fiedler_segment(h, &p));
    /* K larger than the mesh allows (more than its vertices, or more than its
     * profile's separated maxima) is best effort: GCFSEG_OK, the most segments the mesh
     * allows, and one warning that says so. */
    {
        size_t nw = 99, most = 0;
        char w[1024], small[8];
        p = params_k(200, GCFSEG_WEIGHTS_UNIT, 0);
        CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, &p));
        most = segment_count(h);
        CHECK(most >= 2 && most < 200);
        uint32_t *fl = get_labels(h, GCFSEG_FACE, m.nt);
        CHECK(labels_valid(fl, m.nt, most, NULL));
        free(fl);
        CHECK_STATUS(GCFSEG_OK, gcfseg_warning_count(h, &nw));
        CHECK(nw == 1);
        size_t len = gcfseg_get_warning(h, 0, NULL, 0);
        CHECK(len > 0 && len < sizeof w);
        memset(w, 'x', sizeof w);
        CHECK(gcfseg_get_warning(h, 0, w, sizeof w) == len);
        CHECK(strlen(w) == len);
        CHECK(strstr(w, "k = 200 is more than the mesh allows: ") == w);
        char tail[128];
        snprintf(tail, sizeof tail, "so at most k = %zu; segmented with k = %zu", most, most);
        CHECK(strstr(w, tail) != NULL && strlen(strstr(w, tail)) == strlen(tail));
        printf("   warning: %s\n", w);
        /* truncated copies, like gcfseg_last_error_message */
        memset(small, 'x', sizeof small);
        CHECK(gcfseg_get_warning(h, 0, small, sizeof small) == len);
        CHECK(strlen(small) == sizeof small - 1 && memcmp(small, w, sizeof small - 1) == 0);
        small[0] = 'x';
        CHECK(gcfseg_get_warning(h, 0, small, 1) == len && small[0] == '\0');
        /* no such warning: 0, "" and a message */
        memset(small, 'x', sizeof small);
        CHECK(gcfseg_get_warning(h, 1, small, sizeof small) == 0 && small[0] == '\0');
        CHECK(strstr(errmsg(), "warning 1 does not exist") != NULL);
        CHECK(gcfseg_get_warning(NULL, 0, small, sizeof small) == 0 && small[0] == '\0');
        CHECK(strstr(errmsg(), "mesh is NULL") != NULL);
        CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_warning_count(NULL, &nw));
        CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_warning_count(h, NULL));
        /* more than the vertices, and UINT32_MAX: the same best */
        p = params_k((uint32_t)m.nv + 1, GCFSEG_WEIGHTS_UNIT, 0);
        CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, &p));
        CHECK(segment_count(h) == most);
        CHECK_STATUS(GCFSEG_OK, gcfseg_warning_count(h, &nw));
        CHECK(nw == 1);
        p = params_k(UINT32_MAX, GCFSEG_WEIGHTS_UNIT, 0);
        CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, &p));
        CHECK(segment_count(h) == most);
        CHECK(gcfseg_get_warning(h, 0, w, sizeof w) > 0);
        CHECK(strstr(w, "k = 4294967295 is more than the mesh allows") == w);
        /* a call that does as asked has no warning; so has a failed one */
        p = params_k(2, GCFSEG_WEIGHTS_UNIT, 0);
        CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, &p));
        CHECK_STATUS(GCFSEG_OK, gcfseg_warning_count(h, &nw));
        CHECK(nw == 0);
        p = params_k(200, GCFSEG_WEIGHTS_UNIT, 0);
        CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, &p));
        p.window = NAN;
        CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_fiedler_segment(h, &p));
        CHECK_STATUS(GCFSEG_OK, gcfseg_warning_count(h, &nw));
        CHECK(nw == 0);
        CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, NULL));
    }
    /* thresholds: unsorted, repeated, NaN, infinite, NULL with a count */
    {
        const double unsorted[] = {0.01, -0.01};
        const double repeated[] = {0.0, 0.0};
        const double with_nan[] = {-0.01, NAN};
        const double with_inf[] = {-INFINITY, 0.0};
        p = params_k(3, GCFSEG_WEIGHTS_UNIT, 0);
        p.thresholds = unsorted;
        p.n_thresholds = 2;
        CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_fiedler_segment(h, &p));
        CHECK(strstr(errmsg(), "thresholds[1]") != NULL);
        p.thresholds = repeated;
        CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_fiedler_segment(h, &p));
        p.thresholds = with_nan;
        CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_fiedler_segment(h, &p));
        CHECK(strstr(errmsg(), "thresholds[1]") != NULL);
        p.thresholds = with_inf;
        CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_fiedler_segment(h, &p));
        p.thresholds = NULL;
        p.n_thresholds = 2;
        CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_fiedler_segment(h, &p));
        CHECK(strstr(errmsg(), "thresholds") != NULL);
        /* n_thresholds = 0: the pointer is not read */
        p.thresholds = unsorted;
        p.n_thresholds = 0;
        p.k = 2;
        CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, &p));
        CHECK(segment_count(h) == 2);
        CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, NULL));
    }
    /* The failures kept the earlier results. */
    CHECK(segment_count(h) == count);
    uint32_t *after = get_labels(h, GCFSEG_FACE, m.nt);
    CHECK(memcmp(before, after, m.nt * sizeof(uint32_t)) == 0);
    free(after);

    /* An older caller: a struct that ends before `thresholds`; later fields are not read. */
    p = params_k(2, GCFSEG_WEIGHTS_UNIT, 0);
    p.struct_size = offsetof(gcfseg_fiedler_params, thresholds);
    p.thresholds = NULL;
    p.n_thresholds = 5;
    p.split_connected = 7;
    CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, &p));
    CHECK(segment_count(h) == 2);
    /* k = 1: one segment per component. */
    p = params_k(1, GCFSEG_WEIGHTS_UNIT, 0);
    CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, &p));
    CHECK(segment_count(h) == 1);
    free(before);
    gcfseg_mesh_free(h);
    mesh_clear(&m);
}

/*
 * Full segmentation checks on a dumbbell: labels, Fiedler vector, profile, interactive
 * thresholds, buffers, refinement. `big` selects the sparse (> 400 vertices) or dense path.
 */
static void test_dumbbell(int big, gcfseg_mesh **keep, mesh_t *keep_mesh) {
    section(big ? "segmentation: big dumbbell (sparse solver)"
                : "segmentation: small dumbbell (dense solver)");
    mesh_t m = {0};
    if (big) make_big_dumbbell(&m);
    else make_small_dumbbell(&m);
    CHECK(big ? m.nv > 400 : m.nv < 400);
    gcfseg_mesh *h = new_handle(&m);
    unsigned char *member = all_members(m.nv);

    /* k = 2: the two spheres. */
    gcfseg_fiedler_params p = params_k(2, GCFSEG_WEIGHTS_UNIT, 0);
    CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, &p));
    CHECK(gcfseg_last_error_message(NULL, 0) == 0);
    CHECK(segment_count(h) == 2);
    uint32_t *vl = get_labels(h, GCFSEG_VERTEX, m.nv);
    uint32_t *fl = get_labels(h, GCFSEG_FACE, m.nt);
    CHECK(labels_valid(vl, m.nv, 2, NULL));
    CHECK(labels_valid(fl, m.nt, 2, NULL));
    check_dumbbell_parts(&m, vl, fl, 1.1);
    free(vl);
    free(fl);

    /* NULL params: the defaults, k = 3: sphere, tube, sphere. */
    CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, NULL));
    size_t count = segment_count(h);
    CHECK(count == 3);
    vl = get_labels(h, GCFSEG_VERTEX, m.nv);
    fl = get_labels(h, GCFSEG_FACE, m.nt);
    CHECK(labels_valid(vl, m.nv, count, NULL));
    CHECK(labels_valid(fl, m.nt, count, NULL));
    check_dumbbell_parts(&m, vl, fl, 1.5);

    /* Buffers of gcfseg_get_labels. */
    {
        uint32_t *buf = xmalloc((m.nt + 4) * sizeof(uint32_t));
        CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_get_labels(h, 0, buf, m.nt));
        CHECK(strstr(errmsg(), "element") != NULL);
        CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_get_labels(h, 3, buf, m.nt));
        CHECK_STATUS(GCFSEG_BUFFER_TOO_SMALL, gcfseg_get_labels(h, GCFSEG_VERTEX, buf, m.nv - 1));
        {
            char needed[32];
            snprintf(needed, sizeof needed, "%zu", m.nv);
            CHECK(strstr(errmsg(), needed) != NULL);
        }
        CHECK_STATUS(GCFSEG_BUFFER_TOO_SMALL, gcfseg_get_labels(h, GCFSEG_FACE, buf, m.nt - 1));
        CHECK_STATUS(GCFSEG_BUFFER_TOO_SMALL, gcfseg_get_labels(h, GCFSEG_FACE, buf, 0));
        CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_get_labels(h, GCFSEG_VERTEX, NULL, m.nv));
        CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_get_labels(h, GCFSEG_FACE, NULL, 0));
        /* A longer buffer: only the first n entries are written. */
        for (size_t i = 0; i < m.nt + 4; i++) buf[i] = 0xDEADBEEFu;
        CHECK_STATUS(GCFSEG_OK, gcfseg_get_labels(h, GCFSEG_FACE, buf, m.nt + 4));
        CHECK(memcmp(buf, fl, m.nt * sizeof(uint32_t)) == 0);
        CHECK(buf[m.nt] == 0xDEADBEEFu && buf[m.nt + 3] == 0xDEADBEEFu);
        free(buf);
    }

    /* Fiedler vector: M-normalised (unit weights: M = I) and mean-free. */
    double *fv = get_fiedler(h, m.nv);
    {
        double sum = 0, sum2 = 0;
        int finite = 1;
        for (size_t v = 0; v < m.nv; v++) {
            if (!isfinite(fv[v])) finite = 0;
            sum += fv[v];
            sum2 += fv[v] * fv[v];
        }
        CHECK(finite);
        CHECK(fabs(sum) < 1e-8);
        CHECK(fabs(sum2 - 1.0) < 1e-8);
        /* The two poles lie at the two ends of the vector. */
        CHECK(fv[0] * fv[m.nv - 1] < 0.0);
        double *buf = xmalloc((m.nv + 1) * sizeof(double));
        CHECK_STATUS(GCFSEG_BUFFER_TOO_SMALL, gcfseg_get_fiedler_vector(h, buf, m.nv - 1));
        CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_get_fiedler_vector(h, NULL, m.nv));
        buf[m.nv] = 42.0;
        CHECK_STATUS(GCFSEG_OK, gcfseg_get_fiedler_vector(h, buf, m.nv + 1));
        CHECK(memcmp(buf, fv, m.nv * sizeof(double)) == 0 && buf[m.nv] == 42.0);
        free(buf);
    }

    /* Components and the profile. */
    size_t nc = 0;
    CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_component_count(h, &nc));
    CHECK(nc == 1);
    profile_t pr;
    {
        /* First call with NULL arrays: the sizes. */
        gcfseg_fiedler_profile q = {.struct_size = sizeof(gcfseg_fiedler_profile)};
        CHECK_STATUS(GCFSEG_OK, gcfseg_get_fiedler_profile(h, 0, &q));
        CHECK(q.n_vertices == m.nv);
        CHECK(q.n_cuts == 2); /* k - 1 */
        size_t expected_window = (size_t)floor(0.05 * (double)m.nv + 0.5);
        CHECK(q.window == expected_window);
        CHECK(q.multiplicity == 1);
        CHECK(q.lambda2 > 0.0 && q.lambda3 > q.lambda2);
        /* capacities too small */
        uint32_t *vbuf = xmalloc(m.nv * sizeof(uint32_t));
        double *dbuf = xmalloc(m.nv * sizeof(double));
        double tbuf[2];
        uint32_t cbuf[2];
        q.vertices = vbuf;
        q.capacity = m.nv - 1;
        CHECK_STATUS(GCFSEG_BUFFER_TOO_SMALL, gcfseg_get_fiedler_profile(h, 0, &q));
        CHECK(strstr(errmsg(), "capacity") != NULL);
        CHECK(q.n_vertices == m.nv); /* the scalars are filled anyway */
        q.vertices = NULL;
        q.filtered = dbuf;
        CHECK_STATUS(GCFSEG_BUFFER_TOO_SMALL, gcfseg_get_fiedler_profile(h, 0, &q));
        q.capacity = m.nv;
        CHECK_STATUS(GCFSEG_OK, gcfseg_get_fiedler_profile(h, 0, &q)); /* one array only */
        q.filtered = NULL;
        q.thresholds = tbuf;
        q.cut_capacity = 1;
        CHECK_STATUS(GCFSEG_BUFFER_TOO_SMALL, gcfseg_get_fiedler_profile(h, 0, &q));
        CHECK(strstr(errmsg(), "cut_capacity") != NULL);
        q.thresholds = NULL;
        q.cut_positions = cbuf;
        CHECK_STATUS(GCFSEG_BUFFER_TOO_SMALL, gcfseg_get_fiedler_profile(h, 0, &q));
        q.cut_capacity = 2;
        CHECK_STATUS(GCFSEG_OK, gcfseg_get_fiedler_profile(h, 0, &q));
        /* component out of range, struct_size 0 */
        CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_get_fiedler_profile(h, 1, &q));
        CHECK(strstr(errmsg(), "component 1") != NULL);
        CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_get_fiedler_profile(h, SIZE_MAX, &q));
        q.struct_size = 0;
        CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_get_fiedler_profile(h, 0, &q));
        free(vbuf);
        free(dbuf);
    }
    CHECK(get_profile(h, 0, &pr));
    check_profile(&pr, fv, m.nv, member, 1);
    /* Both cuts are at the neck: on the tube (|z| < 1.05) or next to it, not in the bulk of a
     * sphere (|z| > 1.3), although the filtered profile may peak anywhere along the tube. */
    {
        int on_tube = 1;
        for (size_t j = 0; j < pr.p.n_cuts; j++) {
            uint32_t v = pr.vertices[pr.cut_positions[j]];
            if (!(fabs(m.pos[3 * v + 2]) < 1.3)) on_tube = 0;
        }
        CHECK(on_tube);
    }
    /* With the cuts as drawn (raw_boundaries), the profile's thresholds separate the labels:
     * vertex label = number of thresholds <= u; moved onto the creases, the cuts stay at the
     * neck (check_dumbbell_parts above) and most vertices keep their band. */
    {
        gcfseg_fiedler_params raw = params_k(3, GCFSEG_WEIGHTS_UNIT, 0);
        CHECK(raw.raw_boundaries == 0); /* the default moves the cuts */
        raw.raw_boundaries = 1;
        CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, &raw));
        uint32_t *vr = get_labels(h, GCFSEG_VERTEX, m.nv);
        int bands_ok = 1;
        size_t kept = 0;
        for (size_t v = 0; v < m.nv; v++) {
            uint32_t b = 0;
            for (size_t j = 0; j < pr.p.n_cuts; j++) b += pr.thresholds[j] <= fv[v];
            if (vr[v] != b) bands_ok = 0;
            kept += vl[v] == b;
        }
        CHECK(bands_ok);
        CHECK(kept >= m.nv * 9 / 10);
        free(vr);
    }

    /* Interactive mode: the automatic thresholds given back reproduce the labels. */
    {
        double t[2] = {pr.thresholds[0], pr.thresholds[1]};
        p = params_k(3, GCFSEG_WEIGHTS_UNIT, 0);
        p.thresholds = t;
        p.n_thresholds = 2;
        CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, &p));
        CHECK(segment_count(h) == 3);
        uint32_t *vl2 = get_labels(h, GCFSEG_VERTEX, m.nv);
        uint32_t *fl2 = get_labels(h, GCFSEG_FACE, m.nt);
        CHECK(memcmp(vl, vl2, m.nv * sizeof(uint32_t)) == 0);
        CHECK(memcmp(fl, fl2, m.nt * sizeof(uint32_t)) == 0);
        profile_t pr2;
        CHECK(get_profile(h, 0, &pr2));
        CHECK(pr2.p.n_cuts == 2);
        check_profile(&pr2, fv, m.nv, member, 0);
        CHECK(pr2.thresholds[0] == t[0] && pr2.thresholds[1] == t[1]);
        profile_free(&pr2);
        free(vl2);
        free(fl2);
        /* One threshold at the middle: the two spheres. */
        double mid = 0.5 * (pr.sorted[0] + pr.sorted[m.nv - 1]);
        p.thresholds = &mid;
        p.n_thresholds = 1;
        p.k = 7; /* ignored in interactive mode */
        CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, &p));
        CHECK(segment_count(h) == 2);
        vl2 = get_labels(h, GCFSEG_VERTEX, m.nv);
        fl2 = get_labels(h, GCFSEG_FACE, m.nt);
        check_dumbbell_parts(&m, vl2, fl2, 1.1);
        free(vl2);
        free(fl2);
        /* Thresholds outside the range of the Fiedler values leave a band empty. */
        double above[2] = {t[0], pr.sorted[m.nv - 1] + 1.0};
        p.thresholds = above;
        p.n_thresholds = 2;
        CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_fiedler_segment(h, &p));
        CHECK(strstr(errmsg(), "thresholds[1]") != NULL);
        double below = pr.sorted[0] - 1.0;
        p.thresholds = &below;
        p.n_thresholds = 1;
        CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_fiedler_segment(h, &p));
        double at_min = pr.sorted[0]; /* nothing is below the smallest value */
        p.thresholds = &at_min;
        CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_fiedler_segment(h, &p));
        CHECK(segment_count(h) == 2); /* kept */
    }

    /* split_connected on bands that are connected: nothing changes. */
    p = params_k(3, GCFSEG_WEIGHTS_UNIT, 1);
    CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, &p));
    CHECK(segment_count(h) == count);
    {
        uint32_t *fl2 = get_labels(h, GCFSEG_FACE, m.nt);
        CHECK(memcmp(fl, fl2, m.nt * sizeof(uint32_t)) == 0);
        CHECK(segments_edge_connected(&m, fl2, count));
        free(fl2);
    }

    /* Refinement: segment 0 (a sphere) into 2. */
    CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, NULL));
    {
        uint32_t target = 0;
        p = params_k(2, GCFSEG_WEIGHTS_UNIT, 0);
        CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_fiedler_refine(h, (uint32_t)count, &p));
        CHECK(strstr(errmsg(), "segment 3") != NULL);
        CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_fiedler_refine(h, UINT32_MAX, &p));
        p.window = 2.0;
        CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_fiedler_refine(h, target, &p));
        p.window = 0.05;
        CHECK(segment_count(h) == count); /* failures kept the segmentation */
        CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_refine(h, target, &p));
        size_t count2 = segment_count(h);
        CHECK(count2 == count + 1);
        uint32_t *vl2 = get_labels(h, GCFSEG_VERTEX, m.nv);
        uint32_t *fl2 = get_labels(h, GCFSEG_FACE, m.nt);
        CHECK(labels_valid(fl2, m.nt, count2, NULL));
        CHECK(labels_valid(vl2, m.nv, count2, NULL));
        int others_ok = 1, refined_ok = 1, vertices_ok = 1;
        unsigned char *sub = calloc(m.nv, 1);
        size_t n_sub = 0;
        for (size_t f = 0; f < m.nt; f++) {
            if (fl[f] != target) {
                if (fl2[f] != fl[f]) others_ok = 0;
            } else {
                if (fl2[f] != target && fl2[f] != count) refined_ok = 0;
                for (int k = 0; k < 3; k++) sub[m.tri[3 * f + k]] = 1;
            }
        }
        for (size_t v = 0; v < m.nv; v++) {
            n_sub += sub[v];
            if (vl[v] != target && vl2[v] != vl[v]) vertices_ok = 0;
            if (vl[v] == target && vl2[v] != target && vl2[v] != count) vertices_ok = 0;
        }
        CHECK(others_ok);
        CHECK(refined_ok);
        CHECK(vertices_ok);
        /* The getters now describe the refined segment. */
        CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_component_count(h, &nc));
        CHECK(nc == 1);
        double *fv2 = get_fiedler(h, m.nv);
        int nan_ok = 1;
        for (size_t v = 0; v < m.nv; v++) {
            if (sub[v] ? !isfinite(fv2[v]) : !isnan(fv2[v])) nan_ok = 0;
        }
        CHECK(nan_ok);
        profile_t pr3;
        CHECK(get_profile(h, 0, &pr3));
        CHECK(pr3.p.n_vertices == n_sub);
        CHECK(pr3.p.n_cuts == 1);
        check_profile(&pr3, fv2, m.nv, sub, 1);
        profile_free(&pr3);
        /* Refining with interactive thresholds, and a further refinement of the new piece. */
        double t = 0.0;
        p.thresholds = &t;
        p.n_thresholds = 1;
        CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_refine(h, (uint32_t)count, &p));
        CHECK(segment_count(h) == count2 + 1);
        free(fv2);
        free(sub);
        free(vl2);
        free(fl2);
    }

    /* Cotangent weights. */
    p = params_k(2, GCFSEG_WEIGHTS_COTANGENT, 0);
    CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, &p));
    CHECK(segment_count(h) == 2);
    {
        uint32_t *vl2 = get_labels(h, GCFSEG_VERTEX, m.nv);
        uint32_t *fl2 = get_labels(h, GCFSEG_FACE, m.nt);
        CHECK(labels_valid(vl2, m.nv, 2, NULL));
        check_dumbbell_parts(&m, vl2, fl2, 1.1);
        free(vl2);
        free(fl2);
        p.k = 3;
        CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, &p));
        CHECK(segment_count(h) == 3);
        vl2 = get_labels(h, GCFSEG_VERTEX, m.nv);
        fl2 = get_labels(h, GCFSEG_FACE, m.nt);
        check_dumbbell_parts(&m, vl2, fl2, 1.5);
        profile_t pc;
        double *fc = get_fiedler(h, m.nv);
        CHECK(get_profile(h, 0, &pc));
        check_profile(&pc, fc, m.nv, member, 1);
        profile_free(&pc);
        free(fc);
        free(vl2);
        free(fl2);
    }

    profile_free(&pr);
    free(fv);
    free(vl);
    free(fl);
    free(member);
    if (keep) {
        *keep = h;
        *keep_mesh = m;
    } else {
        gcfseg_mesh_free(h);
        mesh_clear(&m);
    }
}

/* The same geometry as floats. */
static void test_float_mesh(void) {
    section("gcfseg_mesh_new_float: big dumbbell");
    mesh_t m = {0};
    make_big_dumbbell(&m);
    float *pf = xmalloc(3 * m.nv * sizeof(float));
    for (size_t i = 0; i < 3 * m.nv; i++) pf[i] = (float)m.pos[i];
    gcfseg_mesh *h = NULL;
    CHECK_STATUS(GCFSEG_OK, gcfseg_mesh_new_float(pf, m.nv, m.tri, m.nt, &h));
    gcfseg_mesh_stats info;
    info.struct_size = sizeof info;
    CHECK_STATUS(GCFSEG_OK, gcfseg_mesh_info(h, &info));
    CHECK(info.n_vertices == m.nv && info.n_faces == m.nt && info.n_components == 1);
    gcfseg_fiedler_params p = params_k(2, GCFSEG_WEIGHTS_UNIT, 0);
    CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, &p));
    CHECK(segment_count(h) == 2);
    uint32_t *vl = get_labels(h, GCFSEG_VERTEX, m.nv);
    uint32_t *fl = get_labels(h, GCFSEG_FACE, m.nt);
    check_dumbbell_parts(&m, vl, fl, 1.1);
    free(vl);
    free(fl);
    free(pf);
    gcfseg_mesh_free(h);
    mesh_clear(&m);
}

/* Bands that are not connected (the middle band of a ring), split into pieces. */
static void test_split_connected(void) {
    section("split_connected: elliptical torus");
    mesh_t m = {0};
    add_torus(&m, 48, 10, 3.0, 2.0, 0.5); /* 480 vertices: sparse path */
    gcfseg_mesh *h = new_handle(&m);
    gcfseg_fiedler_params p = params_k(1, GCFSEG_WEIGHTS_UNIT, 0);
    CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, &p));
    CHECK(segment_count(h) == 1);
    double *fv = get_fiedler(h, m.nv);
    double lo = fv[0], hi = fv[0];
    for (size_t v = 0; v < m.nv; v++) {
        if (fv[v] < lo) lo = fv[v];
        if (fv[v] > hi) hi = fv[v];
    }
    double t[2] = {lo + 0.3 * (hi - lo), lo + 0.7 * (hi - lo)};
    p.thresholds = t;
    p.n_thresholds = 2;
    CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, &p));
    size_t count = segment_count(h);
    CHECK(count == 3);
    uint32_t *fl = get_labels(h, GCFSEG_FACE, m.nt);
    CHECK(!segments_edge_connected(&m, fl, count)); /* the middle band is two arcs */
    free(fl);
    p.split_connected = 1;
    CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, &p));
    size_t split = segment_count(h);
    CHECK(split == 4);
    CHECK(split >= count);
    fl = get_labels(h, GCFSEG_FACE, m.nt);
    uint32_t *vl = get_labels(h, GCFSEG_VERTEX, m.nv);
    CHECK(labels_valid(fl, m.nt, split, NULL));
    CHECK(segments_edge_connected(&m, fl, split));
    {
        int ok = 1;
        for (size_t v = 0; v < m.nv; v++) ok &= vl[v] < split;
        CHECK(ok);
    }
    free(fl);
    free(vl);
    free(fv);
    gcfseg_mesh_free(h);
    mesh_clear(&m);
}

/* Two ellipsoids, a lone triangle and an unreferenced vertex in one mesh. */
static void test_components(void) {
    section("several components and an unreferenced vertex");
    mesh_t m = {0};
    uint32_t a0 = add_ellipsoid(&m, 24, 19, 1.0, 2.0, 0.0); /* 458 vertices: sparse */
    uint32_t a1 = (uint32_t)m.nv;
    uint32_t lone = add_vertex(&m, 2.5, 0.0, 0.0); /* unreferenced, between the two */
    uint32_t b0 = add_ellipsoid(&m, 16, 13, 0.8, 1.5, 5.0); /* 210 vertices: dense */
    uint32_t b1 = (uint32_t)m.nv;
    uint32_t c0 = add_vertex(&m, 10, 0, 0);
    add_vertex(&m, 11, 0, 0);
    add_vertex(&m, 10, 1, 0);
    add_tri(&m, c0, c0 + 1, c0 + 2);
    uint32_t c1 = (uint32_t)m.nv;
    (void)a0;

    gcfseg_mesh *h = new_handle(&m);
    gcfseg_mesh_stats info;
    info.struct_size = sizeof info;
    CHECK_STATUS(GCFSEG_OK, gcfseg_mesh_info(h, &info));
    CHECK(info.n_components == 3);
    CHECK(info.n_unreferenced_vertices == 1);
    CHECK(info.n_boundary_edges == 3);

    unsigned char *unref = calloc(m.nv, 1);
    unref[lone] = 1;
    uint32_t ks[3] = {2, 3, 1};
    for (int run = 0; run < 3; run++) {
        gcfseg_fiedler_params p = params_k(ks[run], GCFSEG_WEIGHTS_UNIT, 0);
        CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, &p)); /* never fails */
        size_t count = segment_count(h);
        size_t nc = 0;
        CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_component_count(h, &nc));
        CHECK(nc == 3);
        uint32_t *vl = get_labels(h, GCFSEG_VERTEX, m.nv);
        uint32_t *fl = get_labels(h, GCFSEG_FACE, m.nt);
        CHECK(vl[lone] == GCFSEG_NO_LABEL);
        CHECK(labels_valid(vl, m.nv, count, unref));
        /* Face labels: in range, and together with the vertex labels every label is used.
         * (The lone triangle may get two bands, one of them holding a vertex but no face.) */
        {
            unsigned char *used = calloc(count, 1);
            int range_ok = 1, all_used = 1;
            for (size_t f = 0; f < m.nt; f++) {
                if (fl[f] < count) used[fl[f]] = 1;
                else range_ok = 0;
            }
            for (size_t v = 0; v < m.nv; v++) {
                if (vl[v] < count) used[vl[v]] = 1;
            }
            for (size_t c = 0; c < count; c++) all_used &= used[c];
            CHECK(range_ok);
            CHECK(all_used);
            free(used);
            /* A segment without faces cannot be refined. */
            used = calloc(count, 1);
            for (size_t f = 0; f < m.nt; f++) used[fl[f]] = 1;
            for (size_t c = 0; c < count; c++) {
                if (!used[c]) {
                    gcfseg_fiedler_params q = params_k(2, GCFSEG_WEIGHTS_UNIT, 0);
                    CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_fiedler_refine(h, (uint32_t)c, &q));
                    CHECK(strstr(errmsg(), "no faces") != NULL);
                }
            }
            free(used);
        }
        /* The two ellipsoids get k labels each; the lone triangle at least one; the label
         * sets of the components are disjoint. */
        uint32_t min_a = UINT32_MAX, max_a = 0, min_b = UINT32_MAX, max_b = 0,
                 min_c = UINT32_MAX, max_c = 0;
        for (uint32_t v = 0; v < m.nv; v++) {
            uint32_t l = vl[v];
            if (v < a1) { if (l < min_a) min_a = l; if (l > max_a) max_a = l; }
            else if (v >= b0 && v < b1) { if (l < min_b) min_b = l; if (l > max_b) max_b = l; }
            else if (v >= c0 && v < c1) { if (l < min_c) min_c = l; if (l > max_c) max_c = l; }
        }
        CHECK(max_a - min_a + 1 == ks[run]);
        CHECK(max_b - min_b + 1 == ks[run]);
        {
            /* every label of the two ellipsoids has faces */
            unsigned char *has_face = calloc(count, 1);
            for (size_t f = 0; f < m.nt; f++) has_face[fl[f]] = 1;
            int ok = 1;
            for (uint32_t l = min_a; l <= max_b; l++) ok &= has_face[l];
            CHECK(ok);
            free(has_face);
        }
        CHECK(max_a < min_b && max_b < min_c);
        CHECK(max_c < count);
        /* Profiles per component: the vertices of that component. */
        double *fv = get_fiedler(h, m.nv);
        CHECK(isnan(fv[lone]));
        unsigned char *member = calloc(m.nv, 1);
        const uint32_t ranges[3][2] = {{0, a1}, {b0, b1}, {c0, c1}};
        for (size_t c = 0; c < 2; c++) {
            memset(member, 0, m.nv);
            for (uint32_t v = ranges[c][0]; v < ranges[c][1]; v++) member[v] = 1;
            profile_t pr;
            CHECK(get_profile(h, c, &pr));
            check_profile(&pr, fv, m.nv, member, 1);
            CHECK(pr.p.n_cuts == ks[run] - 1);
            profile_free(&pr);
        }
        {
            profile_t pr;
            CHECK(get_profile(h, 2, &pr));
            CHECK(pr.p.n_vertices == 3);
            profile_free(&pr);
        }
        gcfseg_fiedler_profile q = {.struct_size = sizeof(gcfseg_fiedler_profile)};
        CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_get_fiedler_profile(h, 3, &q));
        free(member);
        free(fv);
        free(vl);
        free(fl);
    }
    /* split_connected with several components: every segment connected, and no fewer
     * segments than the unsplit segmentation had segments with faces. (A segment without
     * faces, here a one-vertex band of the lone triangle, has no piece and disappears.) */
    {
        gcfseg_fiedler_params p = params_k(3, GCFSEG_WEIGHTS_UNIT, 0);
        CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, &p));
        size_t count = segment_count(h);
        size_t with_faces = 0;
        {
            uint32_t *fl0 = get_labels(h, GCFSEG_FACE, m.nt);
            unsigned char *used = calloc(count, 1);
            for (size_t f = 0; f < m.nt; f++) used[fl0[f]] = 1;
            for (size_t c = 0; c < count; c++) with_faces += used[c];
            free(used);
            free(fl0);
        }
        p.split_connected = 1;
        CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, &p));
        size_t split = segment_count(h);
        CHECK(split >= with_faces);
        uint32_t *fl = get_labels(h, GCFSEG_FACE, m.nt);
        uint32_t *vl = get_labels(h, GCFSEG_VERTEX, m.nv);
        CHECK(labels_valid(fl, m.nt, split, NULL));
        CHECK(segments_edge_connected(&m, fl, split));
        CHECK(vl[lone] == GCFSEG_NO_LABEL);
        free(fl);
        free(vl);
    }
    /* Cotangent weights too. */
    {
        gcfseg_fiedler_params p = params_k(2, GCFSEG_WEIGHTS_COTANGENT, 0);
        CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, &p));
        uint32_t *vl = get_labels(h, GCFSEG_VERTEX, m.nv);
        CHECK(vl[lone] == GCFSEG_NO_LABEL);
        free(vl);
    }
    free(unref);
    gcfseg_mesh_free(h);
    mesh_clear(&m);
}

static void test_progress(void) {
    section("progress callback, cancellation, GCFSEG_BUSY");
    mesh_t m = {0};
    make_big_dumbbell(&m);
    progress_log log;

    /* A full run on a fresh handle: fractions in [0, 1], non-decreasing, named stages. */
    gcfseg_mesh *h = new_handle(&m);
    memset(&log, 0, sizeof log);
    CHECK_STATUS(GCFSEG_OK, gcfseg_mesh_set_progress(h, progress_cb, &log));
    CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, NULL));
    printf("   progress: %d calls, stages:%s\n", log.calls, log.stages);
    CHECK(log.calls >= 3);
    CHECK(log.out_of_range == 0);
    CHECK(log.decreasing == 0);
    CHECK(log.null_stage == 0 && log.empty_stage == 0);
    CHECK(log.first >= 0.0f && log.first < 0.5f);
    CHECK(log.last == 1.0f);
    CHECK(segment_count(h) == 3);
    /* Refinement reports progress too. */
    memset(&log, 0, sizeof log);
    gcfseg_fiedler_params p = params_k(2, GCFSEG_WEIGHTS_UNIT, 0);
    CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_refine(h, 0, &p));
    CHECK(log.calls >= 1 && log.out_of_range == 0 && log.decreasing == 0);
    CHECK(log.null_stage == 0);
    /* Cancelled on a handle with results: CANCELLED, the earlier results kept. */
    size_t before = segment_count(h);
    memset(&log, 0, sizeof log);
    log.cancel_at = 1;
    p = params_k(2, GCFSEG_WEIGHTS_COTANGENT, 0);
    CHECK_STATUS(GCFSEG_CANCELLED, gcfseg_fiedler_segment(h, &p));
    CHECK(strstr(errmsg(), "cancel") != NULL);
    CHECK(log.calls == 1);
    CHECK(segment_count(h) == before);
    memset(&log, 0, sizeof log);
    log.cancel_at = 1;
    CHECK_STATUS(GCFSEG_CANCELLED, gcfseg_fiedler_refine(h, 0, &p));
    CHECK(segment_count(h) == before);
    /* Removing the callback: the same handle segments fine. */
    CHECK_STATUS(GCFSEG_OK, gcfseg_mesh_set_progress(h, NULL, NULL));
    memset(&log, 0, sizeof log);
    CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, &p));
    CHECK(log.calls == 0);
    CHECK(segment_count(h) == 2);
    gcfseg_mesh_free(h);

    /* Cancelled on a fresh handle, at the first report and in the middle of the solver. */
    h = new_handle(&m);
    memset(&log, 0, sizeof log);
    log.cancel_at = 1;
    CHECK_STATUS(GCFSEG_OK, gcfseg_mesh_set_progress(h, progress_cb, &log));
    CHECK_STATUS(GCFSEG_CANCELLED, gcfseg_fiedler_segment(h, NULL));
    CHECK(log.calls == 1);
    size_t n = 0;
    CHECK_STATUS(GCFSEG_NOT_READY, gcfseg_segment_count(h, &n));
    memset(&log, 0, sizeof log);
    log.cancel_at = 3;
    CHECK_STATUS(GCFSEG_CANCELLED, gcfseg_fiedler_segment(h, NULL));
    CHECK(log.calls == 3);
    CHECK_STATUS(GCFSEG_NOT_READY, gcfseg_segment_count(h, &n));
    CHECK_STATUS(GCFSEG_OK, gcfseg_mesh_set_progress(h, NULL, NULL));
    CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, NULL));
    CHECK(segment_count(h) == 3);
    gcfseg_mesh_free(h);

    /* BUSY: calls on the running handle from its own callback; another handle is free. */
    h = new_handle(&m);
    mesh_t small = {0};
    make_small_dumbbell(&small);
    gcfseg_mesh *other = new_handle(&small);
    memset(&log, 0, sizeof log);
    log.busy_handle = h;
    log.idle_handle = other;
    CHECK_STATUS(GCFSEG_OK, gcfseg_mesh_set_progress(h, progress_cb, &log));
    CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, NULL)); /* the outer call succeeds */
    CHECK(gcfseg_last_error_message(NULL, 0) == 0); /* and clears the inner BUSY message */
    CHECK(log.probes == 1);
    CHECK_STATUS(GCFSEG_BUSY, log.count_status);
    CHECK_STATUS(GCFSEG_BUSY, log.labels_status);
    CHECK_STATUS(GCFSEG_BUSY, log.info_status);
    CHECK_STATUS(GCFSEG_BUSY, log.progress_status);
    CHECK_STATUS(GCFSEG_OK, log.idle_status);
    CHECK(segment_count(h) == 3);
    CHECK(log.calls > 1); /* the callback stayed installed: set_progress was refused */
    gcfseg_mesh_free(other);
    gcfseg_mesh_free(h);
    mesh_clear(&small);
    mesh_clear(&m);
}

static void test_memory_limit(void) {
    section("gcfseg_mesh_set_memory_limit");
    mesh_t big = {0}, small = {0};
    make_big_dumbbell(&big);
    make_small_dumbbell(&small);
    mesh_t *meshes[2] = {&big, &small};
    for (int i = 0; i < 2; i++) {
        gcfseg_mesh *h = new_handle(meshes[i]);
        CHECK_STATUS(GCFSEG_OK, gcfseg_mesh_set_memory_limit(h, 1000));
        CHECK_STATUS(GCFSEG_TOO_LARGE, gcfseg_fiedler_segment(h, NULL));
        CHECK(strstr(errmsg(), "memory limit") != NULL);
        gcfseg_fiedler_params p = params_k(2, GCFSEG_WEIGHTS_COTANGENT, 0);
        CHECK_STATUS(GCFSEG_TOO_LARGE, gcfseg_fiedler_segment(h, &p));
        size_t n = 0;
        CHECK_STATUS(GCFSEG_NOT_READY, gcfseg_segment_count(h, &n));
        CHECK_STATUS(GCFSEG_OK, gcfseg_mesh_set_memory_limit(h, 0)); /* the default again */
        CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, NULL));
        CHECK(segment_count(h) == 3);
        CHECK_STATUS(GCFSEG_OK, gcfseg_mesh_set_memory_limit(h, UINT64_MAX));
        CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, &p));
        CHECK(segment_count(h) == 2);
        gcfseg_mesh_free(h);
    }
    mesh_clear(&big);
    mesh_clear(&small);
}

/* GCFSEG_NUMERICAL_FAILURE: coordinates so large that cotangent weights overflow. */
static void test_numerical_failure(void) {
    section("GCFSEG_NUMERICAL_FAILURE: cotangent weights of huge coordinates");
    mesh_t m = {0};
    make_small_dumbbell(&m);
    /* Edge lengths ~1e99: their squares are finite (the faces are not degenerate), but the
     * squared norms of the edge cross products (~1e400) overflow. */
    for (size_t i = 0; i < 3 * m.nv; i++) m.pos[i] *= 1e100;
    gcfseg_mesh *h = new_handle(&m);
    gcfseg_fiedler_params p = params_k(2, GCFSEG_WEIGHTS_COTANGENT, 0);
    CHECK_STATUS(GCFSEG_NUMERICAL_FAILURE, gcfseg_fiedler_segment(h, &p));
    CHECK(strlen(errmsg()) > 0);
    size_t n = 0;
    CHECK_STATUS(GCFSEG_NOT_READY, gcfseg_segment_count(h, &n));
    /* Unit weights ignore the geometry: the same mesh segments. */
    p.weights = GCFSEG_WEIGHTS_UNIT;
    CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, &p));
    CHECK(segment_count(h) == 2);
    gcfseg_mesh_free(h);
    mesh_clear(&m);
}

/* ------------------------------------------------------------------------------------------ */
/* Determinism and threads                                                                    */
/* ------------------------------------------------------------------------------------------ */

typedef struct {
    gcfseg_mesh *handle;
    uint32_t weights;
    size_t nv, nt;
    pthread_barrier_t *barrier;
    /* results */
    int status_k2, status_k3;
    size_t count_k2, count_k3;
    uint32_t *vl, *fl; /* of the k = 3 run */
    double *fv;
    size_t inherited_error_len;
} thread_job;

static void *thread_main(void *arg) {
    thread_job *job = arg;
    /* The last error message is per thread: a new thread starts with none. */
    job->inherited_error_len = gcfseg_last_error_message(NULL, 0);
    pthread_barrier_wait(job->barrier);
    gcfseg_fiedler_params p;
    gcfseg_fiedler_params_default(&p);
    p.weights = job->weights;
    p.k = 2;
    job->status_k2 = (int)gcfseg_fiedler_segment(job->handle, &p);
    gcfseg_segment_count(job->handle, &job->count_k2);
    p.k = 3;
    job->status_k3 = (int)gcfseg_fiedler_segment(job->handle, &p);
    gcfseg_segment_count(job->handle, &job->count_k3);
    job->vl = xmalloc(job->nv * sizeof(uint32_t));
    job->fl = xmalloc(job->nt * sizeof(uint32_t));
    job->fv = xmalloc(job->nv * sizeof(double));
    gcfseg_get_labels(job->handle, GCFSEG_VERTEX, job->vl, job->nv);
    gcfseg_get_labels(job->handle, GCFSEG_FACE, job->fl, job->nt);
    gcfseg_get_fiedler_vector(job->handle, job->fv, job->nv);
    return NULL;
}

static void test_determinism_and_threads(void) {
    section("determinism and two threads on two handles");
    mesh_t m = {0};
    make_big_dumbbell(&m);
    const uint32_t weights[2] = {GCFSEG_WEIGHTS_UNIT, GCFSEG_WEIGHTS_COTANGENT};

    /* Single-threaded reference runs, on two handles each: identical. */
    uint32_t *ref_vl[2], *ref_fl[2];
    double *ref_fv[2];
    for (int w = 0; w < 2; w++) {
        gcfseg_mesh *a = new_handle(&m), *b = new_handle(&m);
        gcfseg_fiedler_params p = params_k(3, weights[w], 0);
        CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(a, &p));
        CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(b, &p));
        ref_vl[w] = get_labels(a, GCFSEG_VERTEX, m.nv);
        ref_fl[w] = get_labels(a, GCFSEG_FACE, m.nt);
        ref_fv[w] = get_fiedler(a, m.nv);
        uint32_t *vl = get_labels(b, GCFSEG_VERTEX, m.nv);
        uint32_t *fl = get_labels(b, GCFSEG_FACE, m.nt);
        double *fv = get_fiedler(b, m.nv);
        CHECK(memcmp(vl, ref_vl[w], m.nv * sizeof(uint32_t)) == 0);
        CHECK(memcmp(fl, ref_fl[w], m.nt * sizeof(uint32_t)) == 0);
        CHECK(memcmp(fv, ref_fv[w], m.nv * sizeof(double)) == 0);
        free(vl);
        free(fl);
        free(fv);
        gcfseg_mesh_free(a);
        gcfseg_mesh_free(b);
    }

    pthread_barrier_t barrier;
    CHECK(pthread_barrier_init(&barrier, NULL, 2) == 0);
    thread_job jobs[2];
    pthread_t threads[2];
    memset(jobs, 0, sizeof jobs);
    for (int i = 0; i < 2; i++) {
        jobs[i].handle = new_handle(&m);
        jobs[i].weights = weights[i];
        jobs[i].nv = m.nv;
        jobs[i].nt = m.nt;
        jobs[i].barrier = &barrier;
        jobs[i].inherited_error_len = (size_t)-1;
    }
    /* Leave an error message on this thread; the workers must not see it, nor change it. */
    gcfseg_fiedler_params bad = params_k(3, GCFSEG_WEIGHTS_UNIT, 0);
    bad.window = NAN;
    CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_fiedler_segment(jobs[0].handle, &bad));
    size_t main_error_len = gcfseg_last_error_message(NULL, 0);
    CHECK(main_error_len > 0);
    for (int i = 0; i < 2; i++) {
        CHECK(pthread_create(&threads[i], NULL, thread_main, &jobs[i]) == 0);
    }
    for (int i = 0; i < 2; i++) {
        CHECK(pthread_join(threads[i], NULL) == 0);
    }
    pthread_barrier_destroy(&barrier);
    for (int i = 0; i < 2; i++) {
        CHECK(jobs[i].inherited_error_len == 0);
        CHECK_STATUS(GCFSEG_OK, jobs[i].status_k2);
        CHECK_STATUS(GCFSEG_OK, jobs[i].status_k3);
        CHECK(jobs[i].count_k2 == 2 && jobs[i].count_k3 == 3);
        CHECK(memcmp(jobs[i].vl, ref_vl[i], m.nv * sizeof(uint32_t)) == 0);
        CHECK(memcmp(jobs[i].fl, ref_fl[i], m.nt * sizeof(uint32_t)) == 0);
        CHECK(memcmp(jobs[i].fv, ref_fv[i], m.nv * sizeof(double)) == 0);
        free(jobs[i].vl);
        free(jobs[i].fl);
        free(jobs[i].fv);
        gcfseg_mesh_free(jobs[i].handle);
        free(ref_vl[i]);
        free(ref_fl[i]);
        free(ref_fv[i]);
    }
    /* This thread's message is untouched by the workers. */
    CHECK(gcfseg_last_error_message(NULL, 0) == main_error_len);
    mesh_clear(&m);
}

/* ------------------------------------------------------------------------------------------ */

static gcfseg_gcf_params gcf_params_k(uint32_t k, uint32_t mode, uint32_t iterations) {
    gcfseg_gcf_params p;
    memset(&p, 0xA5, sizeof p); /* garbage: the default function must fill every field */
    CHECK_STATUS(GCFSEG_OK, gcfseg_gcf_params_default(&p));
    p.k = k;
    p.mode = mode;
    p.iterations = iterations;
    return p;
}

static void test_gcf(void) {
    section("GCF metric, distance and segmentation (small dumbbell)");
    mesh_t m = {0};
    make_small_dumbbell(&m);
    gcfseg_mesh *h = new_handle(&m);

    /* Defaults: the automatic count (k = 0). */
    gcfseg_gcf_params defaults;
    CHECK_STATUS(GCFSEG_OK, gcfseg_gcf_params_default(&defaults));
    CHECK(defaults.k == 0 && defaults.mode == GCFSEG_MODE_AUTO && defaults.iterations == 100);
    gcfseg_gcf_params p = gcf_params_k(4, GCFSEG_MODE_AUTO, 100);
    CHECK(p.struct_size == sizeof p);
    CHECK(p.time_step == 0.01 && p.tolerance == 0.0 && p.sigma == 0.0 && p.feature_weight == 0.0);
    CHECK(p.initial_metric == GCFSEG_METRIC_HEAT && p.landmarks == 0 && p.dims == 0);
    CHECK(p.restarts == 50 && p.split_connected == 0 && p.threads == 0);
    CHECK_STATUS(GCFSEG_NULL_POINTER, (gcfseg_gcf_params_default)(NULL));
    CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_gcf_params_default_sized(&p, 2));

    /* GCF weights and the Fiedler getters before any metric or GCF segmentation. */
    gcfseg_fiedler_params fp = params_k(2, GCFSEG_WEIGHTS_GCF, 0);
    CHECK_STATUS(GCFSEG_NOT_READY, gcfseg_fiedler_segment(h, &fp));
    CHECK(strstr(errmsg(), "GCF") != NULL);

    /* One field: the initial heat distance is 0 at the source and grows along the dumbbell. */
    double *d = xmalloc(m.nv * sizeof(double));
    p = gcf_params_k(2, GCFSEG_MODE_EXACT, 0);
    CHECK_STATUS(GCFSEG_OK, gcfseg_gcf_distance(h, 0, &p, d, m.nv));
    int finite = 1;
    double dmin = INFINITY, dmax = -INFINITY;
    for (size_t v = 0; v < m.nv; v++) {
        if (!isfinite(d[v])) finite = 0;
        if (d[v] < dmin) dmin = d[v];
        if (d[v] > dmax) dmax = d[v];
    }
    CHECK(finite);
    CHECK(fabs(d[0]) < 1e-9 && dmin > -1e-9 && dmax > 3.0);
    p.iterations = 20;
    CHECK_STATUS(GCFSEG_OK, gcfseg_gcf_distance(h, 0, &p, d, m.nv));
    CHECK_STATUS(GCFSEG_BUFFER_TOO_SMALL, gcfseg_gcf_distance(h, 0, &p, d, m.nv - 1));
    CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_gcf_distance(h, 0, &p, NULL, m.nv));
    CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_gcf_distance(h, (uint32_t)m.nv, &p, d, m.nv));
    CHECK(strstr(errmsg(), "source") != NULL);
    CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_gcf_distance(NULL, 0, &p, d, m.nv));
    free(d);

    /* Rejected parameters, each with its own message (k = 0 is the automatic k: below). */
    gcfseg_gcf_params bad = p;
    bad = p; bad.mode = 7;
    CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_gcf_segment(h, &bad));
    CHECK(strstr(errmsg(), "mode") != NULL);
    bad = p; bad.initial_metric = 9;
    CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_compute_gcf_metric(h, &bad));
    CHECK(strstr(errmsg(), "initial_metric") != NULL);
    bad = p; bad.time_step = -1.0;
    CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_compute_gcf_metric(h, &bad));
    CHECK(strstr(errmsg(), "time_step") != NULL);
    bad = p; bad.sigma = NAN;
    CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_gcf_segment(h, &bad));
    CHECK(strstr(errmsg(), "sigma") != NULL);
    bad = p; bad.flow_vertices = 150; /* a proxy too small to keep the parts */
    CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_compute_gcf_metric(h, &bad));
    CHECK(strstr(errmsg(), "flow_vertices") != NULL);
    bad = p; bad.struct_size = sizeof bad + 8;
    CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_gcf_segment(h, &bad));
    CHECK(strstr(errmsg(), "struct_size") != NULL);
    CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_gcf_segment(NULL, &p));

    /* The exact metric over the memory limit: TOO_LARGE before anything is computed. */
    CHECK_STATUS(GCFSEG_OK, gcfseg_mesh_set_memory_limit(h, 100000));
    CHECK_STATUS(GCFSEG_TOO_LARGE, gcfseg_compute_gcf_metric(h, &p));
    CHECK(strstr(errmsg(), "landmark") != NULL);
    CHECK_STATUS(GCFSEG_OK, gcfseg_mesh_set_memory_limit(h, 0));
    /* A caller built against the header before flow_vertices: its smaller struct is read
       with the default for the missing field. */
    bad = p; bad.flow_vertices = 150;
    bad.struct_size = offsetof(gcfseg_gcf_params, flow_vertices);
    CHECK_STATUS(GCFSEG_OK, gcfseg_gcf_segment(h, &bad));

    /* k = 2, exact metric: the two spheres. */
    CHECK_STATUS(GCFSEG_OK, gcfseg_gcf_segment(h, &p));
    CHECK(segment_count(h) == 2);
    uint32_t *vl = get_labels(h, GCFSEG_VERTEX, m.nv);
    uint32_t *fl = get_labels(h, GCFSEG_FACE, m.nt);
    CHECK(labels_valid(vl, m.nv, 2, NULL));
    CHECK(labels_valid(fl, m.nt, 2, NULL));
    check_dumbbell_parts(&m, vl, fl, 1.1);
    /* The same parameters again (the stored metric is reused): the same labels. */
    CHECK_STATUS(GCFSEG_OK, gcfseg_compute_gcf_metric(h, &p));
    p.threads = 1;
    CHECK_STATUS(GCFSEG_OK, gcfseg_gcf_segment(h, &p));
    uint32_t *vl2 = get_labels(h, GCFSEG_VERTEX, m.nv);
    CHECK(memcmp(vl, vl2, m.nv * sizeof *vl) == 0);
    free(vl2);
    free(vl);
    free(fl);
    /* K above the vertex count is best effort (the stored metric is reused). */
    {
        gcfseg_gcf_params big = p;
        big.k = (uint32_t)m.nv + 1;
        size_t nw = 0, most = 0;
        char w[1024];
        CHECK_STATUS(GCFSEG_OK, gcfseg_gcf_segment(h, &big));
        most = segment_count(h);
        CHECK(most >= 2 && most <= m.nv);
        fl = get_labels(h, GCFSEG_FACE, m.nt);
        CHECK(labels_valid(fl, m.nt, most, NULL));
        free(fl);
        CHECK_STATUS(GCFSEG_OK, gcfseg_warning_count(h, &nw));
        CHECK(nw == 1);
        CHECK(gcfseg_get_warning(h, 0, w, sizeof w) > 0);
        CHECK(strstr(w, "is more than the mesh allows: the mesh has only ") != NULL);
        printf("   warning: %s\n", w);
        CHECK_STATUS(GCFSEG_OK, gcfseg_gcf_segment(h, &p));
        CHECK(segment_count(h) == 2);
        CHECK_STATUS(GCFSEG_OK, gcfseg_warning_count(h, &nw));
        CHECK(nw == 0);
    }

    /* No Fiedler vector after a GCF segmentation; refining it works. */
    double fv[1];
    size_t nc = 0;
    CHECK_STATUS(GCFSEG_NOT_READY, gcfseg_get_fiedler_vector(h, fv, 0));
    CHECK(strstr(errmsg(), "gcfseg_gcf_segment") != NULL);
    CHECK_STATUS(GCFSEG_NOT_READY, gcfseg_fiedler_component_count(h, &nc));
    fp = params_k(2, GCFSEG_WEIGHTS_UNIT, 0);
    CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_refine(h, 0, &fp));
    CHECK(segment_count(h) == 3);

    /* Landmark mode on the same mesh: the same two spheres. */
    p.mode = GCFSEG_MODE_LANDMARK;
    p.landmarks = 16;
    CHECK_STATUS(GCFSEG_OK, gcfseg_gcf_segment(h, &p));
    CHECK(segment_count(h) == 2);
    vl = get_labels(h, GCFSEG_VERTEX, m.nv);
    fl = get_labels(h, GCFSEG_FACE, m.nt);
    check_dumbbell_parts(&m, vl, fl, 1.1);
    free(vl);
    free(fl);

    /* The metric now stored makes GCF weights available to the Fiedler segmentation. */
    fp = params_k(2, GCFSEG_WEIGHTS_GCF, 0);
    CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, &fp));
    CHECK(segment_count(h) == 2);
    vl = get_labels(h, GCFSEG_VERTEX, m.nv);
    fl = get_labels(h, GCFSEG_FACE, m.nt);
    check_dumbbell_parts(&m, vl, fl, 1.1);
    free(vl);
    free(fl);

    /* Progress through the whole computation, and a cancel keeps the earlier results. */
    progress_log log;
    memset(&log, 0, sizeof log);
    CHECK_STATUS(GCFSEG_OK, gcfseg_mesh_set_progress(h, progress_cb, &log));
    p.mode = GCFSEG_MODE_EXACT;
    p.iterations = 5;
    CHECK_STATUS(GCFSEG_OK, gcfseg_gcf_segment(h, &p));
    printf("   progress: %d calls, stages:%s\n", log.calls, log.stages);
    CHECK(log.calls >= 3 && log.out_of_range == 0 && log.decreasing == 0);
    CHECK(log.last == 1.0f);
    CHECK(strstr(log.stages, "gcf-flow") != NULL);
    memset(&log, 0, sizeof log);
    log.cancel_at = 3;
    p.iterations = 6; /* another metric: recomputed, cancelled */
    CHECK_STATUS(GCFSEG_CANCELLED, gcfseg_gcf_segment(h, &p));
    CHECK(segment_count(h) == 2);
    gcfseg_mesh_free(h);
    mesh_clear(&m);
}

/* ------------------------------------------------------------------------------------------ */
/* Segment export: per-segment meshes and cut curves                                          */
/* ------------------------------------------------------------------------------------------ */

static void test_segment_export(void) {
    section("segment export: gcfseg_get_segment_mesh, gcfseg_get_boundaries");
    mesh_t m = {0};
    make_small_dumbbell(&m);
    gcfseg_mesh *h = new_handle(&m);
    gcfseg_segment_mesh sm = {.struct_size = sizeof(gcfseg_segment_mesh)};
    gcfseg_boundaries bd = {.struct_size = sizeof(gcfseg_boundaries)};
    CHECK_STATUS(GCFSEG_NOT_READY, gcfseg_get_segment_mesh(h, 0, &sm));
    CHECK_STATUS(GCFSEG_NOT_READY, gcfseg_get_boundaries(h, &bd));

    gcfseg_fiedler_params p = params_k(2, GCFSEG_WEIGHTS_UNIT, 0);
    CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, &p));
    size_t count = segment_count(h);
    CHECK(count == 2);
    uint32_t *fl = get_labels(h, GCFSEG_FACE, m.nt);

    /* Sizes first, then the arrays; the segments reassemble the mesh face by face. */
    unsigned char *seen = xmalloc(m.nt);
    memset(seen, 0, m.nt);
    size_t total_faces = 0;
    for (uint32_t s = 0; s < count; s++) {
        memset(&sm, 0, sizeof sm);
        sm.struct_size = sizeof sm;
        CHECK_STATUS(GCFSEG_OK, gcfseg_get_segment_mesh(h, s, &sm));
        CHECK(sm.struct_size == sizeof sm);
        CHECK(sm.n_vertices > 0 && sm.n_faces > 0);
        size_t nv = sm.n_vertices, nf = sm.n_faces;
        uint32_t *verts = xmalloc(nv * sizeof(uint32_t));
        uint32_t *faces = xmalloc(nf * sizeof(uint32_t));
        uint32_t *tris = xmalloc(3 * nf * sizeof(uint32_t));
        sm.vertices = verts;
        sm.vertex_capacity = nv;
        sm.faces = faces;
        sm.triangles = tris;
        sm.face_capacity = nf - 1;
        CHECK_STATUS(GCFSEG_BUFFER_TOO_SMALL, gcfseg_get_segment_mesh(h, s, &sm));
        CHECK(sm.n_faces == nf); /* the counts are filled even then */
        sm.face_capacity = nf;
        CHECK_STATUS(GCFSEG_OK, gcfseg_get_segment_mesh(h, s, &sm));
        int ok = 1;
        for (size_t i = 0; i + 1 < nv; i++) ok &= verts[i] < verts[i + 1];
        for (size_t i = 0; i < nf; i++) {
            uint32_t f = faces[i];
            ok &= f < m.nt && fl[f] == s && !seen[f];
            if (f >= m.nt) break;
            seen[f] = 1;
            for (int k = 0; k < 3; k++) {
                ok &= tris[3 * i + k] < nv && verts[tris[3 * i + k]] == m.tri[3 * f + k];
            }
        }
        CHECK(ok);
        total_faces += nf;
        /* Only the triangles (faces NULL) is fine too. */
        sm.faces = NULL;
        sm.vertices = NULL;
        CHECK_STATUS(GCFSEG_OK, gcfseg_get_segment_mesh(h, s, &sm));
        free(verts);
        free(faces);
        free(tris);
    }
    CHECK(total_faces == m.nt);
    free(seen);

    /* One closed loop around the neck, between segments 0 and 1. */
    memset(&bd, 0, sizeof bd);
    bd.struct_size = sizeof bd;
    CHECK_STATUS(GCFSEG_OK, gcfseg_get_boundaries(h, &bd));
    CHECK(bd.n_curves == 1);
    if (bd.n_curves == 1 && bd.n_points >= 3) {
        size_t np = bd.n_points;
        uint32_t labels[2] = {7, 7}, closed = 7, *points = xmalloc(np * sizeof(uint32_t));
        size_t npc = 0;
        bd.curve_capacity = 1;
        bd.labels = labels;
        bd.closed = &closed;
        bd.point_counts = &npc;
        bd.points = points;
        bd.point_capacity = np - 1;
        CHECK_STATUS(GCFSEG_BUFFER_TOO_SMALL, gcfseg_get_boundaries(h, &bd));
        bd.point_capacity = np;
        bd.curve_capacity = 0;
        CHECK_STATUS(GCFSEG_BUFFER_TOO_SMALL, gcfseg_get_boundaries(h, &bd));
        bd.curve_capacity = 1;
        CHECK_STATUS(GCFSEG_OK, gcfseg_get_boundaries(h, &bd));
        CHECK(labels[0] == 0 && labels[1] == 1 && closed == 1 && npc == np);
        /* Every point between the spheres' centres (z = -2, 2), at the neck. */
        int on_neck = 1;
        for (size_t i = 0; i < np; i++) {
            const double *q = m.pos + 3 * points[i];
            on_neck &= fabs(q[2]) < 2.0;
        }
        CHECK(on_neck);
        free(points);
    }

    /* Rejected inputs, each with its own status. */
    memset(&sm, 0, sizeof sm);
    sm.struct_size = sizeof sm;
    CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_get_segment_mesh(h, (uint32_t)count, &sm));
    CHECK(strstr(errmsg(), "segment 2 does not exist") != NULL);
    CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_get_segment_mesh(h, 0, NULL));
    CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_get_segment_mesh(NULL, 0, &sm));
    CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_get_boundaries(h, NULL));
    CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_get_boundaries(NULL, &bd));
    sm.struct_size = 0;
    CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_get_segment_mesh(h, 0, &sm));
    memset(&bd, 0, sizeof bd);
    CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_get_boundaries(h, &bd));

    /* One segment: the whole mesh, no boundary. */
    p.k = 1;
    CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, &p));
    memset(&sm, 0, sizeof sm);
    sm.struct_size = sizeof sm;
    CHECK_STATUS(GCFSEG_OK, gcfseg_get_segment_mesh(h, 0, &sm));
    CHECK(sm.n_vertices == m.nv && sm.n_faces == m.nt);
    memset(&bd, 0, sizeof bd);
    bd.struct_size = sizeof bd;
    CHECK_STATUS(GCFSEG_OK, gcfseg_get_boundaries(h, &bd));
    CHECK(bd.n_curves == 0 && bd.n_points == 0);

    free(fl);
    gcfseg_mesh_free(h);
    mesh_clear(&m);
}

/* ------------------------------------------------------------------------------------------ */
/* Isotropic remeshing and the homogenised Fiedler segmentation                               */
/* ------------------------------------------------------------------------------------------ */

static void test_remeshing(void) {
    section("remeshing: gcfseg_isotropic_remesh, gcfseg_mesh_get_geometry, "
            "gcfseg_fiedler_segment_homogenised");
    mesh_t m = {0};
    make_small_dumbbell(&m);
    gcfseg_mesh *h = new_handle(&m);
    gcfseg_remesh_params rp;
    memset(&rp, 0xA5, sizeof rp);
    CHECK_STATUS(GCFSEG_OK, gcfseg_remesh_params_default_sized(&rp, sizeof rp));
    CHECK(rp.struct_size == sizeof rp && rp.target_edge_length == 0.0 && rp.iterations == 10 &&
          rp.feature_angle_deg == 30.0);
    rp.target_edge_length = 0.25;

    gcfseg_mesh *r = (gcfseg_mesh *)&m; /* must be reset to NULL on failure */
    rp.iterations = 0;
    CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_isotropic_remesh(h, &rp, &r));
    CHECK(r == NULL);
    rp.iterations = 5;
    rp.target_edge_length = -1.0;
    CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_isotropic_remesh(h, &rp, &r));
    rp.target_edge_length = 0.25;
    rp.feature_angle_deg = 200.0;
    CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_isotropic_remesh(h, &rp, &r));
    rp.feature_angle_deg = 30.0;
    rp.struct_size = sizeof rp + 8;
    CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_isotropic_remesh(h, &rp, &r));
    rp.struct_size = sizeof rp;
    rp.target_edge_length = 1e-6;
    CHECK_STATUS(GCFSEG_TOO_LARGE, gcfseg_isotropic_remesh(h, &rp, &r));
    rp.target_edge_length = 0.25;
    CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_isotropic_remesh(h, &rp, NULL));
    CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_isotropic_remesh(NULL, &rp, &r));
    CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_remesh_params_default_sized(NULL, sizeof rp));
    CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_remesh_params_default_sized(&rp, 1));
    CHECK_STATUS(GCFSEG_OK, gcfseg_remesh_params_default_sized(&rp, sizeof rp));
    {   /* The unsized symbol writes the library's sizeof: the same defaults. */
        gcfseg_remesh_params unsized;
        memset(&unsized, 0xff, sizeof unsized);
        CHECK_STATUS(GCFSEG_OK, (gcfseg_remesh_params_default)(&unsized));
        CHECK(unsized.struct_size == sizeof unsized);
        CHECK(unsized.iterations == rp.iterations && unsized.target_edge_length == rp.target_edge_length
              && unsized.feature_angle_deg == rp.feature_angle_deg);
        CHECK_STATUS(GCFSEG_NULL_POINTER, (gcfseg_remesh_params_default)(NULL));
    }
    rp.target_edge_length = 0.25;

    CHECK_STATUS(GCFSEG_OK, gcfseg_isotropic_remesh(h, &rp, &r));
    CHECK(r != NULL);
    if (r) {
        gcfseg_mesh_stats st = {.struct_size = sizeof(gcfseg_mesh_stats)};
        CHECK_STATUS(GCFSEG_OK, gcfseg_mesh_info(r, &st));
        CHECK(st.n_components == 1 && st.n_boundary_edges == 0 && st.n_faces > 0);
        double *pos = xmalloc(3 * st.n_vertices * sizeof(double));
        uint32_t *tri = xmalloc(3 * st.n_faces * sizeof(uint32_t));
        CHECK_STATUS(GCFSEG_BUFFER_TOO_SMALL,
                     gcfseg_mesh_get_geometry(r, pos, 3 * st.n_vertices - 1, tri, 3 * st.n_faces));
        CHECK_STATUS(GCFSEG_OK, gcfseg_mesh_get_geometry(r, NULL, 0, NULL, 0)); /* a no-op */
        CHECK_STATUS(GCFSEG_OK, gcfseg_mesh_get_geometry(r, NULL, 5, NULL, 7));
        CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_mesh_get_geometry(NULL, pos, 3, tri, 3));
        CHECK_STATUS(GCFSEG_OK,
                     gcfseg_mesh_get_geometry(r, pos, 3 * st.n_vertices, tri, 3 * st.n_faces));
        /* Mean edge length near L (each face's three edges, interior edges counted twice). */
        double sum = 0.0;
        for (size_t f = 0; f < st.n_faces; f++) {
            for (int k = 0; k < 3; k++) {
                const double *a = pos + 3 * tri[3 * f + k], *b = pos + 3 * tri[3 * f + (k + 1) % 3];
                sum += sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                            (a[2] - b[2]) * (a[2] - b[2]));
            }
        }
        double mean = sum / (3.0 * (double)st.n_faces);
        CHECK(mean > 0.2 && mean < 0.3);
        /* The remeshed handle is a mesh like any other. */
        gcfseg_fiedler_params p = params_k(2, GCFSEG_WEIGHTS_UNIT, 0);
        CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(r, &p));
        CHECK(segment_count(r) == 2);
        free(pos);
        free(tri);
        gcfseg_mesh_free(r);
    }

    /* The homogenised segmentation labels the caller's own mesh. */
    gcfseg_fiedler_params p = params_k(2, GCFSEG_WEIGHTS_UNIT, 0);
    CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment_homogenised(h, &p, &rp));
    CHECK(segment_count(h) == 2);
    uint32_t *fl = get_labels(h, GCFSEG_FACE, m.nt);
    uint32_t *vl = get_labels(h, GCFSEG_VERTEX, m.nv);
    CHECK(labels_valid(fl, m.nt, 2, NULL) && labels_valid(vl, m.nv, 2, NULL));
    /* The two spheres (z < -2 and z > 2) are in different segments. */
    int split = 1;
    for (size_t v = 0; v < m.nv; v++) {
        double z = m.pos[3 * v + 2];
        if (z < -2.0) split &= vl[v] == vl[0];
        if (z > 2.0) split &= vl[v] != vl[0];
    }
    CHECK(split);
    double *fv = get_fiedler(h, m.nv);
    int finite = 1;
    for (size_t v = 0; v < m.nv; v++) finite &= isfinite(fv[v]);
    CHECK(finite);
    size_t nc = 7;
    CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_component_count(h, &nc));
    CHECK(nc == 0);
    CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment_homogenised(h, NULL, NULL));
    p.weights = GCFSEG_WEIGHTS_GCF;
    CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_fiedler_segment_homogenised(h, &p, &rp));
    p.weights = GCFSEG_WEIGHTS_UNIT;
    rp.iterations = 0;
    CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_fiedler_segment_homogenised(h, &p, &rp));
    CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_fiedler_segment_homogenised(NULL, &p, NULL));
    free(fl);
    free(vl);
    free(fv);
    gcfseg_mesh_free(h);
    mesh_clear(&m);
}

/* ------------------------------------------------------------------------------------------ */
/* The homogenised GCF segmentation, progress and cancel inside the remesher                 */
/* ------------------------------------------------------------------------------------------ */

static void test_homogenised_gcf_and_remesh_progress(void) {
    section("homogenised GCF segmentation (gcfseg_gcf_segment_homogenised), remesh progress");
    mesh_t m = {0};
    make_small_dumbbell(&m);
    gcfseg_mesh *h = new_handle(&m);
    gcfseg_remesh_params rp;
    memset(&rp, 0xA5, sizeof rp);
    /* The header's initialiser macro passes sizeof rp to the sized function. */
    CHECK_STATUS(GCFSEG_OK, gcfseg_remesh_params_default(&rp));
    CHECK(rp.struct_size == sizeof rp && rp.target_edge_length == 0.0 && rp.iterations == 10);
    rp.target_edge_length = 0.25;
    /* Landmarks and a short flow: the boundary is under test here, not the metric. */
    gcfseg_gcf_params p = gcf_params_k(2, GCFSEG_MODE_LANDMARK, 10);
    p.landmarks = 16;

    CHECK_STATUS(GCFSEG_OK, gcfseg_gcf_segment_homogenised(h, &p, &rp));
    CHECK(segment_count(h) == 2);
    uint32_t *fl = get_labels(h, GCFSEG_FACE, m.nt);
    uint32_t *vl = get_labels(h, GCFSEG_VERTEX, m.nv);
    CHECK(labels_valid(fl, m.nt, 2, NULL) && labels_valid(vl, m.nv, 2, NULL));
    int split = 1; /* the spheres (z < -2 and z > 2) in different segments */
    for (size_t v = 0; v < m.nv; v++) {
        double z = m.pos[3 * v + 2];
        if (z < -2.0) split &= vl[v] == vl[0];
        if (z > 2.0) split &= vl[v] != vl[0];
    }
    CHECK(split);
    /* What stays on the handle: the labels (export and refinement work on them), no Fiedler
     * vector or profile (a GCF result), and no metric (that of the remeshed mesh is dropped). */
    double fv[1];
    size_t nc = 0;
    CHECK_STATUS(GCFSEG_NOT_READY, gcfseg_get_fiedler_vector(h, fv, 1));
    CHECK_STATUS(GCFSEG_NOT_READY, gcfseg_fiedler_component_count(h, &nc));
    gcfseg_segment_mesh sm = {.struct_size = sizeof(gcfseg_segment_mesh)};
    CHECK_STATUS(GCFSEG_OK, gcfseg_get_segment_mesh(h, 1, &sm));
    CHECK(sm.n_faces > 0 && sm.n_faces < m.nt);
    gcfseg_fiedler_params gw = params_k(2, GCFSEG_WEIGHTS_GCF, 0);
    CHECK_STATUS(GCFSEG_NOT_READY, gcfseg_fiedler_segment(h, &gw));
    CHECK(segment_count(h) == 2); /* the failed call kept the result */
    gcfseg_fiedler_params unit = params_k(2, GCFSEG_WEIGHTS_UNIT, 0);
    CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_refine(h, 0, &unit));
    CHECK(segment_count(h) == 3);
    /* A metric of the handle's own mesh stays as it was, and GCF weights use it. */
    CHECK_STATUS(GCFSEG_OK, gcfseg_compute_gcf_metric(h, &p));
    CHECK_STATUS(GCFSEG_OK, gcfseg_gcf_segment_homogenised(h, &p, &rp));
    CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, &gw));
    /* NULL remesh: the default target length. */
    CHECK_STATUS(GCFSEG_OK, gcfseg_gcf_segment_homogenised(h, &p, NULL));
    CHECK(segment_count(h) == 2);
    /* k = 0: the automatic count of the remeshed mesh's parts. */
    p.k = 0;
    CHECK_STATUS(GCFSEG_OK, gcfseg_gcf_segment_homogenised(h, &p, &rp));
    CHECK(segment_count(h) >= 2 && segment_count(h) <= 15);
    {
        /* The evidence: the remeshed mesh's one component and its count, at least the
         * segments carried back (a part that reaches no face of this mesh is dropped). */
        gcfseg_gcf_spectrum sp = {.struct_size = sizeof(gcfseg_gcf_spectrum)};
        size_t ncomp = 0;
        CHECK_STATUS(GCFSEG_OK, gcfseg_gcf_component_count(h, &ncomp));
        CHECK(ncomp == 1);
        CHECK_STATUS(GCFSEG_OK, gcfseg_get_gcf_spectrum(h, 0, &sp));
        CHECK(sp.k == 15 && sp.automatic_k >= segment_count(h) && sp.n_vertices > 0);
    }
    p.k = 2;
    CHECK_STATUS(GCFSEG_OK, gcfseg_gcf_segment_homogenised(h, &p, NULL));
    CHECK(segment_count(h) == 2);
    /* Refused before remeshing. */
    p.time_step = -1.0;
    CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_gcf_segment_homogenised(h, &p, &rp));
    p.time_step = 0.01;
    rp.iterations = 0;
    CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_gcf_segment_homogenised(h, &p, &rp));
    rp.iterations = 10;
    CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_gcf_segment_homogenised(NULL, &p, &rp));
    CHECK(segment_count(h) == 2);

    /* Progress inside the remesher: fractions in [0, 1], non-decreasing, its stages. */
    progress_log log;
    memset(&log, 0, sizeof log);
    CHECK_STATUS(GCFSEG_OK, gcfseg_mesh_set_progress(h, progress_cb, &log));
    gcfseg_mesh *r = NULL;
    CHECK_STATUS(GCFSEG_OK, gcfseg_isotropic_remesh(h, &rp, &r));
    CHECK(r != NULL);
    gcfseg_mesh_free(r);
    printf("   remesh progress: %d calls, stages:%.80s...\n", log.calls, log.stages);
    CHECK(log.out_of_range == 0 && log.decreasing == 0 && log.null_stage == 0);
    CHECK(log.first == 0.0f && log.last == 1.0f);
    CHECK(log.calls >= 2 + 5 * 10); /* start and end, then every step of every round */
    CHECK(strstr(log.stages, " remesh remesh-split remesh-collapse remesh-flip remesh-relax "
                             "remesh-project") == log.stages);
    /* ... through the homogenised segmentations, then their own stages. */
    memset(&log, 0, sizeof log);
    CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment_homogenised(h, &unit, &rp));
    CHECK(log.out_of_range == 0 && log.decreasing == 0 && log.last == 1.0f);
    CHECK(strstr(log.stages, "remesh-project") && strstr(log.stages, "transfer labels"));
    memset(&log, 0, sizeof log);
    CHECK_STATUS(GCFSEG_OK, gcfseg_gcf_segment_homogenised(h, &p, &rp));
    CHECK(log.out_of_range == 0 && log.decreasing == 0 && log.last == 1.0f);
    CHECK(strstr(log.stages, "remesh-project") && strstr(log.stages, "gcf-flow") &&
          strstr(log.stages, "transfer labels"));

    /* Cancelled at the first report: CANCELLED, nothing made, the earlier results kept. */
    for (int which = 0; which < 3; which++) {
        memset(&log, 0, sizeof log);
        log.cancel_at = 1;
        gcfseg_status st;
        r = (gcfseg_mesh *)&m; /* must be reset to NULL */
        if (which == 0) st = gcfseg_isotropic_remesh(h, &rp, &r);
        else if (which == 1) st = gcfseg_fiedler_segment_homogenised(h, &unit, &rp);
        else st = gcfseg_gcf_segment_homogenised(h, &p, &rp);
        CHECK_STATUS(GCFSEG_CANCELLED, st);
        CHECK(strstr(errmsg(), "during 'remesh'") != NULL);
        CHECK(log.calls == 1);
        if (which == 0) CHECK(r == NULL);
        CHECK(segment_count(h) == 2);
    }
    /* ... and within a round (report 8: round 1's second step or later). */
    memset(&log, 0, sizeof log);
    log.cancel_at = 8;
    r = NULL;
    CHECK_STATUS(GCFSEG_CANCELLED, gcfseg_isotropic_remesh(h, &rp, &r));
    CHECK(strstr(errmsg(), "during 'remesh-") != NULL && r == NULL && log.calls == 8);
    /* The handle stays usable. */
    CHECK_STATUS(GCFSEG_OK, gcfseg_mesh_set_progress(h, NULL, NULL));
    CHECK_STATUS(GCFSEG_OK, gcfseg_isotropic_remesh(h, &rp, &r));
    CHECK(r != NULL);
    gcfseg_mesh_free(r);
    CHECK_STATUS(GCFSEG_OK, gcfseg_gcf_segment_homogenised(h, &p, &rp));
    CHECK(segment_count(h) == 2);
    free(fl);
    free(vl);
    gcfseg_mesh_free(h);
    mesh_clear(&m);
}

/* gcfseg_compare_segmentations on a 5 x 5-vertex grid (4 x 4 unit squares, 32 faces; square
 * (x, y) holds faces 2 (4 y + x) and 2 (4 y + x) + 1), against values worked out by hand. */
static uint32_t grid_column_label(size_t face, unsigned cut) {
    unsigned x = (unsigned)(face / 2) % 4;
    return x >= cut ? 1u : 0u;
}

static void test_compare_segmentations(void) {
    section("segmentation quality: gcfseg_compare_segmentations");
    mesh_t m = {0};
    add_grid(&m, 5);
    CHECK(m.nt == 32);
    gcfseg_mesh *h = new_handle(&m);
    uint32_t a[32], b[32], one[32], renamed[32];
    for (size_t f = 0; f < 32; f++) {
        a[f] = grid_column_label(f, 1);   /* 8 | 24 faces */
        b[f] = grid_column_label(f, 2);   /* 16 | 16 faces */
        one[f] = 9;                       /* a single segment */
        renamed[f] = b[f] ? 4000000000u : 17u;
    }
    gcfseg_quality q;
    memset(&q, 0xff, sizeof q);
    q.struct_size = sizeof q;

    /* Identical labelings, and the same one under other label values: all zero. */
    CHECK_STATUS(GCFSEG_OK, gcfseg_compare_segmentations(h, b, renamed, 32, &q));
    CHECK(q.struct_size == sizeof q);
    CHECK(q.rand_index_error == 0.0 && q.hamming_distance == 0.0 && q.missing_rate == 0.0 &&
          q.false_alarm_rate == 0.0 && q.gce == 0.0 && q.lce == 0.0 && q.cut_discrepancy == 0.0);
    CHECK(q.n_segments_a == 2 && q.n_segments_b == 2);
    CHECK(q.n_cut_vertices_a == 5 && q.n_cut_vertices_b == 5);
    CHECK(q.average_radius > 0.0);

    /* A split against no split: 1 - RI = (2 C(16,2) + C(32,2) - 4 C(16,2)) / C(32,2) = 256/496;
     * Rm = 1/2 (over-segmented), Rf = 0, GCE = LCE = 0 (one refines the other), no cut to
     * reach: +inf. */
    CHECK_STATUS(GCFSEG_OK, gcfseg_compare_segmentations(h, b, one, 32, &q));
    CHECK(fabs(q.rand_index_error - 256.0 / 496.0) < 1e-12);
    CHECK(fabs(q.missing_rate - 0.5) < 1e-12 && fabs(q.false_alarm_rate) < 1e-12);
    CHECK(fabs(q.hamming_distance - 0.25) < 1e-12);
    CHECK(q.gce == 0.0 && q.lce == 0.0);
    CHECK(isinf(q.cut_discrepancy));

    /* Cuts at x = 1 and x = 2: Rm = Rf = 1/4, every cut vertex 1 from the other cut. GCE:
     * min(8 (1 - 8/24) + 16 (1 - 16/24), 16 (1 - 8/16)) / 32 = min(32/3, 8) / 32 = 1/4. */
    CHECK_STATUS(GCFSEG_OK, gcfseg_compare_segmentations(h, a, b, 32, &q));
    CHECK(fabs(q.missing_rate - 0.25) < 1e-12 && fabs(q.false_alarm_rate - 0.25) < 1e-12);
    CHECK(fabs(q.gce - 0.25) < 1e-12);
    CHECK(q.lce > 0.0 && q.lce <= q.gce);
    CHECK(fabs(q.cut_discrepancy * q.average_radius - 1.0) < 1e-12);

    /* An older caller's shorter struct: only its part is written. */
    {
        struct {
            size_t struct_size;
            double rand_index_error;
        } old = {sizeof old, -1.0};
        CHECK_STATUS(GCFSEG_OK,
                     gcfseg_compare_segmentations(h, a, b, 32, (gcfseg_quality *)(void *)&old));
        CHECK(old.struct_size == sizeof old);
        CHECK(old.rand_index_error > 0.0 && old.rand_index_error < 1.0);
    }

    /* Each rejected input with its own status and message. */
    CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_compare_segmentations(NULL, a, b, 32, &q));
    CHECK(strstr(errmsg(), "mesh") != NULL);
    CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_compare_segmentations(h, NULL, b, 32, &q));
    CHECK(strstr(errmsg(), "labels_a") != NULL);
    CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_compare_segmentations(h, a, NULL, 32, &q));
    CHECK(strstr(errmsg(), "labels_b") != NULL);
    CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_compare_segmentations(h, a, b, 32, NULL));
    CHECK(strstr(errmsg(), "out") != NULL);
    CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_compare_segmentations(h, a, b, 31, &q));
    CHECK(strstr(errmsg(), "32 faces") != NULL);
    q.struct_size = 0;
    CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_compare_segmentations(h, a, b, 32, &q));
    CHECK(strstr(errmsg(), "struct_size") != NULL);

    gcfseg_mesh_free(h);
    mesh_clear(&m);
}

/* k = 0 (automatic) and gcfseg_get_fiedler_peaks, its evidence, on the small dumbbell. */
static void test_automatic_k(void) {
    section("automatic k: k = 0 and gcfseg_get_fiedler_peaks");
    mesh_t m = {0};
    make_small_dumbbell(&m);
    gcfseg_mesh *h = new_handle(&m);
    gcfseg_fiedler_peaks pk = {.struct_size = sizeof(gcfseg_fiedler_peaks)};
    CHECK_STATUS(GCFSEG_NOT_READY, gcfseg_get_fiedler_peaks(h, 0, &pk));

    gcfseg_fiedler_params p = params_k(0, GCFSEG_WEIGHTS_UNIT, 0);
    CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, &p));
    size_t count = segment_count(h);
    CHECK(count >= 2);
    CHECK_STATUS(GCFSEG_OK, gcfseg_get_fiedler_peaks(h, 0, &pk));
    CHECK(pk.struct_size == sizeof pk);
    CHECK(pk.automatic_k == count);
    CHECK(pk.peak_rule_k >= 1 && pk.n_peaks >= pk.peak_rule_k - 1);
    CHECK(pk.floor_ratio == 1.0 && pk.gap_ratio == 2.0 && pk.level > 0.0);

    uint32_t *pos = xmalloc(pk.n_peaks * sizeof(uint32_t));
    double *prom = xmalloc(pk.n_peaks * sizeof(double));
    pk.positions = pos;
    pk.prominences = prom;
    pk.capacity = pk.n_peaks - 1;
    CHECK_STATUS(GCFSEG_BUFFER_TOO_SMALL, gcfseg_get_fiedler_peaks(h, 0, &pk));
    pk.capacity = pk.n_peaks;
    CHECK_STATUS(GCFSEG_OK, gcfseg_get_fiedler_peaks(h, 0, &pk));
    for (size_t i = 0; i < pk.n_peaks; i++) {
        CHECK(pos[i] < m.nv);
        if (i > 0) CHECK(prom[i] <= prom[i - 1]);
        /* The peak rule: the necks stand above the floor, and a gap of at least gap_ratio
         * follows the last one. */
        if (i + 1 < pk.peak_rule_k) CHECK(prom[i] >= pk.floor_ratio * pk.level);
        if (i + 1 == pk.peak_rule_k && i > 0) CHECK(prom[i - 1] >= pk.gap_ratio * prom[i]);
    }
    /* The same peaks after a given k, and no automatic count. */
    p.k = 2;
    CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, &p));
    gcfseg_fiedler_peaks again = pk;
    CHECK_STATUS(GCFSEG_OK, gcfseg_get_fiedler_peaks(h, 0, &again));
    CHECK(again.automatic_k == 0 && again.peak_rule_k == pk.peak_rule_k);
    CHECK(again.n_peaks == pk.n_peaks);

    CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_get_fiedler_peaks(h, 0, NULL));
    CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_get_fiedler_peaks(NULL, 0, &pk));
    CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_get_fiedler_peaks(h, 1, &pk));
    CHECK(strstr(errmsg(), "component 1") != NULL);
    pk.struct_size = 0;
    CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_get_fiedler_peaks(h, 0, &pk));
    free(pos);
    free(prom);
    gcfseg_mesh_free(h);
    mesh_clear(&m);
}

/* ---- GCF automatic k ----------------------------------------------------------------- */

/* logit of an eigenvalue clamped to [eps, 1 - eps], as gcfseg_gcf_spectrum documents. */
static double clamped_logit(double x, double eps) {
    if (x < eps) x = eps;
    if (x > 1.0 - eps) x = 1.0 - eps;
    return log(x / (1.0 - x));
}

/* k = 0 with the GCF method, and gcfseg_get_gcf_spectrum / gcfseg_gcf_component_count, its
 * evidence, on the small dumbbell (landmark metric, a short flow). */
static void test_gcf_automatic_k(void) {
    section("GCF automatic k: k = 0, gcfseg_gcf_component_count, gcfseg_get_gcf_spectrum");
    mesh_t m = {0};
    make_small_dumbbell(&m);
    gcfseg_mesh *h = new_handle(&m);
    gcfseg_gcf_spectrum sp = {.struct_size = sizeof(gcfseg_gcf_spectrum)};
    size_t nc = 12345;
    CHECK_STATUS(GCFSEG_NOT_READY, gcfseg_gcf_component_count(h, &nc));
    CHECK(nc == 12345);
    CHECK_STATUS(GCFSEG_NOT_READY, gcfseg_get_gcf_spectrum(h, 0, &sp));
    CHECK(strstr(errmsg(), "gcfseg_gcf_segment") != NULL);

    gcfseg_gcf_params p = gcf_params_k(0, GCFSEG_MODE_LANDMARK, 30);
    p.landmarks = 24;
    CHECK_STATUS(GCFSEG_OK, gcfseg_gcf_segment(h, &p));
    CHECK_STATUS(GCFSEG_OK, gcfseg_gcf_component_count(h, &nc));
    CHECK(nc == 1);
    CHECK_STATUS(GCFSEG_OK, gcfseg_get_gcf_spectrum(h, 0, &sp)); /* scalars only */
    CHECK(sp.struct_size == sizeof sp);
    CHECK(sp.n_vertices == m.nv);
    CHECK(sp.max_k == 10 && sp.epsilon == 0.01);
    CHECK(sp.n_eigenvalues == sp.max_k + 1);
    /* The minima rule's parts: the two spheres and the neck between the creases where it meets
     * them (a tube seven of its radii long protrudes like a limb), of the 15 clusters, on this
     * coarse mesh perhaps also the tube's last ring before a sphere (one face wide, it
     * protrudes more than the rule's bound); the spectrum's eigengap sees the two spheres. */
    CHECK(sp.automatic_k >= 3 && sp.automatic_k <= 4 && sp.k == 15 && sp.eigengap_k == 2);
    CHECK(segment_count(h) == sp.automatic_k);
    uint32_t *vl = get_labels(h, GCFSEG_VERTEX, m.nv);
    uint32_t *fl = get_labels(h, GCFSEG_FACE, m.nt);
    check_dumbbell_parts(&m, vl, fl, 1.1);
    free(vl);
    free(fl);

    double *ev = xmalloc(sp.n_eigenvalues * sizeof(double));
    double *gaps = xmalloc(sp.n_eigenvalues * sizeof(double));
    sp.eigenvalues = ev;
    sp.gaps = NULL;
    sp.capacity = sp.n_eigenvalues - 1;
    CHECK_STATUS(GCFSEG_BUFFER_TOO_SMALL, gcfseg_get_gcf_spectrum(h, 0, &sp));
    CHECK(strstr(errmsg(), "spectrum.capacity") != NULL);
    CHECK(sp.n_eigenvalues == sp.max_k + 1); /* the scalars were written */
    sp.capacity = sp.n_eigenvalues;
    sp.gaps = gaps;
    CHECK_STATUS(GCFSEG_OK, gcfseg_get_gcf_spectrum(h, 0, &sp));
    /* The rule, recomputed from the eigenvalues: non-increasing, the first about 1, each gap
     * the difference of clamped logits, eigengap_k the first largest gap among 2..max_k. */
    size_t best = 2;
    for (size_t i = 0; i < sp.n_eigenvalues; i++) {
        if (i > 0) CHECK(ev[i] <= ev[i - 1] + 1e-12);
        double next = i + 1 < sp.n_eigenvalues ? ev[i + 1] : 0.0;
        double g = clamped_logit(ev[i], sp.epsilon) - clamped_logit(next, sp.epsilon);
        CHECK(fabs(gaps[i] - g) < 1e-12);
        if (i + 1 >= 2 && i + 1 <= sp.max_k && gaps[i] > gaps[best - 1]) best = i + 1;
    }
    CHECK(fabs(ev[0] - 1.0) < 0.05);
    CHECK(best == sp.eigengap_k);

    /* A given k keeps the same spectrum; it reports the k used and no automatic count. */
    p.k = 3;
    CHECK_STATUS(GCFSEG_OK, gcfseg_gcf_segment(h, &p));
    double *ev3 = xmalloc(sp.n_eigenvalues * sizeof(double));
    gcfseg_gcf_spectrum again = sp;
    again.eigenvalues = ev3;
    again.gaps = NULL;
    CHECK_STATUS(GCFSEG_OK, gcfseg_get_gcf_spectrum(h, 0, &again));
    CHECK(again.automatic_k == 0 && again.k == 3 && segment_count(h) == 3);
    CHECK(again.eigengap_k == sp.eigengap_k);
    CHECK(memcmp(ev, ev3, sp.n_eigenvalues * sizeof(double)) == 0);
    free(ev3);

    /* Misuse, each with its own status. */
    CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_get_gcf_spectrum(h, 0, NULL));
    CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_get_gcf_spectrum(NULL, 0, &sp));
    CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_gcf_component_count(h, NULL));
    CHECK_STATUS(GCFSEG_NULL_POINTER, gcfseg_gcf_component_count(NULL, &nc));
    CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_get_gcf_spectrum(h, 1, &sp));
    CHECK(strstr(errmsg(), "component 1 does not exist") != NULL);
    gcfseg_gcf_spectrum zero = sp;
    zero.struct_size = 0;
    CHECK_STATUS(GCFSEG_INVALID_ARGUMENT, gcfseg_get_gcf_spectrum(h, 0, &zero));
    /* After a Fiedler segmentation (or a refinement) the GCF evidence is gone: NOT_READY. */
    gcfseg_fiedler_params fp = params_k(2, GCFSEG_WEIGHTS_UNIT, 0);
    CHECK_STATUS(GCFSEG_OK, gcfseg_fiedler_segment(h, &fp));
    CHECK_STATUS(GCFSEG_NOT_READY, gcfseg_get_gcf_spectrum(h, 0, &sp));
    CHECK(strstr(errmsg(), "not made by gcfseg_gcf_segment") != NULL);
    CHECK_STATUS(GCFSEG_NOT_READY, gcfseg_gcf_component_count(h, &nc));
    free(ev);
    free(gaps);
    gcfseg_mesh_free(h);
    mesh_clear(&m);
}

int main(void) {
    setvbuf(stdout, NULL, _IOLBF, 0);
    test_versions_and_strings();
    test_last_error();
    test_mesh_new();
    test_mesh_info();
    test_params();
    test_not_ready();
    test_segment_arguments();
    test_dumbbell(0, NULL, NULL);
    test_dumbbell(1, NULL, NULL);
    test_float_mesh();
    test_split_connected();
    test_components();
    test_progress();
    test_memory_limit();
    test_numerical_failure();
    test_determinism_and_threads();
    test_gcf();
    test_compare_segmentations();
    test_automatic_k();
    test_gcf_automatic_k();
    test_segment_export();
    test_remeshing();
    test_homogenised_gcf_and_remesh_progress();

    section("every status code was returned");
    for (int s = GCFSEG_OK; s < GCFSEG_INTERNAL_ERROR; s++) {
        if (!CHECK(g_seen[s])) printf("    status never returned: %s\n", status_name(s));
    }
    /* GCFSEG_INTERNAL_ERROR: only a caught panic returns it; covered by the Rust tests. */

    printf("%d passed, %d failed\n", g_passed, g_failed);
    return g_failed == 0 ? 0 : 1;
}
