/*
 * The hostile-input catalogue of the gcfseg C API: a table of cases, each a misuse
 * or an odd mesh with its expected outcome — a specific status and a fragment of the message,
 * or a documented result (labels, counts, untouched buffers). The library must never crash,
 * abort, read or write out of bounds (tests/run_c_tests.sh runs this natively, under
 * AddressSanitizer + UBSan, and without its heavy cases under valgrind memcheck), and must say
 * what went wrong. The README's "Hostile input" table lists the cases.
 *
 * Usage: test_hostile [--light] [SUBSTRING] (--light skips the cases marked HEAVY; SUBSTRING
 * runs the cases whose name contains it). Output: one line per case ("ok" or "FAIL" with what
 * differed, and its time), then "N cases ran, M ended as expected". Exit status 0 only when
 * M == N.
 *
 * Counts that overflow are passed with tiny buffers: the library must refuse them before
 * reading (under valgrind a read would be reported). Buffers are otherwise as long as stated:
 * passing a length longer than the buffer is the caller's bug and cannot be detected.
 */
#define _POSIX_C_SOURCE 200809L

#include "gcfseg.h"

#include <float.h>
#include <limits.h>
#include <math.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* ------------------------------------------------------------------------------------------ */
/* Case machinery                                                                             */
/* ------------------------------------------------------------------------------------------ */

static char g_detail[2048];

static void why(const char *fmt, ...) {
    size_t used = strlen(g_detail);
    if (used + 4 >= sizeof g_detail) return;
    if (used) {
        strcat(g_detail, "; ");
        used += 2;
    }
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(g_detail + used, sizeof g_detail - used, fmt, ap);
    va_end(ap);
}

static const char *status_name(int s) {
    static const char *names[] = {"OK", "NULL_POINTER", "INVALID_MESH", "INVALID_ARGUMENT",
                                  "NOT_READY", "BUFFER_TOO_SMALL", "TOO_LARGE",
                                  "NUMERICAL_FAILURE", "CANCELLED", "BUSY", "INTERNAL_ERROR"};
    return s >= 0 && s <= 10 ? names[s] : "(not a status)";
}

static char g_message[1024];

/* The call's status must be `expected`; the message must contain `needle` (when not NULL),
 * be non-empty after a failure and empty after a success. */
static int expect_impl(int line, const char *call, int got, int expected, const char *needle) {
    gcfseg_last_error_message(g_message, sizeof g_message);
    if (got != expected) {
        why("line %d: %s returned %s, expected %s (message \"%s\")", line, call, status_name(got),
            status_name(expected), g_message);
        return 0;
    }
    if (expected != GCFSEG_OK && g_message[0] == '\0') {
        why("line %d: %s: %s without a message", line, call, status_name(got));
        return 0;
    }
    if (expected == GCFSEG_OK && g_message[0] != '\0') {
        why("line %d: %s: OK but the message is \"%s\"", line, call, g_message);
        return 0;
    }
    if (needle && !strstr(g_message, needle)) {
        why("line %d: %s: message \"%s\" does not contain \"%s\"", line, call, g_message, needle);
        return 0;
    }
    return 1;
}

#define EXPECT(expected, needle, call)                                                     \
    do {                                                                                   \
        if (!expect_impl(__LINE__, #call, (int)(call), (int)(expected), needle)) return 0; \
    } while (0)
#define REQUIRE(cond)                                        \
    do {                                                     \
        if (!(cond)) {                                       \
            why("line %d: %s does not hold", __LINE__, #cond); \
            return 0;                                        \
        }                                                    \
    } while (0)

/* ------------------------------------------------------------------------------------------ */
/* Meshes                                                                                     */
/* ------------------------------------------------------------------------------------------ */

typedef struct {
    double *pos;
    uint32_t *tri;
    size_t nv, nt, cap_v, cap_t;
} mesh_t;

static void *xrealloc(void *p, size_t n) {
    void *q = realloc(p, n ? n : 1);
    if (!q) {
        fprintf(stderr, "out of memory\n");
        exit(2);
    }
    return q;
}

static uint32_t vtx(mesh_t *m, double x, double y, double z) {
    if (m->nv == m->cap_v) {
        m->cap_v = m->cap_v ? 2 * m->cap_v : 64;
        m->pos = xrealloc(m->pos, 3 * m->cap_v * sizeof(double));
    }
    m->pos[3 * m->nv] = x;
    m->pos[3 * m->nv + 1] = y;
    m->pos[3 * m->nv + 2] = z;
    return (uint32_t)m->nv++;
}

static void tri(mesh_t *m, uint32_t a, uint32_t b, uint32_t c) {
    if (m->nt == m->cap_t) {
        m->cap_t = m->cap_t ? 2 * m->cap_t : 64;
        m->tri = xrealloc(m->tri, 3 * m->cap_t * sizeof(uint32_t));
    }
    m->tri[3 * m->nt] = a;
    m->tri[3 * m->nt + 1] = b;
    m->tri[3 * m->nt + 2] = c;
    m->nt++;
}

static void mesh_clear(mesh_t *m) {
    free(m->pos);
    free(m->tri);
    memset(m, 0, sizeof *m);
}

static void add_tet(mesh_t *m, double ox, double oy, double oz) {
    uint32_t b = (uint32_t)m->nv;
    vtx(m, ox, oy, oz);
    vtx(m, ox + 1, oy, oz);
    vtx(m, ox, oy + 1, oz);
    vtx(m, ox, oy, oz + 1);
    tri(m, b, b + 2, b + 1);
    tri(m, b, b + 1, b + 3);
    tri(m, b, b + 3, b + 2);
    tri(m, b + 1, b + 2, b + 3);
}

/* A closed UV ellipsoid: `rings` rings of `segs` vertices and two poles, radii (1, 1, rz). */
static void add_sphere(mesh_t *m, unsigned rings, unsigned segs, double rz, double ox) {
    uint32_t b = (uint32_t)m->nv;
    vtx(m, ox, 0, -rz);
    for (unsigned r = 0; r < rings; r++) {
        double phi = M_PI * (r + 1) / (rings + 1);
        for (unsigned s = 0; s < segs; s++) {
            double th = 2 * M_PI * s / segs;
            vtx(m, ox + sin(phi) * cos(th), sin(phi) * sin(th), -rz * cos(phi));
        }
    }
    uint32_t top = vtx(m, ox, 0, rz);
#define RING(r, s) (b + 1 + (r) * segs + (s) % segs)
    for (unsigned s = 0; s < segs; s++) {
        tri(m, b, RING(0, s + 1), RING(0, s));
        tri(m, top, RING(rings - 1, s), RING(rings - 1, s + 1));
    }
    for (unsigned r = 0; r + 1 < rings; r++) {
        for (unsigned s = 0; s < segs; s++) {
            tri(m, RING(r, s), RING(r, s + 1), RING(r + 1, s + 1));
            tri(m, RING(r, s), RING(r + 1, s + 1), RING(r + 1, s));
        }
    }
#undef RING
}

/* An open nx x ny grid in the plane z = 0. */
static void add_grid(mesh_t *m, unsigned nx, unsigned ny) {
    uint32_t b = (uint32_t)m->nv;
    for (unsigned j = 0; j < ny; j++)
        for (unsigned i = 0; i < nx; i++) vtx(m, i, j, 0);
    for (unsigned j = 0; j + 1 < ny; j++)
        for (unsigned i = 0; i + 1 < nx; i++) {
            uint32_t a = b + j * nx + i;
            tri(m, a, a + 1, a + nx + 1);
            tri(m, a, a + nx + 1, a + nx);
        }
}

/* An elongated ellipsoid (122 vertices: the dense solver) that takes k = 3 easily. */
static void make_capsule(mesh_t *m) { add_sphere(m, 10, 12, 4.0, 0.0); }
/* 578 vertices: the sparse (Cholesky + Lanczos) solver. */
static void make_big(mesh_t *m) { add_sphere(m, 24, 24, 3.0, 0.0); }

static gcfseg_mesh *mk(const mesh_t *m) {
    gcfseg_mesh *h = NULL;
    int s = gcfseg_mesh_new(m->pos, m->nv, m->tri, m->nt, &h);
    if (s != GCFSEG_OK) {
        char msg[512];
        gcfseg_last_error_message(msg, sizeof msg);
        why("gcfseg_mesh_new: %s (%s)", status_name(s), msg);
        return NULL;
    }
    return h;
}

static gcfseg_fiedler_params params_k(uint32_t k) {
    gcfseg_fiedler_params p;
    memset(&p, 0xA5, sizeof p);
    gcfseg_fiedler_params_default(&p);
    p.k = k;
    return p;
}

static size_t count_of(const gcfseg_mesh *h) {
    size_t n = 0;
    if (gcfseg_segment_count(h, &n) != GCFSEG_OK) return (size_t)-1;
    return n;
}

/*
 * The documented result of a successful segmentation: `count` segments; face labels in
 * [0, count); vertex labels in [0, count) on referenced vertices and GCFSEG_NO_LABEL exactly
 * on unreferenced ones; the Fiedler vector finite exactly on referenced vertices.
 * `want_count` 0: any count. Returns the count, or 0 on a violation.
 */
/* After gcfseg_gcf_segment: no Fiedler vector (NOT_READY), labels checked as usual. */
static int g_gcf_result;

static size_t check_result(const gcfseg_mesh *h, const mesh_t *m, size_t want_count) {
    size_t count = count_of(h);
    if (count == (size_t)-1 || count == 0) {
        why("segment count %zu", count);
        return 0;
    }
    if (want_count && count != want_count) {
        why("%zu segments, expected %zu", count, want_count);
        return 0;
    }
    unsigned char *refd = calloc(m->nv ? m->nv : 1, 1);
    uint32_t *vl = malloc((m->nv + 1) * sizeof *vl);
    uint32_t *fl = malloc((m->nt + 1) * sizeof *fl);
    double *fv = malloc((m->nv + 1) * sizeof *fv);
    size_t ok = count;
    for (size_t i = 0; i < 3 * m->nt; i++) refd[m->tri[i]] = 1;
    int fiedler_status = (int)gcfseg_get_fiedler_vector(h, fv, m->nv);
    if (gcfseg_get_labels(h, GCFSEG_VERTEX, vl, m->nv) != GCFSEG_OK ||
        gcfseg_get_labels(h, GCFSEG_FACE, fl, m->nt) != GCFSEG_OK ||
        fiedler_status != (g_gcf_result ? GCFSEG_NOT_READY : GCFSEG_OK)) {
        why("a getter failed after a successful segmentation (Fiedler vector: %s)",
            status_name(fiedler_status));
        ok = 0;
    }
    if (g_gcf_result) /* no Fiedler values to check */
        for (size_t v = 0; v < m->nv; v++) fv[v] = refd[v] ? 0.0 : NAN;
    for (size_t v = 0; ok && v < m->nv; v++) {
        if (refd[v] ? vl[v] >= count : vl[v] != GCFSEG_NO_LABEL) {
            why("vertex %zu (referenced: %d) has label %u of %zu", v, refd[v], vl[v], count);
            ok = 0;
        } else if (refd[v] ? !isfinite(fv[v]) : !isnan(fv[v])) {
            why("vertex %zu (referenced: %d) has Fiedler value %g", v, refd[v], fv[v]);
            ok = 0;
        }
    }
    for (size_t f = 0; ok && f < m->nt; f++) {
        if (fl[f] >= count) {
            why("face %zu has label %u of %zu", f, fl[f], count);
            ok = 0;
        }
    }
    free(refd);
    free(vl);
    free(fl);
    free(fv);
    return ok;
}

/* Segments a mesh with `p` and checks the documented result. */
static size_t segment_and_check(const mesh_t *m, const gcfseg_fiedler_params *p,
                                size_t want_count) {
    gcfseg_mesh *h = mk(m);
    if (!h) return 0;
    size_t r = 0;
    if (expect_impl(__LINE__, "gcfseg_fiedler_segment", (int)gcfseg_fiedler_segment(h, p),
                    GCFSEG_OK, NULL)) {
        r = check_result(h, m, want_count);
    }
    gcfseg_mesh_free(h);
    return r;
}

/* The face labels of `m` segmented with `p` on a fresh handle (NULL on failure; free it). */
static uint32_t *face_labels(const mesh_t *m, const gcfseg_fiedler_params *p) {
    gcfseg_mesh *h = mk(m);
    uint32_t *fl = malloc((m->nt ? m->nt : 1) * sizeof *fl);
    if (!h || gcfseg_fiedler_segment(h, p) != GCFSEG_OK ||
        gcfseg_get_labels(h, GCFSEG_FACE, fl, m->nt) != GCFSEG_OK) {
        free(fl);
        fl = NULL;
    }
    gcfseg_mesh_free(h);
    return fl;
}

static size_t needed_from_message(const char *key) {
    const char *p = strstr(g_message, key);
    size_t n = 0;
    if (!p || sscanf(p + strlen(key), "%zu", &n) != 1) return 0;
    return n;
}

/* ------------------------------------------------------------------------------------------ */
/* Cases: gcfseg_mesh_new                                                                     */
/* ------------------------------------------------------------------------------------------ */

static const double k_tet_pos[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
static const uint32_t k_tet_tri[12] = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};

/* gcfseg_mesh_new refusals, one row each: the tetrahedron above with one change (a NULL array,
 * a count, a patched coordinate or index), the status and message fragment expected, and *out
 * NULL afterwards (it starts non-NULL). Counts that overflow come with the 15-entry buffers: the
 * library must refuse them before reading. */
enum { TET, NONE }; /* an array: the (patched) tetrahedron's, or NULL */
enum { NO_PATCH = -1 };

typedef struct {
    const char *name;
    const char *expected;  /* what the case shows, for the report */
    int float_coords;      /* gcfseg_mesh_new_float instead of gcfseg_mesh_new */
    int positions;         /* TET or NONE */
    size_t n_vertices;
    int triangles;         /* TET or NONE */
    size_t n_triangles;
    int null_out;          /* out = NULL */
    int patch_coordinate;  /* index into 15 coordinates (the last three: an unreferenced vertex, 0) */
    double coordinate;
    int patch_index;       /* index into the 12 corner indices */
    uint32_t index;
    int status;
    const char *needle;
} mesh_new_row;

static const mesh_new_row k_mesh_new_rows[] = {
    {"null_positions_with_count", "NULL_POINTER naming positions and its length", 0, NONE, 4, TET,
     4, 0, NO_PATCH, 0, NO_PATCH, 0, GCFSEG_NULL_POINTER, "positions is NULL but its length is 12"},
    {"null_triangles_with_count", "NULL_POINTER naming triangles", 0, TET, 4, NONE, 4, 0,
     NO_PATCH, 0, NO_PATCH, 0, GCFSEG_NULL_POINTER, "triangles is NULL"},
    {"null_float_positions", "NULL_POINTER (float entry point)", 1, NONE, 4, TET, 4, 0, NO_PATCH,
     0, NO_PATCH, 0, GCFSEG_NULL_POINTER, "positions"},
    {"null_out", "NULL_POINTER naming out", 0, TET, 4, TET, 4, 1, NO_PATCH, 0, NO_PATCH, 0,
     GCFSEG_NULL_POINTER, "out is NULL"},
    {"zero_vertices", "INVALID_MESH: no vertices", 0, TET, 0, TET, 4, 0, NO_PATCH, 0, NO_PATCH, 0,
     GCFSEG_INVALID_MESH, "no vertices"},
    {"zero_triangles", "INVALID_MESH: no triangles", 0, TET, 4, TET, 0, 0, NO_PATCH, 0, NO_PATCH,
     0, GCFSEG_INVALID_MESH, "no triangles"},
    {"zero_counts_null_arrays", "INVALID_MESH: no vertices", 0, NONE, 0, NONE, 0, 0, NO_PATCH, 0,
     NO_PATCH, 0, GCFSEG_INVALID_MESH, "no vertices"},
    {"n_vertices_times_3_overflows", "INVALID_ARGUMENT before reading, *out = NULL", 0, TET,
     SIZE_MAX / 3 + 1, TET, 4, 0, NO_PATCH, 0, NO_PATCH, 0, GCFSEG_INVALID_ARGUMENT,
     "3 * n_vertices overflows"},
    {"n_triangles_times_3_overflows", "INVALID_ARGUMENT before reading", 0, TET, 4, TET,
     SIZE_MAX / 3 + 2, 0, NO_PATCH, 0, NO_PATCH, 0, GCFSEG_INVALID_ARGUMENT,
     "3 * n_triangles overflows"},
    /* 3 n fits in size_t, 3 n * sizeof(double) does not: a count overflow too (checked before
     * the 32-bit limit below, which it also exceeds). */
    {"coordinate_bytes_overflow", "INVALID_ARGUMENT before reading: byte size overflows", 0, TET,
     SIZE_MAX / 3, TET, 4, 0, NO_PATCH, 0, NO_PATCH, 0, GCFSEG_INVALID_ARGUMENT,
     "positions: length 18446744073709551615 overflows the address space"},
    {"float_coordinate_bytes_overflow", "INVALID_ARGUMENT before reading (float entry point)", 1,
     TET, SIZE_MAX / 8, TET, 4, 0, NO_PATCH, 0, NO_PATCH, 0, GCFSEG_INVALID_ARGUMENT,
     "positions: length"},
    {"index_bytes_overflow", "INVALID_ARGUMENT before reading: byte size overflows", 0, TET, 4,
     TET, SIZE_MAX / 6, 0, NO_PATCH, 0, NO_PATCH, 0, GCFSEG_INVALID_ARGUMENT,
     "triangles: length"},
    /* Regression: the vertex count was checked only after copying the coordinates (2^32
     * vertices are 100 GB of them). */
    {"vertex_count_beyond_32_bits", "TOO_LARGE before reading (regression)", 0, TET,
     (size_t)1 << 32, TET, 4, 0, NO_PATCH, 0, NO_PATCH, 0, GCFSEG_TOO_LARGE,
     "indices are 32-bit"},
    {"vertex_count_uint32_max", "TOO_LARGE before reading", 0, TET, UINT32_MAX, TET, 4, 0,
     NO_PATCH, 0, NO_PATCH, 0, GCFSEG_TOO_LARGE, "indices are 32-bit"},
    {"triangle_count_beyond_32_bit_corners", "TOO_LARGE before reading", 0, TET, 4, TET,
     (size_t)UINT32_MAX / 3 + 1, 0, NO_PATCH, 0, NO_PATCH, 0, GCFSEG_TOO_LARGE,
     "corner ids are 32-bit"},
    {"index_out_of_range", "INVALID_MESH naming triangle, vertex and count", 0, TET, 4, TET, 4, 0,
     NO_PATCH, 0, 7, 4, GCFSEG_INVALID_MESH,
     "triangle 2 references vertex 4 but there are 4 vertices"},
    {"index_uint32_max", "INVALID_MESH", 0, TET, 4, TET, 4, 0, NO_PATCH, 0, 11, UINT32_MAX,
     GCFSEG_INVALID_MESH, "references vertex 4294967295"},
    /* n_vertices smaller than the indices used: the last vertex is "out of range". */
    {"vertex_count_too_small", "INVALID_MESH", 0, TET, 3, TET, 4, 0, NO_PATCH, 0, NO_PATCH, 0,
     GCFSEG_INVALID_MESH, "but there are 3 vertices"},
    {"nan_coordinate", "INVALID_MESH naming the vertex", 0, TET, 4, TET, 4, 0, 7, NAN, NO_PATCH,
     0, GCFSEG_INVALID_MESH, "vertex 2 has a non-finite coordinate"},
    {"infinite_coordinate", "INVALID_MESH naming the vertex", 0, TET, 4, TET, 4, 0, 0, -INFINITY,
     NO_PATCH, 0, GCFSEG_INVALID_MESH, "vertex 0 has a non-finite coordinate"},
    {"infinite_float_coordinate", "INVALID_MESH (float entry point)", 1, TET, 4, TET, 4, 0, 11,
     INFINITY, NO_PATCH, 0, GCFSEG_INVALID_MESH, "vertex 3 has a non-finite coordinate"},
    /* Unreferenced vertices are validated too: a NaN anywhere in the array is refused. */
    {"nan_in_unreferenced_vertex", "INVALID_MESH: every vertex is validated", 0, TET, 5, TET, 4,
     0, 13, NAN, NO_PATCH, 0, GCFSEG_INVALID_MESH, "vertex 4 has a non-finite"},
};

static int mesh_new_refused(const mesh_new_row *r) {
    double pos[15] = {0};
    float posf[15];
    uint32_t tri[12];
    memcpy(pos, k_tet_pos, sizeof k_tet_pos);
    memcpy(tri, k_tet_tri, sizeof tri);
    if (r->patch_coordinate != NO_PATCH) pos[r->patch_coordinate] = r->coordinate;
    if (r->patch_index != NO_PATCH) tri[r->patch_index] = r->index;
    for (int i = 0; i < 15; i++) posf[i] = (float)pos[i];
    const uint32_t *t = r->triangles == TET ? tri : NULL;
    gcfseg_mesh *h = (gcfseg_mesh *)(uintptr_t)1;
    gcfseg_mesh **out = r->null_out ? NULL : &h;
    int got = r->float_coords
                  ? gcfseg_mesh_new_float(r->positions == TET ? posf : NULL, r->n_vertices, t,
                                          r->n_triangles, out)
                  : gcfseg_mesh_new(r->positions == TET ? pos : NULL, r->n_vertices, t,
                                    r->n_triangles, out);
    if (!expect_impl(__LINE__, r->float_coords ? "gcfseg_mesh_new_float" : "gcfseg_mesh_new", got,
                     r->status, r->needle))
        return 0;
    REQUIRE(r->null_out || h == NULL);
    return 1;
}

/* ------------------------------------------------------------------------------------------ */
/* Cases: odd geometry and topology (accepted, with a documented result)                      */
/* ------------------------------------------------------------------------------------------ */

static int scaled_capsule(double scale, uint32_t weights, int expected, const char *needle,
                          int same_labels) {
    mesh_t m = {0}, ref = {0};
    make_capsule(&m);
    make_capsule(&ref);
    for (size_t i = 0; i < 3 * m.nv; i++) m.pos[i] *= scale;
    gcfseg_fiedler_params p = params_k(3);
    p.weights = weights;
    gcfseg_mesh *h = mk(&m);
    int ok = h != NULL;
    if (ok) ok = expect_impl(__LINE__, "segment", (int)gcfseg_fiedler_segment(h, &p), expected, needle);
    if (ok && expected == GCFSEG_OK) ok = check_result(h, &m, 3) != 0;
    if (ok && same_labels) {
        /* the unit Laplacian ignores geometry except for the sign/axis choice: same labels */
        gcfseg_mesh *r = mk(&ref);
        uint32_t *a = malloc(m.nt * sizeof *a), *b = malloc(m.nt * sizeof *b);
        ok = r && gcfseg_fiedler_segment(r, &p) == GCFSEG_OK &&
             gcfseg_get_labels(h, GCFSEG_FACE, a, m.nt) == GCFSEG_OK &&
             gcfseg_get_labels(r, GCFSEG_FACE, b, m.nt) == GCFSEG_OK &&
             memcmp(a, b, m.nt * sizeof *a) == 0;
        if (!ok) why("labels differ from the unscaled mesh's");
        free(a);
        free(b);
        gcfseg_mesh_free(r);
    }
    gcfseg_mesh_free(h);
    mesh_clear(&m);
    mesh_clear(&ref);
    return ok;
}

static int huge_coordinates_unit_weights(void) {
    return scaled_capsule(1e300, GCFSEG_WEIGHTS_UNIT, GCFSEG_OK, NULL, 1);
}

static int huge_coordinates_cotangent(void) {
    return scaled_capsule(1e300, GCFSEG_WEIGHTS_COTANGENT, GCFSEG_NUMERICAL_FAILURE,
                          "cotangent weights overflowed", 0);
}

static int denormal_coordinates_unit(void) {
    return scaled_capsule(1e-310, GCFSEG_WEIGHTS_UNIT, GCFSEG_OK, NULL, 1);
}

/* Faces keep their shape at any scale: cotangents on each face's own scale; the
 * masses, whose areas underflow to zero, regularised to equal ones. */
static int denormal_coordinates_cotangent(void) {
    return scaled_capsule(1e-310, GCFSEG_WEIGHTS_COTANGENT, GCFSEG_OK, NULL, 0);
}

/* Regression (fuzz, seed 1 iteration 5754): a symmetric component (repeated λ2) at 1e300
 * got a NaN Fiedler vector with GCFSEG_OK: the principal axis overflowed. */
static int huge_symmetric_tet(void) {
    mesh_t m = {0};
    add_tet(&m, 0, 0, 0);
    for (size_t i = 0; i < 3 * m.nv; i++) m.pos[i] *= 1.7e300;
    gcfseg_fiedler_params p = params_k(1);
    int ok = segment_and_check(&m, &p, 1) != 0;
    mesh_clear(&m);
    return ok;
}

static int mesh_info_of(const mesh_t *m, gcfseg_mesh_stats *st) {
    gcfseg_mesh *h = mk(m);
    if (!h) return 0;
    memset(st, 0, sizeof *st);
    st->struct_size = sizeof *st;
    int ok = expect_impl(__LINE__, "gcfseg_mesh_info", (int)gcfseg_mesh_info(h, st), GCFSEG_OK, NULL);
    gcfseg_mesh_free(h);
    return ok;
}

static int huge_coordinates_info(void) {
    mesh_t m = {0};
    make_capsule(&m);
    for (size_t i = 0; i < 3 * m.nv; i++) m.pos[i] *= 1e300;
    gcfseg_mesh_stats st;
    int ok = mesh_info_of(&m, &st);
    /* the area overflows (documented: +inf), the diagonal is finite */
    if (ok && !(isinf(st.surface_area) && isfinite(st.bbox_diagonal) && st.n_components == 1)) {
        why("area %g diagonal %g components %zu", st.surface_area, st.bbox_diagonal, st.n_components);
        ok = 0;
    }
    mesh_clear(&m);
    return ok;
}

static int all_vertices_coincident(void) {
    mesh_t m = {0};
    make_capsule(&m);
    for (size_t v = 0; v < m.nv; v++) {
        m.pos[3 * v] = 1;
        m.pos[3 * v + 1] = 2;
        m.pos[3 * v + 2] = 3;
    }
    gcfseg_mesh_stats st;
    int ok = mesh_info_of(&m, &st);
    if (ok && !(st.n_degenerate_faces == m.nt && st.surface_area == 0 && st.bbox_diagonal == 0)) {
        why("degenerate %zu of %zu, area %g, diagonal %g", st.n_degenerate_faces, m.nt,
            st.surface_area, st.bbox_diagonal);
        ok = 0;
    }
    gcfseg_fiedler_params p = params_k(3);
    if (ok) ok = segment_and_check(&m, &p, 3) != 0; /* unit weights: topology only */
    p.weights = GCFSEG_WEIGHTS_COTANGENT;
    if (ok) ok = segment_and_check(&m, &p, 0) != 0; /* no usable face: unit scales */
    mesh_clear(&m);
    return ok;
}

/* A flat strip whose vertices all lie on one line: every face has zero area. */
static int zero_area_faces(void) {
    mesh_t m = {0};
    add_grid(&m, 30, 2);
    for (size_t v = 0; v < m.nv; v++) m.pos[3 * v + 1] = 0; /* collapse y */
    gcfseg_mesh_stats st;
    int ok = mesh_info_of(&m, &st);
    if (ok && st.n_degenerate_faces != m.nt) {
        why("%zu degenerate faces of %zu", st.n_degenerate_faces, m.nt);
        ok = 0;
    }
    gcfseg_fiedler_params p = params_k(2);
    p.weights = GCFSEG_WEIGHTS_COTANGENT;
    if (ok) ok = segment_and_check(&m, &p, 2) != 0;
    mesh_clear(&m);
    return ok;
}

/* Needles: a strip stretched 1e9 times along x (aspect ratio 1e9). */
static int needle_triangles(void) {
    mesh_t m = {0};
    add_grid(&m, 40, 3);
    for (size_t v = 0; v < m.nv; v++) m.pos[3 * v] *= 1e9;
    gcfseg_fiedler_params p = params_k(3);
    p.weights = GCFSEG_WEIGHTS_COTANGENT;
    int ok = segment_and_check(&m, &p, 3) != 0;
    mesh_clear(&m);
    return ok;
}

static int repeated_indices(void) {
    mesh_t m = {0};
    make_capsule(&m);
    tri(&m, 5, 5, 6);
    tri(&m, 7, 7, 7);
    gcfseg_mesh_stats st;
    int ok = mesh_info_of(&m, &st);
    if (ok && st.n_degenerate_faces < 2) {
        why("%zu degenerate faces", st.n_degenerate_faces);
        ok = 0;
    }
    gcfseg_fiedler_params p = params_k(3);
    if (ok) ok = segment_and_check(&m, &p, 3) != 0;
    p.weights = GCFSEG_WEIGHTS_COTANGENT;
    if (ok) ok = segment_and_check(&m, &p, 3) != 0;
    mesh_clear(&m);
    return ok;
}

/* One vertex, one face (0, 0, 0): accepted; k = 1 gives one segment. */
static int single_point_face(void) {
    double p[3] = {1, 1, 1};
    uint32_t t[3] = {0, 0, 0};
    mesh_t m = {p, t, 1, 1, 0, 0};
    gcfseg_fiedler_params par = params_k(1);
    return segment_and_check(&m, &par, 1) != 0;
}

static int duplicate_faces(void) {
    mesh_t m = {0};
    make_capsule(&m);
    tri(&m, m.tri[0], m.tri[1], m.tri[2]);
    tri(&m, m.tri[5], m.tri[4], m.tri[3]); /* reversed */
    gcfseg_mesh_stats st;
    int ok = mesh_info_of(&m, &st);
    if (ok && !(st.n_duplicate_faces == 2 && st.n_nonmanifold_edges == 6)) {
        why("duplicates %zu, non-manifold edges %zu", st.n_duplicate_faces, st.n_nonmanifold_edges);
        ok = 0;
    }
    gcfseg_fiedler_params p = params_k(3);
    p.weights = GCFSEG_WEIGHTS_COTANGENT;
    if (ok) ok = segment_and_check(&m, &p, 3) != 0;
    /* a duplicate is labelled like its original (a face's band comes from its centroid) */
    uint32_t *fl = ok ? face_labels(&m, &p) : NULL;
    if (ok && !(fl && fl[m.nt - 2] == fl[0] && fl[m.nt - 1] == fl[1])) {
        why("duplicate faces labelled unlike their originals");
        ok = 0;
    }
    free(fl);
    mesh_clear(&m);
    return ok;
}

/* Three fins on one edge of a capsule. */
static int nonmanifold_edge(void) {
    mesh_t m = {0};
    make_capsule(&m);
    uint32_t a = m.tri[0], b = m.tri[1];
    for (int i = 0; i < 3; i++) tri(&m, a, b, vtx(&m, 3 + i, 3, 3));
    gcfseg_mesh_stats st;
    int ok = mesh_info_of(&m, &st);
    if (ok && st.n_nonmanifold_edges != 1) {
        why("non-manifold edges %zu", st.n_nonmanifold_edges);
        ok = 0;
    }
    gcfseg_fiedler_params p = params_k(3);
    if (ok) ok = segment_and_check(&m, &p, 3) != 0;
    mesh_clear(&m);
    return ok;
}

/* Two capsules sharing one vertex: a bow tie. */
static int nonmanifold_vertex(void) {
    mesh_t m = {0};
    make_capsule(&m);
    size_t first = m.nv;
    add_sphere(&m, 10, 12, 4.0, 2.0);
    /* glue the second capsule's south pole onto the first's north pole */
    uint32_t north = (uint32_t)first - 1, south = (uint32_t)first;
    for (size_t i = 0; i < 3 * m.nt; i++)
        if (m.tri[i] == south) m.tri[i] = north;
    gcfseg_mesh_stats st;
    int ok = mesh_info_of(&m, &st);
    if (ok && !(st.n_nonmanifold_vertices == 1 && st.n_components == 1 &&
                st.n_unreferenced_vertices == 1)) {
        why("non-manifold vertices %zu, components %zu, unreferenced %zu",
            st.n_nonmanifold_vertices, st.n_components, st.n_unreferenced_vertices);
        ok = 0;
    }
    gcfseg_fiedler_params p = params_k(2);
    if (ok) ok = segment_and_check(&m, &p, 2) != 0;
    /* the pinch is the neck: k = 2 separates the two capsules, face for face */
    uint32_t *fl = ok ? face_labels(&m, &p) : NULL;
    size_t half = m.nt / 2;
    for (size_t f = 0; ok && fl && f < m.nt; f++) {
        if (fl[f] != fl[f < half ? 0 : half] || fl[0] == fl[half]) {
            why("face %zu has label %u: the cut is not at the shared vertex", f, fl[f]);
            ok = 0;
        }
    }
    free(fl);
    mesh_clear(&m);
    return ok;
}

static int unreferenced_vertices(void) {
    mesh_t m = {0};
    vtx(&m, 9, 9, 9); /* vertex 0: unreferenced (the capsule's indices start at 1) */
    make_capsule(&m);
    for (int i = 0; i < 50; i++) vtx(&m, i, -5, 0);
    gcfseg_mesh_stats st;
    int ok = mesh_info_of(&m, &st);
    if (ok && !(st.n_unreferenced_vertices == 51 && st.n_components == 1)) {
        why("%zu unreferenced vertices, %zu components", st.n_unreferenced_vertices, st.n_components);
        ok = 0;
    }
    gcfseg_fiedler_params p = params_k(3);
    if (ok) ok = segment_and_check(&m, &p, 3) != 0; /* NO_LABEL and NaN on the 51 */
    mesh_clear(&m);
    return ok;
}

static int single_triangle_k1(void) {
    mesh_t m = {0};
    vtx(&m, 0, 0, 0);
    vtx(&m, 1, 0, 0);
    vtx(&m, 0, 1, 0);
    tri(&m, 0, 1, 2);
    gcfseg_fiedler_params p = params_k(1);
    int ok = segment_and_check(&m, &p, 1) != 0;
    mesh_clear(&m);
    return ok;
}

/* The last segmentation call left exactly one warning, and it contains `needle`. */
static int warned_impl(int line, const gcfseg_mesh *h, const char *needle) {
    size_t n = 0;
    char w[1024];
    if (gcfseg_warning_count(h, &n) != GCFSEG_OK || n != 1) {
        why("line %d: %zu warnings, expected 1", line, n);
        return 0;
    }
    w[0] = '\0';
    size_t len = gcfseg_get_warning(h, 0, w, sizeof w);
    if (len == 0 || len != strlen(w) || !strstr(w, needle)) {
        why("line %d: warning \"%s\" (length %zu) does not contain \"%s\"", line, w, len, needle);
        return 0;
    }
    return 1;
}
#define WARNED(h, needle) warned_impl(__LINE__, (h), (needle))

/* One face cannot make two segments with faces: best effort, one segment and a
 * warning naming the limit. */
static int single_triangle_k2(void) {
    mesh_t m = {0};
    vtx(&m, 0, 0, 0);
    vtx(&m, 1, 0, 0);
    vtx(&m, 0, 1, 0);
    tri(&m, 0, 1, 2);
    gcfseg_mesh *h = mk(&m);
    gcfseg_fiedler_params p = params_k(2);
    int ok = h != NULL;
    if (ok) ok = expect_impl(__LINE__, "segment k=2", (int)gcfseg_fiedler_segment(h, &p),
                             GCFSEG_OK, NULL);
    if (ok) ok = count_of(h) == 1 && WARNED(h, "k = 2 is more than the mesh allows: ");
    if (ok) ok = WARNED(h, "so at most k = 1; segmented with k = 1");
    gcfseg_mesh_free(h);
    mesh_clear(&m);
    return ok;
}

/* k larger than the vertex count: best effort. */
static int single_triangle_k4(void) {
    mesh_t m = {0};
    vtx(&m, 0, 0, 0);
    vtx(&m, 1, 0, 0);
    vtx(&m, 0, 1, 0);
    tri(&m, 0, 1, 2);
    gcfseg_mesh *h = mk(&m);
    gcfseg_fiedler_params p = params_k(4);
    int ok = h != NULL;
    if (ok) ok = expect_impl(__LINE__, "segment k=4", (int)gcfseg_fiedler_segment(h, &p),
                             GCFSEG_OK, NULL);
    if (ok) ok = count_of(h) == 1 && WARNED(h, "k = 4 is more than the mesh allows: ");
    gcfseg_mesh_free(h);
    mesh_clear(&m);
    return ok;
}

/* 3000 separate triangles: 3000 components, one segment each. */
static int thousands_of_components(void) {
    mesh_t m = {0};
    for (uint32_t c = 0; c < 3000; c++) {
        uint32_t a = vtx(&m, c, 0, 0);
        vtx(&m, c + 0.5, 0, 0);
        vtx(&m, c, 1, 0);
        tri(&m, a, a + 1, a + 2);
    }
    gcfseg_mesh_stats st;
    int ok = mesh_info_of(&m, &st);
    if (ok && st.n_components != 3000) {
        why("%zu components", st.n_components);
        ok = 0;
    }
    gcfseg_fiedler_params p = params_k(1);
    if (ok) ok = segment_and_check(&m, &p, 3000) != 0;
    mesh_clear(&m);
    return ok;
}

/* 2000 tetrahedra and k = 2: k counts per component, and a tetrahedron's profile (4 vertices,
 * a 1-vertex window) has no separated maximum, so no component can take k = 2: refused. */
static int thousands_of_tets_k2(void) {
    mesh_t m = {0};
    for (int c = 0; c < 2000; c++) add_tet(&m, 3.0 * c, 0, 0);
    gcfseg_fiedler_params p = params_k(2);
    gcfseg_mesh *h = mk(&m);
    int ok = h != NULL;
    if (ok) ok = expect_impl(__LINE__, "segment k=2", (int)gcfseg_fiedler_segment(h, &p),
                             GCFSEG_OK, NULL);
    if (ok) ok = check_result(h, &m, 2000) != 0;
    if (ok) ok = WARNED(h, "(4 vertices, window 1 vertices) has only 0 separated maxima");
    if (ok) ok = WARNED(h, "so at most k = 1");
    gcfseg_mesh_free(h);
    mesh_clear(&m);
    return ok;
}

/* The same 2000 tetrahedra plus a capsule, k = 3: the capsule takes 3 bands, every
 * tetrahedron as many as its profile allows (one): 2003 segments, the capsule's first. */
static int thousands_of_tets_and_a_capsule(void) {
    mesh_t m = {0};
    make_capsule(&m);
    size_t capsule_faces = m.nt;
    for (int c = 0; c < 2000; c++) add_tet(&m, 10.0 + 3.0 * c, 0, 0);
    gcfseg_fiedler_params p = params_k(3);
    gcfseg_mesh *h = mk(&m);
    int ok = h != NULL;
    if (ok) ok = expect_impl(__LINE__, "segment k=3", (int)gcfseg_fiedler_segment(h, &p), GCFSEG_OK, NULL);
    if (ok) ok = check_result(h, &m, 2003) != 0;
    if (ok) {
        uint32_t *fl = malloc(m.nt * sizeof *fl);
        ok = gcfseg_get_labels(h, GCFSEG_FACE, fl, m.nt) == GCFSEG_OK;
        for (size_t f = 0; ok && f < m.nt; f++) {
            /* labels numbered by component (smallest vertex first): capsule 0..2, tet c: 3 + c */
            uint32_t want_lo = f < capsule_faces ? 0 : (uint32_t)(3 + (f - capsule_faces) / 4);
            uint32_t want_hi = f < capsule_faces ? 2 : want_lo;
            if (fl[f] < want_lo || fl[f] > want_hi) {
                why("face %zu has label %u, expected %u..%u", f, fl[f], want_lo, want_hi);
                ok = 0;
            }
        }
        free(fl);
    }
    gcfseg_mesh_free(h);
    mesh_clear(&m);
    return ok;
}

/* A strip (every vertex on the boundary, no interior vertex): natural boundary conditions,
 * nothing special; the Fiedler vector runs along the strip, so k = 2 cuts it across: the face
 * labels change once along x (faces 2i + 1 and 2i, centroids at x = i + 1/3 and i + 2/3),
 * with unit and cotangent weights. */
static int strip_cut_across(const mesh_t *m, uint32_t weights) {
    gcfseg_fiedler_params p = params_k(2);
    p.weights = weights;
    gcfseg_mesh *h = mk(m);
    int ok = h != NULL;
    if (ok) ok = expect_impl(__LINE__, "segment", (int)gcfseg_fiedler_segment(h, &p), GCFSEG_OK, NULL);
    if (ok) ok = check_result(h, m, 2) != 0;
    if (ok) {
        uint32_t *fl = malloc(m->nt * sizeof *fl);
        ok = gcfseg_get_labels(h, GCFSEG_FACE, fl, m->nt) == GCFSEG_OK;
        /* in increasing centroid x: faces 1, 0, 3, 2, 5, 4, ... */
        size_t changes = 0;
        for (size_t i = 1; ok && i < m->nt; i++) changes += fl[i ^ 1] != fl[(i - 1) ^ 1];
        if (ok && changes != 1) {
            why("weights %u: the labels change %zu times along the strip", weights, changes);
            ok = 0;
        }
        free(fl);
    }
    gcfseg_mesh_free(h);
    return ok;
}

static int boundary_only_strip(void) {
    mesh_t m = {0};
    add_grid(&m, 80, 2);
    gcfseg_mesh_stats st;
    int ok = mesh_info_of(&m, &st);
    if (ok && (st.n_boundary_edges != 2 * 79 + 2 || st.n_components != 1)) {
        why("%zu boundary edges, %zu components", st.n_boundary_edges, st.n_components);
        ok = 0;
    }
    if (ok) ok = strip_cut_across(&m, GCFSEG_WEIGHTS_UNIT);
    if (ok) ok = strip_cut_across(&m, GCFSEG_WEIGHTS_COTANGENT);
    mesh_clear(&m);
    return ok;
}

static int float_mesh_of_f32_extremes(void) {
    /* FLT_MAX coordinates are finite as floats and as doubles: accepted; unit weights work */
    mesh_t m = {0};
    make_capsule(&m);
    float *p = malloc(3 * m.nv * sizeof *p);
    for (size_t i = 0; i < 3 * m.nv; i++) p[i] = (float)(m.pos[i] / 4.0) * FLT_MAX;
    gcfseg_mesh *h = NULL;
    int ok = expect_impl(__LINE__, "gcfseg_mesh_new_float",
                         (int)gcfseg_mesh_new_float(p, m.nv, m.tri, m.nt, &h), GCFSEG_OK, NULL);
    gcfseg_fiedler_params par = params_k(3);
    if (ok) ok = expect_impl(__LINE__, "segment", (int)gcfseg_fiedler_segment(h, &par), GCFSEG_OK, NULL);
    if (ok) ok = check_result(h, &m, 3) != 0;
    gcfseg_mesh_free(h);
    free(p);
    mesh_clear(&m);
    return ok;
}

/* The handle copies the input: overwriting the caller's arrays changes nothing. */
static int handle_copies_input(void) {
    mesh_t m = {0};
    make_capsule(&m);
    gcfseg_mesh *h = mk(&m);
    if (!h) return 0;
    gcfseg_fiedler_params p = params_k(3);
    uint32_t *a = malloc(m.nt * sizeof *a), *b = malloc(m.nt * sizeof *b);
    int ok = gcfseg_fiedler_segment(h, &p) == GCFSEG_OK &&
             gcfseg_get_labels(h, GCFSEG_FACE, a, m.nt) == GCFSEG_OK;
    for (size_t i = 0; i < 3 * m.nv; i++) m.pos[i] = NAN;
    for (size_t i = 0; i < 3 * m.nt; i++) m.tri[i] = UINT32_MAX;
    ok = ok && gcfseg_fiedler_segment(h, &p) == GCFSEG_OK &&
         gcfseg_get_labels(h, GCFSEG_FACE, b, m.nt) == GCFSEG_OK && memcmp(a, b, m.nt * 4) == 0;
    if (!ok) why("results changed after the caller's arrays were overwritten");
    free(a);
    free(b);
    gcfseg_mesh_free(h);
    mesh_clear(&m);
    return ok;
}

/* ------------------------------------------------------------------------------------------ */
/* Cases: parameters                                                                          */
/* ------------------------------------------------------------------------------------------ */

/* Runs gcfseg_fiedler_segment(capsule, p) and checks status and message. */
static int segment_expect(const gcfseg_fiedler_params *p, int expected, const char *needle) {
    mesh_t m = {0};
    make_capsule(&m);
    gcfseg_mesh *h = mk(&m);
    int ok = h != NULL;
    if (ok) ok = expect_impl(__LINE__, "gcfseg_fiedler_segment", (int)gcfseg_fiedler_segment(h, p),
                             expected, needle);
    if (ok && expected == GCFSEG_OK) ok = check_result(h, &m, 0) != 0;
    if (ok && expected != GCFSEG_OK) {
        size_t n = 0;
        ok = expect_impl(__LINE__, "count after a failure", (int)gcfseg_segment_count(h, &n),
                         GCFSEG_NOT_READY, NULL);
    }
    gcfseg_mesh_free(h);
    mesh_clear(&m);
    return ok;
}

/* k = 0: the automatic count (15 bands merged across boundaries that are not creases). */
static int k_zero(void) {
    gcfseg_fiedler_params p = params_k(0);
    return segment_expect(&p, GCFSEG_OK, NULL);
}

static int k_one(void) {
    mesh_t m = {0};
    make_big(&m);
    gcfseg_fiedler_params p = params_k(1);
    int ok = segment_and_check(&m, &p, 1) != 0;
    mesh_clear(&m);
    return ok;
}

/* A k more than the mesh allows is best effort: OK, the most segments the capsule
 * allows, and a warning. */
static int segment_expect_warning(const gcfseg_fiedler_params *p, const char *needle) {
    mesh_t m = {0};
    make_capsule(&m);
    gcfseg_mesh *h = mk(&m);
    int ok = h != NULL;
    if (ok) ok = expect_impl(__LINE__, "gcfseg_fiedler_segment", (int)gcfseg_fiedler_segment(h, p),
                             GCFSEG_OK, NULL);
    if (ok) ok = check_result(h, &m, 0) != 0 && count_of(h) < p->k;
    if (ok) ok = WARNED(h, needle);
    gcfseg_mesh_free(h);
    mesh_clear(&m);
    return ok;
}

static int k_uint32_max(void) {
    gcfseg_fiedler_params p = params_k(UINT32_MAX);
    return segment_expect_warning(&p, "k = 4294967295 is more than the mesh allows");
}

/* k equal to the vertex count: more than the profile allows. */
static int k_equal_to_vertex_count(void) {
    gcfseg_fiedler_params p = params_k(122);
    return segment_expect_warning(&p, "k = 122 is more than the mesh allows");
}

static int window_zero(void) {
    gcfseg_fiedler_params p = params_k(3);
    p.window = 0;
    return segment_expect(&p, GCFSEG_INVALID_ARGUMENT, "window must be a fraction of the vertex count in (0, 1), got 0");
}

static int window_one(void) {
    gcfseg_fiedler_params p = params_k(3);
    p.window = 1;
    return segment_expect(&p, GCFSEG_INVALID_ARGUMENT, "got 1");
}

static int window_nan(void) {
    gcfseg_fiedler_params p = params_k(3);
    p.window = NAN;
    return segment_expect(&p, GCFSEG_INVALID_ARGUMENT, "got NaN");
}

static int window_negative_and_infinite(void) {
    gcfseg_fiedler_params p = params_k(3);
    p.window = -0.05;
    if (!segment_expect(&p, GCFSEG_INVALID_ARGUMENT, "window must be")) return 0;
    p.window = INFINITY;
    return segment_expect(&p, GCFSEG_INVALID_ARGUMENT, "got inf");
}

/* A window below one vertex is rounded up to one vertex. */
static int window_tiny(void) {
    gcfseg_fiedler_params p = params_k(3);
    p.window = 1e-300;
    return segment_expect(&p, GCFSEG_OK, NULL);
}

/* A window of almost the whole component leaves room for one band only. */
static int window_almost_one(void) {
    gcfseg_fiedler_params p = params_k(2);
    p.window = 0.999;
    if (!segment_expect_warning(&p, "so at most k = 1; segmented with k = 1")) return 0;
    p.k = 1;
    return segment_expect(&p, GCFSEG_OK, NULL);
}

static int thresholds_case(const double *t, size_t n, int expected, const char *needle) {
    gcfseg_fiedler_params p = params_k(3);
    p.thresholds = t;
    p.n_thresholds = n;
    return segment_expect(&p, expected, needle);
}

static int thresholds_unsorted(void) {
    const double t[3] = {-0.01, 0.02, 0.0};
    return thresholds_case(t, 3, GCFSEG_INVALID_ARGUMENT, "strictly increasing: thresholds[2]");
}

static int thresholds_equal(void) {
    const double t[2] = {0.0, 0.0};
    return thresholds_case(t, 2, GCFSEG_INVALID_ARGUMENT, "strictly increasing");
}

static int thresholds_nan(void) {
    const double t[2] = {0.0, NAN};
    return thresholds_case(t, 2, GCFSEG_INVALID_ARGUMENT, "thresholds[1] is not finite");
}

static int thresholds_infinite(void) {
    const double t[1] = {-INFINITY};
    return thresholds_case(t, 1, GCFSEG_INVALID_ARGUMENT, "thresholds[0] is not finite");
}

static int thresholds_above_range(void) {
    const double t[1] = {1e6};
    return thresholds_case(t, 1, GCFSEG_INVALID_ARGUMENT, "leaves a band empty in component 0");
}

static int thresholds_below_range(void) {
    const double t[2] = {-1e6, 0.0};
    return thresholds_case(t, 2, GCFSEG_INVALID_ARGUMENT, "thresholds[0] = -1000000 leaves a band empty");
}

/* Thresholds inside the range: the interactive mode works (two segments). */
static int thresholds_valid(void) {
    mesh_t m = {0};
    make_capsule(&m);
    const double t[1] = {0.0};
    gcfseg_fiedler_params p = params_k(3);
    p.thresholds = t;
    p.n_thresholds = 1;
    int ok = segment_and_check(&m, &p, 2) != 0;
    mesh_clear(&m);
    return ok;
}

static int thresholds_null_with_count(void) {
    return thresholds_case(NULL, 2, GCFSEG_NULL_POINTER, "params.thresholds is NULL but its length is 2");
}

/* n_thresholds so large that n * 8 overflows, with a 1-element array: refused unread. */
static int thresholds_count_overflows(void) {
    const double t[1] = {0.0};
    return thresholds_case(t, SIZE_MAX / 4, GCFSEG_INVALID_ARGUMENT, "takes at most 121 thresholds");
}

/* Regression: n_thresholds = 2^59 (no overflow) made the library copy 4 EiB from a 1-element
 * array (an allocation failure aborts the process); now bounded by the vertex count first. */
static int thresholds_count_huge(void) {
    const double t[1] = {0.0};
    if (!thresholds_case(t, (size_t)1 << 59, GCFSEG_INVALID_ARGUMENT, "takes at most 121 thresholds"))
        return 0;
    return thresholds_case(t, 122, GCFSEG_INVALID_ARGUMENT, "params.n_thresholds = 122");
}

static int weights_unknown(void) {
    gcfseg_fiedler_params p = params_k(3);
    p.weights = 77;
    return segment_expect(&p, GCFSEG_INVALID_ARGUMENT, "weights = 77 is not a gcfseg_weights value");
}

static int filter_unknown(void) {
    gcfseg_fiedler_params p = params_k(3);
    p.filter = 0xFFFFFFFFu;
    return segment_expect(&p, GCFSEG_INVALID_ARGUMENT, "filter = 4294967295 is not a gcfseg_profile_filter value");
}

/* Any non-zero split_connected means yes. */
static int split_connected_any_nonzero(void) {
    gcfseg_fiedler_params p = params_k(3);
    p.split_connected = 0xFFFFFFFFu;
    return segment_expect(&p, GCFSEG_OK, NULL);
}

static int params_null_means_defaults(void) { return segment_expect(NULL, GCFSEG_OK, NULL); }

/* struct_size rule: at least sizeof(size_t) and at most sizeof(gcfseg_fiedler_params); the
 * fields past struct_size take their defaults (an older, shorter struct). */
static int params_struct_size_zero(void) {
    gcfseg_fiedler_params p = params_k(3);
    p.struct_size = 0;
    return segment_expect(&p, GCFSEG_INVALID_ARGUMENT, "gcfseg_fiedler_params.struct_size is 0");
}

static int params_struct_size_too_small(void) {
    gcfseg_fiedler_params p = params_k(3);
    p.struct_size = sizeof(size_t) - 1;
    return segment_expect(&p, GCFSEG_INVALID_ARGUMENT, "struct_size is 7");
}

static int params_struct_size_prefix_only(void) {
    gcfseg_fiedler_params p = params_k(UINT32_MAX); /* past struct_size: not read */
    p.window = NAN;
    p.struct_size = offsetof(gcfseg_fiedler_params, k);
    if (!segment_expect(&p, GCFSEG_OK, NULL)) return 0;
    p.struct_size = offsetof(gcfseg_fiedler_params, k) + sizeof p.k; /* now k is read */
    return segment_expect_warning(&p, "k = 4294967295 is more than the mesh allows");
}

static int params_struct_size_larger(void) {
    /* a newer caller's struct: refused (its extra fields would be ignored silently) */
    unsigned char buf[sizeof(gcfseg_fiedler_params) + 64];
    memset(buf, 0, sizeof buf);
    gcfseg_fiedler_params *p = (gcfseg_fiedler_params *)(void *)buf;
    gcfseg_fiedler_params_default(p);
    p->struct_size = sizeof(gcfseg_fiedler_params) + 8;
    if (!segment_expect(p, GCFSEG_INVALID_ARGUMENT, "expects at most")) return 0;
    p->struct_size = SIZE_MAX;
    return segment_expect(p, GCFSEG_INVALID_ARGUMENT, "expects at most");
}

static int params_default_null(void) {
    EXPECT(GCFSEG_NULL_POINTER, "params is NULL", (gcfseg_fiedler_params_default)(NULL));
    EXPECT(GCFSEG_NULL_POINTER, "params is NULL", gcfseg_fiedler_params_default_sized(NULL, 64));
    return 1;
}

static int params_default_sized_short(void) {
    unsigned char buf[sizeof(gcfseg_fiedler_params)];
    memset(buf, 0xA5, sizeof buf);
    gcfseg_fiedler_params *p = (gcfseg_fiedler_params *)(void *)buf;
    size_t n = offsetof(gcfseg_fiedler_params, window);
    EXPECT(GCFSEG_OK, NULL, gcfseg_fiedler_params_default_sized(p, n));
    REQUIRE(p->struct_size == n && p->k == 3);
    for (size_t i = n; i < sizeof buf; i++) REQUIRE(buf[i] == 0xA5); /* nothing past n */
    EXPECT(GCFSEG_INVALID_ARGUMENT, "size = 4", gcfseg_fiedler_params_default_sized(p, 4));
    /* a larger size than the library's struct: only the library's struct is written */
    unsigned char big[sizeof(gcfseg_fiedler_params) + 32];
    memset(big, 0xA5, sizeof big);
    p = (gcfseg_fiedler_params *)(void *)big;
    EXPECT(GCFSEG_OK, NULL, gcfseg_fiedler_params_default_sized(p, sizeof big));
    REQUIRE(p->struct_size == sizeof(gcfseg_fiedler_params));
    for (size_t i = sizeof(gcfseg_fiedler_params); i < sizeof big; i++) REQUIRE(big[i] == 0xA5);
    return 1;
}

static int stats_struct_sizes(void) {
    gcfseg_mesh *h = NULL;
    EXPECT(GCFSEG_OK, NULL, gcfseg_mesh_new(k_tet_pos, 4, k_tet_tri, 4, &h));
    unsigned char buf[sizeof(gcfseg_mesh_stats) + 64];
    gcfseg_mesh_stats *st = (gcfseg_mesh_stats *)(void *)buf;
    int ok = 1;
    memset(buf, 0xA5, sizeof buf);
    st->struct_size = 0;
    ok = ok && expect_impl(__LINE__, "info size 0", (int)gcfseg_mesh_info(h, st),
                           GCFSEG_INVALID_ARGUMENT, "struct_size is 0");
    /* a short (older) struct: only its bytes are written */
    memset(buf, 0xA5, sizeof buf);
    st->struct_size = 2 * sizeof(size_t);
    ok = ok && expect_impl(__LINE__, "info short", (int)gcfseg_mesh_info(h, st), GCFSEG_OK, NULL);
    ok = ok && st->struct_size == 2 * sizeof(size_t) && st->n_vertices == 4;
    for (size_t i = 2 * sizeof(size_t); ok && i < sizeof buf; i++) ok = buf[i] == 0xA5;
    /* a larger (newer) struct: the known part is written, struct_size says how much */
    memset(buf, 0xA5, sizeof buf);
    st->struct_size = sizeof buf;
    ok = ok && expect_impl(__LINE__, "info long", (int)gcfseg_mesh_info(h, st), GCFSEG_OK, NULL);
    ok = ok && st->struct_size == sizeof(gcfseg_mesh_stats) && st->n_faces == 4;
    for (size_t i = sizeof(gcfseg_mesh_stats); ok && i < sizeof buf; i++) ok = buf[i] == 0xA5;
    if (!ok) why("gcfseg_mesh_stats written outside its struct_size");
    ok = ok && expect_impl(__LINE__, "info NULL", (int)gcfseg_mesh_info(h, NULL),
                           GCFSEG_NULL_POINTER, "out is NULL");
    gcfseg_mesh_free(h);
    return ok;
}

/* ------------------------------------------------------------------------------------------ */
/* Cases: results, buffers, NULL handles                                                      */
/* ------------------------------------------------------------------------------------------ */

static gcfseg_mesh *fresh_capsule(mesh_t *m) {
    make_capsule(m);
    return mk(m);
}

#define WITH_FRESH(body)                                    \
    mesh_t m = {0};                                         \
    gcfseg_mesh *h = fresh_capsule(&m);                     \
    int ok = h != NULL;                                     \
    if (ok) {                                               \
        body                                                \
    }                                                       \
    gcfseg_mesh_free(h);                                    \
    mesh_clear(&m);                                         \
    return ok;

#define T(expected, needle, call) \
    (ok = ok && expect_impl(__LINE__, #call, (int)(call), (int)(expected), needle))

static int count_before_segmenting(void) {
    WITH_FRESH(size_t n = 7; T(GCFSEG_NOT_READY, "no segmentation yet",
                                gcfseg_segment_count(h, &n));
               ok = ok && n == 7;)
}

static int labels_before_segmenting(void) {
    WITH_FRESH(uint32_t l[1]; T(GCFSEG_NOT_READY, "no segmentation yet",
                                 gcfseg_get_labels(h, GCFSEG_FACE, l, 1));)
}

static int fiedler_before_segmenting(void) {
    WITH_FRESH(double f[1]; T(GCFSEG_NOT_READY, "no segmentation yet",
                               gcfseg_get_fiedler_vector(h, f, 1));)
}

static int components_before_segmenting(void) {
    WITH_FRESH(size_t n = 0; T(GCFSEG_NOT_READY, NULL, gcfseg_fiedler_component_count(h, &n));)
}

static int profile_before_segmenting(void) {
    WITH_FRESH(gcfseg_fiedler_profile pr; memset(&pr, 0, sizeof pr);
               pr.struct_size = sizeof pr;
               T(GCFSEG_NOT_READY, NULL, gcfseg_get_fiedler_profile(h, 0, &pr));)
}

static int refine_before_segmenting(void) {
    WITH_FRESH(T(GCFSEG_NOT_READY, "refining needs a segmentation", gcfseg_fiedler_refine(h, 0, NULL));)
}

static int labels_buffer_too_small(void) {
    WITH_FRESH(T(GCFSEG_OK, NULL, gcfseg_fiedler_segment(h, NULL));
               uint32_t *l = malloc(m.nt * sizeof *l); memset(l, 0xEE, m.nt * sizeof *l);
               char want[96];
               snprintf(want, sizeof want, "needs %zu entries but the buffer holds %zu", m.nt, m.nt - 1);
               T(GCFSEG_BUFFER_TOO_SMALL, want, gcfseg_get_labels(h, GCFSEG_FACE, l, m.nt - 1));
               for (size_t i = 0; ok && i < m.nt; i++) ok = l[i] == 0xEEEEEEEEu; /* untouched */
               T(GCFSEG_BUFFER_TOO_SMALL, "needs 122 entries but the buffer holds 0",
                 gcfseg_get_labels(h, GCFSEG_VERTEX, l, 0));
               free(l);)
}

static int labels_null_buffer(void) {
    WITH_FRESH(T(GCFSEG_OK, NULL, gcfseg_fiedler_segment(h, NULL));
               T(GCFSEG_NULL_POINTER, "labels is NULL", gcfseg_get_labels(h, GCFSEG_FACE, NULL, 1000));
               T(GCFSEG_NULL_POINTER, "labels is NULL", gcfseg_get_labels(h, GCFSEG_FACE, NULL, 0));)
}

/* A longer buffer: the labels, and nothing past them. */
static int labels_buffer_longer(void) {
    WITH_FRESH(T(GCFSEG_OK, NULL, gcfseg_fiedler_segment(h, NULL));
               uint32_t *l = malloc((m.nv + 10) * sizeof *l); memset(l, 0xEE, (m.nv + 10) * 4);
               T(GCFSEG_OK, NULL, gcfseg_get_labels(h, GCFSEG_VERTEX, l, m.nv + 10));
               for (size_t i = m.nv; ok && i < m.nv + 10; i++) ok = l[i] == 0xEEEEEEEEu;
               if (!ok) why("written past the labels"); free(l);)
}

static int labels_bad_element(void) {
    WITH_FRESH(T(GCFSEG_OK, NULL, gcfseg_fiedler_segment(h, NULL)); uint32_t l[200];
               T(GCFSEG_INVALID_ARGUMENT, "element = 0", gcfseg_get_labels(h, 0, l, 200));
               T(GCFSEG_INVALID_ARGUMENT, "element = 3", gcfseg_get_labels(h, 3, l, 200));)
}

static int fiedler_buffer_too_small(void) {
    WITH_FRESH(T(GCFSEG_OK, NULL, gcfseg_fiedler_segment(h, NULL)); double f[121];
               T(GCFSEG_BUFFER_TOO_SMALL, "needs 122 entries", gcfseg_get_fiedler_vector(h, f, 121));
               T(GCFSEG_NULL_POINTER, NULL, gcfseg_get_fiedler_vector(h, NULL, 122));)
}

static int profile_capacity_too_small(void) {
    WITH_FRESH(T(GCFSEG_OK, NULL, gcfseg_fiedler_segment(h, NULL)); gcfseg_fiedler_profile pr;
               memset(&pr, 0, sizeof pr); pr.struct_size = sizeof pr;
               double sorted[121]; pr.sorted = sorted; pr.capacity = 121;
               T(GCFSEG_BUFFER_TOO_SMALL, "profile.capacity needs 122 entries",
                 gcfseg_get_fiedler_profile(h, 0, &pr));
               ok = ok && pr.n_vertices == 122 && pr.n_cuts == 2; /* the scalars are filled */
               uint32_t cuts[1]; pr.sorted = NULL; pr.cut_positions = cuts; pr.cut_capacity = 1;
               T(GCFSEG_BUFFER_TOO_SMALL, "profile.cut_capacity needs 2 entries",
                 gcfseg_get_fiedler_profile(h, 0, &pr));)
}

static int profile_bad_component(void) {
    WITH_FRESH(T(GCFSEG_OK, NULL, gcfseg_fiedler_segment(h, NULL)); gcfseg_fiedler_profile pr;
               memset(&pr, 0, sizeof pr); pr.struct_size = sizeof pr;
               T(GCFSEG_INVALID_ARGUMENT, "component 1 does not exist: the last segmentation has 1 components",
                 gcfseg_get_fiedler_profile(h, 1, &pr));
               T(GCFSEG_INVALID_ARGUMENT, "does not exist", gcfseg_get_fiedler_profile(h, SIZE_MAX, &pr));
               T(GCFSEG_NULL_POINTER, "profile is NULL", gcfseg_get_fiedler_profile(h, 0, NULL));)
}

static int profile_struct_sizes(void) {
    WITH_FRESH(T(GCFSEG_OK, NULL, gcfseg_fiedler_segment(h, NULL));
               unsigned char buf[sizeof(gcfseg_fiedler_profile) + 32]; memset(buf, 0, sizeof buf);
               gcfseg_fiedler_profile *pr = (gcfseg_fiedler_profile *)(void *)buf;
               pr->struct_size = 0;
               T(GCFSEG_INVALID_ARGUMENT, "struct_size is 0", gcfseg_get_fiedler_profile(h, 0, pr));
               memset(buf, 0, sizeof buf); memset(buf + sizeof(gcfseg_fiedler_profile), 0x5A, 32);
               pr->struct_size = sizeof buf;
               T(GCFSEG_OK, NULL, gcfseg_get_fiedler_profile(h, 0, pr));
               ok = ok && pr->struct_size == sizeof(gcfseg_fiedler_profile) && pr->n_vertices == 122;
               for (size_t i = sizeof(gcfseg_fiedler_profile); ok && i < sizeof buf; i++) ok = buf[i] == 0x5A;)
}

static int null_handle_everywhere(void) {
    size_t n = 0;
    uint32_t l[1];
    double f[1];
    gcfseg_mesh_stats st;
    st.struct_size = sizeof st;
    gcfseg_fiedler_profile pr = {.struct_size = sizeof(gcfseg_fiedler_profile)};
    EXPECT(GCFSEG_NULL_POINTER, "mesh is NULL", gcfseg_fiedler_segment(NULL, NULL));
    EXPECT(GCFSEG_NULL_POINTER, "mesh is NULL", gcfseg_fiedler_refine(NULL, 0, NULL));
    EXPECT(GCFSEG_NULL_POINTER, "mesh is NULL", gcfseg_segment_count(NULL, &n));
    EXPECT(GCFSEG_NULL_POINTER, "mesh is NULL", gcfseg_get_labels(NULL, GCFSEG_FACE, l, 1));
    EXPECT(GCFSEG_NULL_POINTER, "mesh is NULL", gcfseg_get_fiedler_vector(NULL, f, 1));
    EXPECT(GCFSEG_NULL_POINTER, "mesh is NULL", gcfseg_fiedler_component_count(NULL, &n));
    EXPECT(GCFSEG_NULL_POINTER, "mesh is NULL", gcfseg_get_fiedler_profile(NULL, 0, &pr));
    EXPECT(GCFSEG_NULL_POINTER, "mesh is NULL", gcfseg_mesh_info(NULL, &st));
    EXPECT(GCFSEG_NULL_POINTER, "mesh is NULL", gcfseg_mesh_set_progress(NULL, NULL, NULL));
    EXPECT(GCFSEG_NULL_POINTER, "mesh is NULL", gcfseg_mesh_set_memory_limit(NULL, 1));
    return 1;
}

static int null_out_pointers(void) {
    WITH_FRESH(T(GCFSEG_OK, NULL, gcfseg_fiedler_segment(h, NULL));
               T(GCFSEG_NULL_POINTER, "out is NULL", gcfseg_segment_count(h, NULL));
               T(GCFSEG_NULL_POINTER, "out is NULL", gcfseg_fiedler_component_count(h, NULL));)
}

static int free_null(void) {
    gcfseg_mesh_free(NULL); /* documented no-op */
    EXPECT(GCFSEG_OK, NULL, gcfseg_fiedler_params_default_sized(&(gcfseg_fiedler_params){0}, sizeof(gcfseg_fiedler_params)));
    return 1;
}

static int last_error_small_buffers(void) {
    gcfseg_mesh *h = NULL;
    gcfseg_mesh_new(NULL, 4, k_tet_tri, 4, &h); /* leaves "positions is NULL but ..." */
    size_t full = gcfseg_last_error_message(NULL, 0);
    REQUIRE(full > 10);
    REQUIRE(gcfseg_last_error_message(NULL, 100) == full); /* NULL buffer, non-zero length */
    char one[1] = {'x'};
    REQUIRE(gcfseg_last_error_message(one, 1) == full && one[0] == '\0');
    char five[8];
    memset(five, 'x', sizeof five);
    REQUIRE(gcfseg_last_error_message(five, 5) == full);
    REQUIRE(memcmp(five, "posi\0xxx", 8) == 0);
    return 1;
}

static int status_str_unknown_codes(void) {
    REQUIRE(strcmp(gcfseg_status_str(-1), "unknown status") == 0);
    REQUIRE(strcmp(gcfseg_status_str(11), "unknown status") == 0);
    REQUIRE(strcmp(gcfseg_status_str(INT_MIN), "unknown status") == 0);
    REQUIRE(strcmp(gcfseg_status_str(INT_MAX), "unknown status") == 0);
    return 1;
}

/* ------------------------------------------------------------------------------------------ */
/* Cases: refinement                                                                          */
/* ------------------------------------------------------------------------------------------ */

static int refine_bad_segment(void) {
    WITH_FRESH(T(GCFSEG_OK, NULL, gcfseg_fiedler_segment(h, NULL));
               T(GCFSEG_INVALID_ARGUMENT, "segment 3 does not exist: the current segmentation has 3 segments",
                 gcfseg_fiedler_refine(h, 3, NULL));
               T(GCFSEG_INVALID_ARGUMENT, "segment 4294967295 does not exist",
                 gcfseg_fiedler_refine(h, UINT32_MAX, NULL));
               ok = ok && count_of(h) == 3;)
}

static int refine_bad_params(void) {
    WITH_FRESH(T(GCFSEG_OK, NULL, gcfseg_fiedler_segment(h, NULL)); gcfseg_fiedler_params p;
               p = params_k(2); p.window = NAN;
               T(GCFSEG_INVALID_ARGUMENT, "window", gcfseg_fiedler_refine(h, 1, &p));
               p = params_k(2); p.struct_size = 1;
               T(GCFSEG_INVALID_ARGUMENT, "struct_size", gcfseg_fiedler_refine(h, 1, &p));
               ok = ok && count_of(h) == 3 && check_result(h, &m, 3);)
}

/* Refining a segment into more pieces than it can take: best effort, the most
 * pieces it takes and the refinement's warning. */
static int refine_too_many_pieces(void) {
    WITH_FRESH(T(GCFSEG_OK, NULL, gcfseg_fiedler_segment(h, NULL)); gcfseg_fiedler_params p = params_k(200);
               T(GCFSEG_OK, NULL, gcfseg_fiedler_refine(h, 1, &p));
               ok = ok && count_of(h) >= 3 && count_of(h) != (size_t)-1;
               ok = ok && WARNED(h, "refining segment 1: k = 200 is more than the mesh allows: ");
               p = params_k(UINT32_MAX);
               T(GCFSEG_OK, NULL, gcfseg_fiedler_refine(h, 1, &p));
               ok = ok && WARNED(h, "refining segment 1: k = 4294967295 is more than the mesh allows: ");)
}

static int refine_then_getters(void) {
    WITH_FRESH(T(GCFSEG_OK, NULL, gcfseg_fiedler_segment(h, NULL)); gcfseg_fiedler_params p = params_k(2);
               T(GCFSEG_OK, NULL, gcfseg_fiedler_refine(h, 1, &p)); ok = ok && count_of(h) == 4;
               size_t nc = 0; T(GCFSEG_OK, NULL, gcfseg_fiedler_component_count(h, &nc));
               ok = ok && nc == 1;
               gcfseg_fiedler_profile pr; memset(&pr, 0, sizeof pr); pr.struct_size = sizeof pr;
               T(GCFSEG_OK, NULL, gcfseg_get_fiedler_profile(h, 0, &pr));
               ok = ok && pr.n_vertices > 0 && pr.n_vertices < m.nv;)
}

/* ------------------------------------------------------------------------------------------ */
/* Cases: progress callbacks                                                                  */
/* ------------------------------------------------------------------------------------------ */

typedef struct {
    int calls;
    int cancel_at;         /* cancel on this call (1-based); 0: never */
    int cancel_at_end;     /* cancel when fraction == 1 */
    float last_fraction;
    char last_stage[64];
    gcfseg_mesh *self;     /* re-enter this handle from the callback */
    int reentry_status;
} cb_state;

static bool cb(void *user, float fraction, const char *stage) {
    cb_state *s = user;
    s->calls++;
    s->last_fraction = fraction;
    snprintf(s->last_stage, sizeof s->last_stage, "%s", stage ? stage : "(null)");
    if (s->self && s->calls == 1) s->reentry_status = (int)gcfseg_fiedler_segment(s->self, NULL);
    if (s->cancel_at && s->calls >= s->cancel_at) return false;
    if (s->cancel_at_end && fraction >= 1.0f) return false;
    return true;
}

static int progress_cancel_at_once(void) {
    mesh_t m = {0};
    make_big(&m);
    gcfseg_mesh *h = mk(&m);
    cb_state s = {0};
    s.cancel_at = 1;
    int ok = h != NULL;
    T(GCFSEG_OK, NULL, gcfseg_mesh_set_progress(h, cb, &s));
    T(GCFSEG_CANCELLED, "cancelled by the progress callback during 'laplacian'", gcfseg_fiedler_segment(h, NULL));
    ok = ok && s.calls == 1 && s.last_fraction == 0.0f && strcmp(s.last_stage, "laplacian") == 0;
    size_t n;
    T(GCFSEG_NOT_READY, NULL, gcfseg_segment_count(h, &n));
    /* the handle is usable afterwards */
    T(GCFSEG_OK, NULL, gcfseg_mesh_set_progress(h, NULL, NULL));
    T(GCFSEG_OK, NULL, gcfseg_fiedler_segment(h, NULL));
    ok = ok && check_result(h, &m, 3);
    gcfseg_mesh_free(h);
    mesh_clear(&m);
    return ok;
}

/* Cancelling at the very last report (fraction 1, stage "labels") still cancels: no new
 * results, the earlier ones stay. */
static int progress_cancel_at_the_end(void) {
    mesh_t m = {0};
    make_big(&m);
    gcfseg_mesh *h = mk(&m);
    cb_state s = {0};
    int ok = h != NULL;
    gcfseg_fiedler_params p2 = params_k(2);
    T(GCFSEG_OK, NULL, gcfseg_fiedler_segment(h, &p2));
    s.cancel_at_end = 1;
    T(GCFSEG_OK, NULL, gcfseg_mesh_set_progress(h, cb, &s));
    T(GCFSEG_CANCELLED, "during 'labels'", gcfseg_fiedler_segment(h, NULL));
    ok = ok && s.last_fraction == 1.0f && strcmp(s.last_stage, "labels") == 0;
    ok = ok && check_result(h, &m, 2); /* the k = 2 results */
    memset(&s, 0, sizeof s);
    s.cancel_at_end = 1;
    T(GCFSEG_CANCELLED, "during 'labels'", gcfseg_fiedler_refine(h, 0, &p2));
    ok = ok && check_result(h, &m, 2);
    gcfseg_mesh_free(h);
    mesh_clear(&m);
    return ok;
}

/* The callback calls back into its own handle: BUSY inside, the outer call succeeds. */
static int progress_reenters_handle(void) {
    mesh_t m = {0};
    make_big(&m);
    gcfseg_mesh *h = mk(&m);
    cb_state s = {0};
    s.self = h;
    int ok = h != NULL;
    T(GCFSEG_OK, NULL, gcfseg_mesh_set_progress(h, cb, &s));
    T(GCFSEG_OK, NULL, gcfseg_fiedler_segment(h, NULL));
    ok = ok && s.reentry_status == GCFSEG_BUSY && check_result(h, &m, 3);
    if (!ok) why("re-entry gave %s", status_name(s.reentry_status));
    gcfseg_mesh_free(h);
    mesh_clear(&m);
    return ok;
}

/* Cancelled in the middle of the Lanczos iteration (report 5 of about 30): the factor and the
 * Krylov basis built so far are freed (valgrind's leak check and ASan's LeakSanitizer would
 * report them), no result appears, and the next call succeeds. */
static int progress_cancel_mid_solve(void) {
    mesh_t m = {0};
    make_big(&m);
    gcfseg_mesh *h = mk(&m);
    cb_state s = {0};
    s.cancel_at = 5;
    int ok = h != NULL;
    T(GCFSEG_OK, NULL, gcfseg_mesh_set_progress(h, cb, &s));
    T(GCFSEG_CANCELLED, "cancelled by the progress callback during 'lanczos'", gcfseg_fiedler_segment(h, NULL));
    ok = ok && s.calls == 5 && s.last_fraction > 0.0f && s.last_fraction < 1.0f;
    size_t n;
    T(GCFSEG_NOT_READY, NULL, gcfseg_segment_count(h, &n));
    s.cancel_at = 0;
    T(GCFSEG_OK, NULL, gcfseg_fiedler_segment(h, NULL));
    ok = ok && check_result(h, &m, 3);
    gcfseg_mesh_free(h);
    mesh_clear(&m);
    return ok;
}

/* ------------------------------------------------------------------------------------------ */
/* Cases: threads                                                                             */
/* ------------------------------------------------------------------------------------------ */

#define N_WORKERS 8

typedef struct {
    const mesh_t *m;
    uint32_t weights, k;
    pthread_barrier_t *start;
    int status;
    size_t count;
    uint32_t *fl;
    double *fv;
} own_job;

static void *own_handle_worker(void *arg) {
    own_job *j = arg;
    gcfseg_mesh *h = NULL;
    j->status = (int)gcfseg_mesh_new(j->m->pos, j->m->nv, j->m->tri, j->m->nt, &h);
    pthread_barrier_wait(j->start);
    if (j->status != GCFSEG_OK) return NULL;
    gcfseg_fiedler_params p = params_k(j->k);
    p.weights = j->weights;
    j->status = (int)gcfseg_fiedler_segment(h, &p);
    gcfseg_segment_count(h, &j->count);
    j->fl = malloc(j->m->nt * sizeof *j->fl);
    j->fv = malloc(j->m->nv * sizeof *j->fv);
    gcfseg_get_labels(h, GCFSEG_FACE, j->fl, j->m->nt);
    gcfseg_get_fiedler_vector(h, j->fv, j->m->nv);
    gcfseg_mesh_free(h);
    return NULL;
}

/* 8 threads, each with its own handle (the sparse path, unit and cotangent weights, k = 2..5),
 * started together: labels and Fiedler vectors bit for bit those of one thread alone. */
static int many_threads_own_handles(void) {
    mesh_t m = {0};
    make_big(&m);
    pthread_barrier_t start;
    pthread_barrier_init(&start, NULL, N_WORKERS);
    own_job jobs[N_WORKERS], ref[N_WORKERS];
    pthread_t th[N_WORKERS];
    memset(jobs, 0, sizeof jobs);
    for (int i = 0; i < N_WORKERS; i++) {
        jobs[i].m = &m;
        jobs[i].weights = i % 2 ? GCFSEG_WEIGHTS_COTANGENT : GCFSEG_WEIGHTS_UNIT;
        jobs[i].k = 2 + (uint32_t)(i / 2) % 4;
        jobs[i].start = &start;
    }
    memcpy(ref, jobs, sizeof jobs);
    int ok = 1;
    for (int i = 0; i < N_WORKERS; i++) ok = ok && pthread_create(&th[i], NULL, own_handle_worker, &jobs[i]) == 0;
    for (int i = 0; ok && i < N_WORKERS; i++) pthread_join(th[i], NULL);
    pthread_barrier_destroy(&start);
    if (!ok) {
        why("pthread_create failed");
        mesh_clear(&m);
        return 0;
    }
    /* one thread alone, one job after the other */
    pthread_barrier_t solo;
    pthread_barrier_init(&solo, NULL, 1);
    for (int i = 0; i < N_WORKERS; i++) {
        ref[i].start = &solo;
        own_handle_worker(&ref[i]);
    }
    pthread_barrier_destroy(&solo);
    for (int i = 0; i < N_WORKERS; i++) {
        if (ok && (jobs[i].status != GCFSEG_OK || ref[i].status != GCFSEG_OK ||
                   jobs[i].count != jobs[i].k || ref[i].count != jobs[i].k)) {
            why("job %d: %s / %s, %zu / %zu segments for k = %u", i, status_name(jobs[i].status),
                status_name(ref[i].status), jobs[i].count, ref[i].count, jobs[i].k);
            ok = 0;
        }
        if (ok && (memcmp(jobs[i].fl, ref[i].fl, m.nt * sizeof *jobs[i].fl) != 0 ||
                   memcmp(jobs[i].fv, ref[i].fv, m.nv * sizeof *jobs[i].fv) != 0)) {
            why("job %d: labels or Fiedler vector differ from the single-threaded run", i);
            ok = 0;
        }
        free(jobs[i].fl);
        free(jobs[i].fv);
        free(ref[i].fl);
        free(ref[i].fv);
    }
    mesh_clear(&m);
    return ok;
}

/* Two threads on one handle. Thread A segments; its progress callback, at its first report,
 * lets thread B run and waits until B is done. B's calls on the busy handle (segment, refine,
 * count, labels, info, set_progress, set_memory_limit) all get BUSY with a message, and
 * change nothing; A then finishes with its own correct result. Free is not tried: freeing a
 * handle in use is the caller's bug (documented). */
typedef struct {
    pthread_mutex_t mu;
    pthread_cond_t cv;
    int phase; /* 0: A not yet in its callback, 1: B may run, 2: B done */
    gcfseg_mesh *h;
    int b_status[7];
    char b_message[256];
} busy_pair;

static bool busy_cb(void *user, float fraction, const char *stage) {
    (void)fraction;
    (void)stage;
    busy_pair *bp = user;
    pthread_mutex_lock(&bp->mu);
    if (bp->phase == 0) {
        bp->phase = 1;
        pthread_cond_broadcast(&bp->cv);
        while (bp->phase != 2) pthread_cond_wait(&bp->cv, &bp->mu);
    }
    pthread_mutex_unlock(&bp->mu);
    return true;
}

static void *busy_b(void *arg) {
    busy_pair *bp = arg;
    pthread_mutex_lock(&bp->mu);
    while (bp->phase != 1) pthread_cond_wait(&bp->cv, &bp->mu);
    pthread_mutex_unlock(&bp->mu);
    gcfseg_fiedler_params p = params_k(2);
    size_t n = 0;
    uint32_t l[1];
    gcfseg_mesh_stats st = {.struct_size = sizeof(gcfseg_mesh_stats)};
    bp->b_status[0] = (int)gcfseg_fiedler_segment(bp->h, &p);
    gcfseg_last_error_message(bp->b_message, sizeof bp->b_message);
    bp->b_status[1] = (int)gcfseg_fiedler_refine(bp->h, 0, &p);
    bp->b_status[2] = (int)gcfseg_segment_count(bp->h, &n);
    bp->b_status[3] = (int)gcfseg_get_labels(bp->h, GCFSEG_FACE, l, 1);
    bp->b_status[4] = (int)gcfseg_mesh_info(bp->h, &st);
    bp->b_status[5] = (int)gcfseg_mesh_set_progress(bp->h, NULL, NULL);
    bp->b_status[6] = (int)gcfseg_mesh_set_memory_limit(bp->h, 1);
    pthread_mutex_lock(&bp->mu);
    bp->phase = 2;
    pthread_cond_broadcast(&bp->cv);
    pthread_mutex_unlock(&bp->mu);
    return NULL;
}

static int two_threads_one_handle(void) {
    mesh_t m = {0};
    make_big(&m);
    busy_pair bp;
    memset(&bp, 0, sizeof bp);
    pthread_mutex_init(&bp.mu, NULL);
    pthread_cond_init(&bp.cv, NULL);
    bp.h = mk(&m);
    int ok = bp.h != NULL;
    gcfseg_mesh *h = bp.h;
    T(GCFSEG_OK, NULL, gcfseg_mesh_set_progress(h, busy_cb, &bp));
    pthread_t b;
    ok = ok && pthread_create(&b, NULL, busy_b, &bp) == 0;
    gcfseg_fiedler_params p = params_k(3);
    T(GCFSEG_OK, NULL, gcfseg_fiedler_segment(h, &p)); /* thread A: this one */
    if (ok) pthread_join(b, NULL);
    for (int i = 0; ok && i < 7; i++) {
        if (bp.b_status[i] != GCFSEG_BUSY) {
            why("thread B's call %d returned %s, expected BUSY", i, status_name(bp.b_status[i]));
            ok = 0;
        }
    }
    if (ok && !strstr(bp.b_message, "another call is running on this mesh handle")) {
        why("thread B's message \"%s\" does not say the handle is in use", bp.b_message);
        ok = 0;
    }
    /* A's result is intact: k = 3, and B's memory limit of 1 byte was not applied */
    ok = ok && check_result(h, &m, 3);
    T(GCFSEG_OK, NULL, gcfseg_mesh_set_progress(h, NULL, NULL));
    T(GCFSEG_OK, NULL, gcfseg_fiedler_segment(h, &p));
    gcfseg_mesh_free(h);
    pthread_mutex_destroy(&bp.mu);
    pthread_cond_destroy(&bp.cv);
    mesh_clear(&m);
    return ok;
}

/* Two threads hammer one handle without any synchronisation (segment with k = 2 or 3, read the
 * labels): every call returns OK or BUSY, and whatever a reader gets after an OK is a whole
 * segmentation (labels within its count), never a mix. */
typedef struct {
    gcfseg_mesh *h;
    const mesh_t *m;
    uint32_t k;
    int ok_calls, busy_calls, bad;
    char bad_what[200];
} hammer_job;

static void *hammer(void *arg) {
    hammer_job *j = arg;
    gcfseg_fiedler_params p = params_k(j->k);
    uint32_t *fl = malloc(j->m->nt * sizeof *fl);
    for (int it = 0; it < 12 && !j->bad; it++) {
        int s = (int)gcfseg_fiedler_segment(j->h, &p);
        if (s == GCFSEG_BUSY) {
            j->busy_calls++;
            continue;
        }
        if (s != GCFSEG_OK) {
            j->bad = 1;
            snprintf(j->bad_what, sizeof j->bad_what, "segment returned %s", status_name(s));
            break;
        }
        j->ok_calls++;
        s = (int)gcfseg_get_labels(j->h, GCFSEG_FACE, fl, j->m->nt);
        if (s == GCFSEG_BUSY) continue;
        uint32_t max = 0;
        for (size_t f = 0; f < j->m->nt; f++) max = fl[f] > max ? fl[f] : max;
        /* the other thread may have replaced the result in between: 2 or 3 segments */
        if (s != GCFSEG_OK || (max != 1 && max != 2)) {
            j->bad = 1;
            snprintf(j->bad_what, sizeof j->bad_what, "labels: %s, largest label %u", status_name(s), max);
        }
    }
    free(fl);
    return NULL;
}

static int two_threads_hammer_one_handle(void) {
    mesh_t m = {0};
    make_big(&m);
    gcfseg_mesh *h = mk(&m);
    int ok = h != NULL;
    hammer_job a = {h, &m, 2, 0, 0, 0, ""}, b = {h, &m, 3, 0, 0, 0, ""};
    pthread_t ta, tb;
    ok = ok && pthread_create(&ta, NULL, hammer, &a) == 0 && pthread_create(&tb, NULL, hammer, &b) == 0;
    if (ok) {
        pthread_join(ta, NULL);
        pthread_join(tb, NULL);
    }
    if (ok && (a.bad || b.bad)) {
        why("%s%s", a.bad_what, b.bad_what);
        ok = 0;
    }
    if (ok && a.ok_calls + b.ok_calls == 0) {
        why("no call succeeded");
        ok = 0;
    }
    /* the final result is one of the two, whole */
    size_t count = count_of(h);
    ok = ok && (count == 2 || count == 3) && check_result(h, &m, count);
    gcfseg_mesh_free(h);
    mesh_clear(&m);
    return ok;
}

/* ------------------------------------------------------------------------------------------ */
/* Cases: memory limit                                                                        */
/* ------------------------------------------------------------------------------------------ */

/* Dense path (122 vertices): needs exactly 3 n^2 doubles; the message says how much, and
 * that very limit is enough. */
static int memory_limit_dense_exact(void) {
    WITH_FRESH(T(GCFSEG_OK, NULL, gcfseg_mesh_set_memory_limit(h, 1));
               T(GCFSEG_TOO_LARGE, "needs 357216 bytes, over the memory limit of 1 bytes",
                 gcfseg_fiedler_segment(h, NULL));
               size_t need = needed_from_message("needs ");
               T(GCFSEG_OK, NULL, gcfseg_mesh_set_memory_limit(h, need - 1));
               T(GCFSEG_TOO_LARGE, "memory limit", gcfseg_fiedler_segment(h, NULL));
               T(GCFSEG_OK, NULL, gcfseg_mesh_set_memory_limit(h, need));
               T(GCFSEG_OK, NULL, gcfseg_fiedler_segment(h, NULL));)
}

/* Sparse path (578 vertices): the Krylov basis is refused before anything is built, then the
 * factor after the symbolic analysis; the totals in the messages are enough. */
static int memory_limit_sparse_steps(void) {
    mesh_t m = {0};
    make_big(&m);
    gcfseg_mesh *h = mk(&m);
    int ok = h != NULL;
    T(GCFSEG_OK, NULL, gcfseg_mesh_set_memory_limit(h, 1000));
    T(GCFSEG_TOO_LARGE, "the Krylov basis of a 578-vertex component needs", gcfseg_fiedler_segment(h, NULL));
    size_t basis = needed_from_message("needs ");
    ok = ok && basis > 1000;
    T(GCFSEG_OK, NULL, gcfseg_mesh_set_memory_limit(h, basis));
    T(GCFSEG_TOO_LARGE, "the Cholesky factor of a 578-vertex component needs", gcfseg_fiedler_segment(h, NULL));
    size_t total = needed_from_message("Krylov basis: ");
    ok = ok && total > basis;
    T(GCFSEG_OK, NULL, gcfseg_mesh_set_memory_limit(h, total - 1));
    T(GCFSEG_TOO_LARGE, "Cholesky factor", gcfseg_fiedler_segment(h, NULL));
    T(GCFSEG_OK, NULL, gcfseg_mesh_set_memory_limit(h, total));
    T(GCFSEG_OK, NULL, gcfseg_fiedler_segment(h, NULL));
    ok = ok && check_result(h, &m, 3);
    gcfseg_mesh_free(h);
    mesh_clear(&m);
    return ok;
}

/* A refused computation keeps the earlier results; the default limit comes back with 0. */
static int memory_limit_keeps_results(void) {
    WITH_FRESH(T(GCFSEG_OK, NULL, gcfseg_fiedler_segment(h, NULL));
               gcfseg_fiedler_params p = params_k(2); p.weights = GCFSEG_WEIGHTS_COTANGENT;
               T(GCFSEG_OK, NULL, gcfseg_mesh_set_memory_limit(h, 10));
               T(GCFSEG_TOO_LARGE, "memory limit of 10 bytes", gcfseg_fiedler_segment(h, &p));
               ok = ok && check_result(h, &m, 3);
               T(GCFSEG_OK, NULL, gcfseg_mesh_set_memory_limit(h, 0));
               T(GCFSEG_OK, NULL, gcfseg_fiedler_segment(h, &p)); ok = ok && check_result(h, &m, 2);)
}

/* ------------------------------------------------------------------------------------------ */
/* Cases: the GCF API                                                                         */
/* ------------------------------------------------------------------------------------------ */

static gcfseg_gcf_params gcf_k(uint32_t k) {
    gcfseg_gcf_params p;
    memset(&p, 0xA5, sizeof p);
    gcfseg_gcf_params_default(&p);
    p.k = k;
    p.iterations = 2; /* a short flow: these cases are about the boundary, not the metric */
    return p;
}

static int gcf_params_default_null(void) {
    EXPECT(GCFSEG_NULL_POINTER, "params is NULL", (gcfseg_gcf_params_default)(NULL));
    EXPECT(GCFSEG_NULL_POINTER, "params is NULL", gcfseg_gcf_params_default_sized(NULL, 64));
    unsigned char buf[sizeof(gcfseg_gcf_params) + 16];
    memset(buf, 0xA5, sizeof buf);
    EXPECT(GCFSEG_OK, NULL, gcfseg_gcf_params_default_sized((gcfseg_gcf_params *)(void *)buf, 16));
    for (size_t i = 16; i < sizeof buf; i++) REQUIRE(buf[i] == 0xA5);
    return 1;
}

/* GCF with k above the vertex count, or more than a 1-dimensional embedding
 * allows: best effort, with a warning. */
static int gcf_k_more_than_the_mesh_allows(void) {
    WITH_FRESH(gcfseg_gcf_params p = gcf_k(UINT32_MAX);
               T(GCFSEG_OK, NULL, gcfseg_gcf_segment(h, &p));
               g_gcf_result = 1; ok = ok && check_result(h, &m, 0); g_gcf_result = 0;
               ok = ok && WARNED(h, "k = 4294967295 is more than the mesh allows: the mesh has only 122 vertices");
               p = gcf_k(6); p.dims = 1;
               T(GCFSEG_OK, NULL, gcfseg_gcf_segment(h, &p));
               g_gcf_result = 1; ok = ok && check_result(h, &m, 0) && count_of(h) < 6; g_gcf_result = 0;
               ok = ok && WARNED(h, "the 1-dimensional embedding of the mesh has only");)
}

static int gcf_bad_params(void) {
    WITH_FRESH(gcfseg_gcf_params p;
               p = gcf_k(3); p.initial_metric = 99;
               T(GCFSEG_INVALID_ARGUMENT, "initial_metric", gcfseg_gcf_segment(h, &p));
               p = gcf_k(3); p.mode = 7;
               T(GCFSEG_INVALID_ARGUMENT, "mode", gcfseg_gcf_segment(h, &p));
               p = gcf_k(3); p.time_step = NAN;
               T(GCFSEG_INVALID_ARGUMENT, "time_step", gcfseg_compute_gcf_metric(h, &p));
               p = gcf_k(3); p.tolerance = -1;
               T(GCFSEG_INVALID_ARGUMENT, "tolerance", gcfseg_compute_gcf_metric(h, &p));
               p = gcf_k(3); p.sigma = INFINITY;
               T(GCFSEG_INVALID_ARGUMENT, "sigma", gcfseg_gcf_segment(h, &p));
               p = gcf_k(3); p.struct_size = 0;
               T(GCFSEG_INVALID_ARGUMENT, "struct_size", gcfseg_gcf_segment(h, &p));
               p = gcf_k(3); p.struct_size = sizeof p + 8;
               T(GCFSEG_INVALID_ARGUMENT, "struct_size", gcfseg_compute_gcf_metric(h, &p));
               size_t n; T(GCFSEG_NOT_READY, NULL, gcfseg_segment_count(h, &n));)
}

static int gcf_weights_without_metric(void) {
    WITH_FRESH(gcfseg_fiedler_params p = params_k(2); p.weights = GCFSEG_WEIGHTS_GCF;
               T(GCFSEG_NOT_READY, "gcfseg_compute_gcf_metric", gcfseg_fiedler_segment(h, &p));)
}

static int gcf_null_handle_and_buffers(void) {
    gcfseg_gcf_params p = gcf_k(2);
    double d[4];
    EXPECT(GCFSEG_NULL_POINTER, "mesh is NULL", gcfseg_compute_gcf_metric(NULL, &p));
    EXPECT(GCFSEG_NULL_POINTER, "mesh is NULL", gcfseg_gcf_segment(NULL, &p));
    EXPECT(GCFSEG_NULL_POINTER, "mesh is NULL", gcfseg_gcf_distance(NULL, 0, &p, d, 4));
    return 1;
}

static int gcf_distance_bad_source_and_buffer(void) {
    WITH_FRESH(gcfseg_gcf_params p = gcf_k(2); double *d = malloc(m.nv * sizeof *d);
               T(GCFSEG_INVALID_ARGUMENT, "vertex", gcfseg_gcf_distance(h, (uint32_t)m.nv, &p, d, m.nv));
               T(GCFSEG_INVALID_ARGUMENT, "vertex", gcfseg_gcf_distance(h, UINT32_MAX, &p, d, m.nv));
               T(GCFSEG_BUFFER_TOO_SMALL, "buffer holds 3", gcfseg_gcf_distance(h, 0, &p, d, 3));
               T(GCFSEG_NULL_POINTER, "out", gcfseg_gcf_distance(h, 0, &p, NULL, m.nv));
               T(GCFSEG_OK, NULL, gcfseg_gcf_distance(h, 0, &p, d, m.nv));
               for (size_t v = 0; ok && v < m.nv; v++) ok = isfinite(d[v]) && d[v] >= 0;
               free(d);)
}

/* The exact metric needs 8 n^2 bytes per component: refused with the size, before allocating. */
static int gcf_exact_metric_memory_limit(void) {
    WITH_FRESH(gcfseg_gcf_params p = gcf_k(3); p.mode = GCFSEG_MODE_EXACT;
               T(GCFSEG_OK, NULL, gcfseg_mesh_set_memory_limit(h, 1000));
               T(GCFSEG_TOO_LARGE, "in exact mode needs 119072 bytes (8 bytes \xc3\x97 n\xc2\xb2 per component), over the memory limit of 1000 bytes",
                 gcfseg_compute_gcf_metric(h, &p));
               T(GCFSEG_OK, NULL, gcfseg_mesh_set_memory_limit(h, 119071));
               T(GCFSEG_TOO_LARGE, "needs 119072 bytes", gcfseg_compute_gcf_metric(h, &p));
               T(GCFSEG_OK, NULL, gcfseg_mesh_set_memory_limit(h, 1000));
               T(GCFSEG_TOO_LARGE, "memory limit", gcfseg_gcf_segment(h, &p));
               size_t n; T(GCFSEG_NOT_READY, NULL, gcfseg_segment_count(h, &n));
               T(GCFSEG_OK, NULL, gcfseg_mesh_set_memory_limit(h, 0));
               T(GCFSEG_OK, NULL, gcfseg_gcf_segment(h, &p));
               g_gcf_result = 1; ok = ok && check_result(h, &m, 3); g_gcf_result = 0;)
}

/* Cancelled during the metric at once: CANCELLED, nothing stored; then it works. */
static int gcf_cancel_at_once(void) {
    mesh_t m = {0};
    make_capsule(&m);
    gcfseg_mesh *h = mk(&m);
    cb_state s = {0};
    s.cancel_at = 1;
    int ok = h != NULL;
    gcfseg_gcf_params p = gcf_k(3);
    T(GCFSEG_OK, NULL, gcfseg_mesh_set_progress(h, cb, &s));
    T(GCFSEG_CANCELLED, "cancelled by the progress callback", gcfseg_gcf_segment(h, &p));
    size_t n;
    T(GCFSEG_NOT_READY, NULL, gcfseg_segment_count(h, &n));
    gcfseg_fiedler_params fp = params_k(2);
    fp.weights = GCFSEG_WEIGHTS_GCF;
    s.cancel_at = 0;
    T(GCFSEG_NOT_READY, "gcfseg_compute_gcf_metric", gcfseg_fiedler_segment(h, &fp)); /* no metric kept */
    T(GCFSEG_OK, NULL, gcfseg_gcf_segment(h, &p));
    g_gcf_result = 1;
    ok = ok && check_result(h, &m, 3);
    g_gcf_result = 0;
    T(GCFSEG_OK, NULL, gcfseg_fiedler_segment(h, &fp));
    ok = ok && check_result(h, &m, 2);
    gcfseg_mesh_free(h);
    mesh_clear(&m);
    return ok;
}

/* Odd meshes through GCF: several components (k per component), unreferenced vertices,
 * degenerate and duplicate faces: accepted, the documented result. */
static int gcf_odd_mesh(void) {
    mesh_t m = {0};
    vtx(&m, 9, 9, 9); /* unreferenced (the capsule's indices start at 1) */
    make_capsule(&m);
    tri(&m, m.tri[0], m.tri[1], m.tri[2]); /* duplicate */
    tri(&m, m.tri[3], m.tri[3], m.tri[4]); /* repeated index */
    add_tet(&m, 20, 0, 0);
    gcfseg_mesh *h = mk(&m);
    int ok = h != NULL;
    gcfseg_gcf_params p = gcf_k(2);
    T(GCFSEG_OK, NULL, gcfseg_gcf_segment(h, &p));
    g_gcf_result = 1;
    ok = ok && check_result(h, &m, 0);
    g_gcf_result = 0;
    size_t count = count_of(h);
    /* k per component, but a cluster that labels no face is merged: 2 on the capsule and 1 or
     * 2 on the tetrahedron, every segment with at least one face. */
    if (ok && count != 3 && count != 4) {
        why("%zu segments, expected 2 + 1 or 2 + 2", count);
        ok = 0;
    }
    if (ok) {
        uint32_t *fl = calloc(m.nt, sizeof *fl);
        int *seen = calloc(count, sizeof *seen);
        if (!fl || !seen || gcfseg_get_labels(h, GCFSEG_FACE, fl, m.nt) != GCFSEG_OK) {
            why("face labels unavailable");
            ok = 0;
        } else {
            for (size_t f = 0; f < m.nt; f++)
                if (fl[f] < count) seen[fl[f]] = 1;
            for (size_t l = 0; l < count; l++)
                if (!seen[l]) {
                    why("segment %zu labels no face", l);
                    ok = 0;
                }
        }
        free(fl);
        free(seen);
    }
    gcfseg_mesh_free(h);
    mesh_clear(&m);
    return ok;
}

/* ---- GCF automatic k ----------------------------------------------------------------- */

/* The GCF evidence getters misused: NOT_READY before a GCF segmentation and after a Fiedler
 * one, NULL, a component that does not exist, a short struct or capacity. */
static int gcf_spectrum_misuse(void) {
    mesh_t m = {0};
    gcfseg_mesh *h = fresh_capsule(&m);
    int ok = h != NULL;
    gcfseg_gcf_spectrum sp = {.struct_size = sizeof(gcfseg_gcf_spectrum)};
    size_t nc = 0;
    T(GCFSEG_NOT_READY, "gcfseg_gcf_segment", gcfseg_get_gcf_spectrum(h, 0, &sp));
    T(GCFSEG_NOT_READY, "gcfseg_gcf_segment", gcfseg_gcf_component_count(h, &nc));
    gcfseg_gcf_params p = gcf_k(0);
    T(GCFSEG_OK, NULL, gcfseg_gcf_segment(h, &p));
    T(GCFSEG_OK, NULL, gcfseg_gcf_component_count(h, &nc));
    ok = ok && nc == 1;
    T(GCFSEG_INVALID_ARGUMENT,
      "component 18446744073709551615 does not exist: the last GCF segmentation has 1 components",
      gcfseg_get_gcf_spectrum(h, SIZE_MAX, &sp));
    T(GCFSEG_NULL_POINTER, "spectrum is NULL", gcfseg_get_gcf_spectrum(h, 0, NULL));
    T(GCFSEG_NULL_POINTER, "out is NULL", gcfseg_gcf_component_count(h, NULL));
    T(GCFSEG_NULL_POINTER, "mesh is NULL", gcfseg_get_gcf_spectrum(NULL, 0, &sp));
    double ev[2];
    sp.eigenvalues = ev;
    sp.capacity = 2;
    T(GCFSEG_BUFFER_TOO_SMALL, "spectrum.capacity needs 11 entries but the buffer holds 2",
      gcfseg_get_gcf_spectrum(h, 0, &sp));
    ok = ok && sp.n_eigenvalues == 11 && sp.automatic_k >= 2; /* the scalars were written */
    sp.struct_size = 0;
    T(GCFSEG_INVALID_ARGUMENT, "struct_size", gcfseg_get_gcf_spectrum(h, 0, &sp));
    /* A struct of an older caller (struct_size and n_vertices only): written up to its size,
     * nothing after it. */
    size_t older[3] = {2 * sizeof(size_t), 0, 777};
    T(GCFSEG_OK, NULL, gcfseg_get_gcf_spectrum(h, 0, (gcfseg_gcf_spectrum *)(void *)older));
    ok = ok && older[1] == m.nv && older[2] == 777;
    gcfseg_fiedler_params fp = params_k(2);
    T(GCFSEG_OK, NULL, gcfseg_fiedler_segment(h, &fp));
    sp.struct_size = sizeof sp;
    sp.eigenvalues = NULL;
    T(GCFSEG_NOT_READY, "not made by gcfseg_gcf_segment", gcfseg_get_gcf_spectrum(h, 0, &sp));
    gcfseg_mesh_free(h);
    mesh_clear(&m);
    return ok;
}

/* k = 0 on the odd mesh of gcf_odd_mesh (capsule + tetrahedron, unreferenced vertex, duplicate
 * face, repeated index): each component chooses its own k, at most its vertex count. */
static int gcf_automatic_k_odd_mesh(void) {
    mesh_t m = {0};
    vtx(&m, 9, 9, 9);
    make_capsule(&m);
    tri(&m, m.tri[0], m.tri[1], m.tri[2]);
    tri(&m, m.tri[3], m.tri[3], m.tri[4]);
    add_tet(&m, 20, 0, 0);
    gcfseg_mesh *h = mk(&m);
    int ok = h != NULL;
    gcfseg_gcf_params p = gcf_k(0);
    T(GCFSEG_OK, NULL, gcfseg_gcf_segment(h, &p));
    g_gcf_result = 1;
    ok = ok && check_result(h, &m, 0);
    g_gcf_result = 0;
    size_t nc = 0;
    T(GCFSEG_OK, NULL, gcfseg_gcf_component_count(h, &nc));
    if (ok && nc != 2) {
        why("%zu components, expected 2", nc);
        ok = 0;
    }
    size_t sizes[2] = {0, 0}, ks = 0;
    for (size_t c = 0; ok && c < nc; c++) {
        gcfseg_gcf_spectrum sp = {.struct_size = sizeof(gcfseg_gcf_spectrum)};
        T(GCFSEG_OK, NULL, gcfseg_get_gcf_spectrum(h, c, &sp));
        sizes[c] = sp.n_vertices;
        ks += sp.k;
        if (ok && !(sp.automatic_k <= sp.k && sp.automatic_k >= 2 && sp.k <= sp.n_vertices &&
                    sp.n_eigenvalues >= 1 && sp.n_eigenvalues <= sp.max_k + 1)) {
            why("component %zu: k %zu, automatic %zu, %zu vertices, %zu eigenvalues", c, sp.k,
                sp.automatic_k, sp.n_vertices, sp.n_eigenvalues);
            ok = 0;
        }
    }
    /* Components in order of their smallest vertex: the capsule (vertices 1..), the tet. */
    if (ok && !(sizes[0] == m.nv - 5 && sizes[1] == 4)) {
        why("component sizes %zu and %zu", sizes[0], sizes[1]);
        ok = 0;
    }
    /* Segments: at most the clusters asked for (clusters without a face are merged). */
    size_t count = count_of(h);
    if (ok && (count < 2 || count > ks)) {
        why("%zu segments for %zu clusters", count, ks);
        ok = 0;
    }
    gcfseg_mesh_free(h);
    mesh_clear(&m);
    return ok;
}

/* ------------------------------------------------------------------------------------------ */
/* Cases: quality, peaks, segment export, remeshing, homogenised segmentations                */
/* ------------------------------------------------------------------------------------------ */

/* Quick remeshing parameters for the capsule (about 500 faces, 3 rounds), so that the cases
 * stay light under valgrind. */
static gcfseg_remesh_params rp_fast(void) {
    gcfseg_remesh_params rp;
    memset(&rp, 0xA5, sizeof rp);
    gcfseg_remesh_params_default(&rp);
    rp.target_edge_length = 0.4;
    rp.iterations = 3;
    return rp;
}

static gcfseg_quality quality_struct(void) {
    gcfseg_quality q = {.struct_size = sizeof(gcfseg_quality)};
    return q;
}

static int compare_null_arguments(void) {
    WITH_FRESH(uint32_t *a = calloc(m.nt, sizeof *a); gcfseg_quality q = quality_struct();
               T(GCFSEG_NULL_POINTER, "mesh is NULL", gcfseg_compare_segmentations(NULL, a, a, m.nt, &q));
               T(GCFSEG_NULL_POINTER, "out is NULL", gcfseg_compare_segmentations(h, a, a, m.nt, NULL));
               T(GCFSEG_NULL_POINTER, "labels_a is NULL but its length is", gcfseg_compare_segmentations(h, NULL, a, m.nt, &q));
               T(GCFSEG_NULL_POINTER, "labels_b is NULL", gcfseg_compare_segmentations(h, a, NULL, m.nt, &q));
               free(a);)
}

/* A count other than the mesh's faces is refused before either array is read (1-entry arrays
 * with SIZE_MAX: a read would be out of bounds under ASan and valgrind). */
static int compare_wrong_face_count(void) {
    WITH_FRESH(uint32_t one[1] = {0}; gcfseg_quality q = quality_struct();
               T(GCFSEG_INVALID_ARGUMENT, "but the mesh has 240 faces", gcfseg_compare_segmentations(h, one, one, m.nt - 1, &q));
               T(GCFSEG_INVALID_ARGUMENT, "n_faces = 241", gcfseg_compare_segmentations(h, one, one, m.nt + 1, &q));
               T(GCFSEG_INVALID_ARGUMENT, "give one label per face", gcfseg_compare_segmentations(h, one, one, SIZE_MAX, &q));
               T(GCFSEG_INVALID_ARGUMENT, "n_faces = 0", gcfseg_compare_segmentations(h, NULL, NULL, 0, &q));)
}

/* struct_size 0 refused; a short struct written up to its size only; a longer one up to
 * sizeof(gcfseg_quality). */
static int compare_struct_sizes(void) {
    WITH_FRESH(uint32_t *a = calloc(m.nt, sizeof *a); uint32_t *b = calloc(m.nt, sizeof *b);
               for (size_t f = 0; f < m.nt; f++) b[f] = f < m.nt / 2;
               unsigned char buf[sizeof(gcfseg_quality) + 32];
               memset(buf, 0xA5, sizeof buf); *(size_t *)(void *)buf = 0;
               T(GCFSEG_INVALID_ARGUMENT, "out.struct_size is 0", gcfseg_compare_segmentations(h, a, b, m.nt, (gcfseg_quality *)(void *)buf));
               memset(buf, 0xA5, sizeof buf); *(size_t *)(void *)buf = 24;
               T(GCFSEG_OK, NULL, gcfseg_compare_segmentations(h, a, b, m.nt, (gcfseg_quality *)(void *)buf));
               for (size_t i = 24; ok && i < sizeof buf; i++) ok = buf[i] == 0xA5;
               if (!ok) why("a 24-byte gcfseg_quality written past its size");
               memset(buf, 0xA5, sizeof buf); *(size_t *)(void *)buf = sizeof buf;
               T(GCFSEG_OK, NULL, gcfseg_compare_segmentations(h, a, b, m.nt, (gcfseg_quality *)(void *)buf));
               ok = ok && *(size_t *)(void *)buf == sizeof(gcfseg_quality);
               for (size_t i = sizeof(gcfseg_quality); ok && i < sizeof buf; i++) ok = buf[i] == 0xA5;
               if (!ok) why("a long gcfseg_quality: struct_size not sizeof, or written past it");
               free(a); free(b);)
}

/* Labels are any uint32 values (only equality matters): UINT32_MAX and GCFSEG_NO_LABEL among
 * them; a relabelling is identical; all measures in range. */
static int compare_any_label_values(void) {
    WITH_FRESH(uint32_t *a = malloc(m.nt * sizeof *a); uint32_t *b = malloc(m.nt * sizeof *b);
               for (size_t f = 0; f < m.nt; f++) {
                   a[f] = f < m.nt / 3 ? UINT32_MAX : (f < 2 * m.nt / 3 ? 7u : 0u);
                   b[f] = f < m.nt / 3 ? 0u : (f < 2 * m.nt / 3 ? GCFSEG_NO_LABEL - 1 : 12345u);
               }
               gcfseg_quality q = quality_struct();
               T(GCFSEG_OK, NULL, gcfseg_compare_segmentations(h, a, b, m.nt, &q));
               ok = ok && q.rand_index_error == 0 && q.hamming_distance == 0 && q.gce == 0 &&
                    q.lce == 0 && q.cut_discrepancy == 0 && q.n_segments_a == 3 && q.n_segments_b == 3;
               for (size_t f = 0; f < m.nt; f++) b[f] = (uint32_t)(f % 5);
               T(GCFSEG_OK, NULL, gcfseg_compare_segmentations(h, a, b, m.nt, &q));
               ok = ok && q.rand_index_error > 0 && q.rand_index_error <= 1 && q.hamming_distance > 0 &&
                    q.hamming_distance <= 1 && q.gce >= 0 && q.gce <= 1 && q.lce >= 0 && q.lce <= q.gce &&
                    q.cut_discrepancy > 0 && isfinite(q.cut_discrepancy);
               if (!ok) why("measures: RI %g Hamming %g GCE %g LCE %g CD %g", q.rand_index_error,
                            q.hamming_distance, q.gce, q.lce, q.cut_discrepancy);
               free(a); free(b);)
}

/* Odd meshes: every face degenerate (zero area: the area weights fall back to counts), and a
 * cut on one component compared with none there (cut discrepancy +inf, as documented). */
static int compare_odd_meshes(void) {
    mesh_t m = {0};
    for (int i = 0; i < 4; i++) vtx(&m, 0.5, 0.5, 0.5);
    tri(&m, 0, 1, 2);
    tri(&m, 0, 2, 3);
    tri(&m, 0, 3, 1);
    gcfseg_mesh *h = mk(&m);
    int ok = h != NULL;
    uint32_t a[3] = {0, 0, 1}, b[3] = {0, 1, 1};
    gcfseg_quality q = quality_struct();
    T(GCFSEG_OK, NULL, gcfseg_compare_segmentations(h, a, b, 3, &q));
    ok = ok && isfinite(q.rand_index_error) && isfinite(q.hamming_distance) && q.hamming_distance > 0 &&
         q.cut_discrepancy == 0; /* coincident: every distance 0 */
    gcfseg_mesh_free(h);
    mesh_clear(&m);
    add_tet(&m, 0, 0, 0);
    add_tet(&m, 5, 0, 0);
    h = mk(&m);
    ok = ok && h != NULL;
    uint32_t c[8] = {0, 0, 1, 1, 2, 2, 2, 2}, d[8] = {0, 0, 0, 0, 1, 1, 2, 2};
    T(GCFSEG_OK, NULL, gcfseg_compare_segmentations(h, c, d, 8, &q));
    ok = ok && isinf(q.cut_discrepancy) && q.cut_discrepancy > 0 && isfinite(q.hamming_distance);
    if (!ok) why("odd meshes: RI %g Hamming %g CD %g", q.rand_index_error, q.hamming_distance, q.cut_discrepancy);
    gcfseg_mesh_free(h);
    mesh_clear(&m);
    /* Coordinates x 1e300 and x 1e-310: the same measures as the unscaled capsule (the cut
     * discrepancy was inf / inf = NaN at 1e300: found by the fuzz loop). */
    make_capsule(&m);
    uint32_t *la = malloc(m.nt * sizeof *la), *lb = malloc(m.nt * sizeof *lb);
    for (size_t f = 0; f < m.nt; f++) {
        la[f] = (uint32_t)(f * 3 / m.nt);
        lb[f] = (uint32_t)((f + 7) * 2 / (m.nt + 7));
    }
    h = mk(&m);
    gcfseg_quality q0 = quality_struct();
    T(GCFSEG_OK, NULL, gcfseg_compare_segmentations(h, la, lb, m.nt, &q0));
    gcfseg_mesh_free(h);
    for (int big = 0; ok && big < 2; big++) {
        mesh_t s = {0};
        make_capsule(&s);
        for (size_t i = 0; i < 3 * s.nv; i++) s.pos[i] *= big ? 1e300 : 1e-310;
        h = mk(&s);
        T(GCFSEG_OK, NULL, gcfseg_compare_segmentations(h, la, lb, s.nt, &q));
        ok = ok && isfinite(q.cut_discrepancy) && fabs(q.cut_discrepancy - q0.cut_discrepancy) < 1e-9 * q0.cut_discrepancy &&
             q.rand_index_error == q0.rand_index_error && fabs(q.hamming_distance - q0.hamming_distance) < 1e-9;
        if (!ok) why("scaled by %s: CD %g (unscaled %g), Hamming %g (%g)", big ? "1e300" : "1e-310", q.cut_discrepancy,
                     q0.cut_discrepancy, q.hamming_distance, q0.hamming_distance);
        gcfseg_mesh_free(h);
        mesh_clear(&s);
    }
    free(la);
    free(lb);
    mesh_clear(&m);
    return ok;
}

static gcfseg_fiedler_peaks peaks_struct(void) {
    gcfseg_fiedler_peaks pk = {.struct_size = sizeof(gcfseg_fiedler_peaks)};
    return pk;
}

/* Not ready before a segmentation, after a GCF one and after a cancelled first one; an
 * unknown component; a NULL struct; struct_size 0. */
static int peaks_not_ready_and_bad_arguments(void) {
    WITH_FRESH(gcfseg_fiedler_peaks pk = peaks_struct();
               T(GCFSEG_NOT_READY, "no segmentation yet", gcfseg_get_fiedler_peaks(h, 0, &pk));
               gcfseg_gcf_params gp = gcf_k(2);
               T(GCFSEG_OK, NULL, gcfseg_gcf_segment(h, &gp));
               T(GCFSEG_NOT_READY, "gcfseg_gcf_segment, which has no Fiedler vector", gcfseg_get_fiedler_peaks(h, 0, &pk));
               T(GCFSEG_OK, NULL, gcfseg_fiedler_segment(h, NULL));
               T(GCFSEG_INVALID_ARGUMENT, "component 1 does not exist", gcfseg_get_fiedler_peaks(h, 1, &pk));
               T(GCFSEG_INVALID_ARGUMENT, "does not exist", gcfseg_get_fiedler_peaks(h, SIZE_MAX, &pk));
               T(GCFSEG_NULL_POINTER, "peaks is NULL", gcfseg_get_fiedler_peaks(h, 0, NULL));
               T(GCFSEG_NULL_POINTER, "mesh is NULL", gcfseg_get_fiedler_peaks(NULL, 0, &pk));
               pk.struct_size = 0;
               T(GCFSEG_INVALID_ARGUMENT, "struct_size", gcfseg_get_fiedler_peaks(h, 0, &pk));)
}

/* A capacity below the number of peaks: BUFFER_TOO_SMALL, the scalars filled, the arrays
 * untouched; the right capacity fills them, prominences non-increasing. */
static int peaks_capacity_too_small(void) {
    WITH_FRESH(gcfseg_fiedler_peaks pk = peaks_struct();
               T(GCFSEG_OK, NULL, gcfseg_fiedler_segment(h, NULL));
               T(GCFSEG_OK, NULL, gcfseg_get_fiedler_peaks(h, 0, &pk));
               size_t n = pk.n_peaks; ok = ok && n >= 2 && pk.peak_rule_k >= 1 && pk.automatic_k == 0;
               uint32_t *pos = malloc((n + 1) * sizeof *pos); double *pr = malloc((n + 1) * sizeof *pr);
               for (size_t i = 0; i <= n; i++) { pos[i] = 0xDEADu; pr[i] = -7.0; }
               pk = peaks_struct(); pk.capacity = n - 1; pk.positions = pos; pk.prominences = pr;
               T(GCFSEG_BUFFER_TOO_SMALL, "peaks.capacity needs", gcfseg_get_fiedler_peaks(h, 0, &pk));
               ok = ok && pk.n_peaks == n && pk.level > 0;
               for (size_t i = 0; ok && i <= n; i++) ok = pos[i] == 0xDEADu && pr[i] == -7.0;
               pk.capacity = n;
               T(GCFSEG_OK, NULL, gcfseg_get_fiedler_peaks(h, 0, &pk));
               for (size_t i = 1; ok && i < n; i++) ok = pr[i] <= pr[i - 1];
               ok = ok && pos[n] == 0xDEADu && pr[n] == -7.0;
               free(pos); free(pr);)
}

static gcfseg_segment_mesh segment_mesh_struct(void) {
    gcfseg_segment_mesh sm = {.struct_size = sizeof(gcfseg_segment_mesh)};
    return sm;
}

static gcfseg_boundaries boundaries_struct(void) {
    gcfseg_boundaries bd = {.struct_size = sizeof(gcfseg_boundaries)};
    return bd;
}

/* Not ready before a segmentation and after a cancelled one; a segment that does not exist
 * (count, UINT32_MAX); NULL out and handle; struct_size 0. */
static int segment_mesh_not_ready_and_bad_arguments(void) {
    WITH_FRESH(gcfseg_segment_mesh sm = segment_mesh_struct(); gcfseg_boundaries bd = boundaries_struct();
               T(GCFSEG_NOT_READY, "no segmentation yet", gcfseg_get_segment_mesh(h, 0, &sm));
               T(GCFSEG_NOT_READY, "no segmentation yet", gcfseg_get_boundaries(h, &bd));
               cb_state st = {0}; st.cancel_at = 1;
               T(GCFSEG_OK, NULL, gcfseg_mesh_set_progress(h, cb, &st));
               T(GCFSEG_CANCELLED, NULL, gcfseg_fiedler_segment(h, NULL));
               T(GCFSEG_NOT_READY, "no segmentation yet", gcfseg_get_segment_mesh(h, 0, &sm));
               T(GCFSEG_OK, NULL, gcfseg_mesh_set_progress(h, NULL, NULL));
               T(GCFSEG_OK, NULL, gcfseg_fiedler_segment(h, NULL));
               T(GCFSEG_INVALID_ARGUMENT, "segment 3 does not exist: the last segmentation has 3 segments", gcfseg_get_segment_mesh(h, 3, &sm));
               T(GCFSEG_INVALID_ARGUMENT, "does not exist", gcfseg_get_segment_mesh(h, UINT32_MAX, &sm));
               T(GCFSEG_NULL_POINTER, "out is NULL", gcfseg_get_segment_mesh(h, 0, NULL));
               T(GCFSEG_NULL_POINTER, "mesh is NULL", gcfseg_get_segment_mesh(NULL, 0, &sm));
               T(GCFSEG_NULL_POINTER, "out is NULL", gcfseg_get_boundaries(h, NULL));
               T(GCFSEG_NULL_POINTER, "mesh is NULL", gcfseg_get_boundaries(NULL, &bd));
               sm.struct_size = 0; bd.struct_size = 0;
               T(GCFSEG_INVALID_ARGUMENT, "struct_size", gcfseg_get_segment_mesh(h, 0, &sm));
               T(GCFSEG_INVALID_ARGUMENT, "struct_size", gcfseg_get_boundaries(h, &bd));)
}

/* Capacities one short: BUFFER_TOO_SMALL naming the field, the counts filled, the arrays
 * untouched; exact capacities fill them and nothing past them. */
static int segment_mesh_capacities_too_small(void) {
    WITH_FRESH(gcfseg_segment_mesh sm = segment_mesh_struct();
               T(GCFSEG_OK, NULL, gcfseg_fiedler_segment(h, NULL));
               T(GCFSEG_OK, NULL, gcfseg_get_segment_mesh(h, 1, &sm));
               size_t nv = sm.n_vertices; size_t nf = sm.n_faces; ok = ok && nv > 3 && nf > 1;
               uint32_t *v = malloc((nv + 1) * sizeof *v);
               uint32_t *f = malloc((nf + 1) * sizeof *f);
               uint32_t *t = malloc((3 * nf + 3) * sizeof *t);
               for (size_t i = 0; i <= nv; i++) v[i] = 0xDEADu;
               for (size_t i = 0; i <= nf; i++) f[i] = 0xDEADu;
               for (size_t i = 0; i < 3 * nf + 3; i++) t[i] = 0xDEADu;
               sm = segment_mesh_struct(); sm.vertices = v; sm.vertex_capacity = nv - 1;
               T(GCFSEG_BUFFER_TOO_SMALL, "segment_mesh.vertex_capacity needs", gcfseg_get_segment_mesh(h, 1, &sm));
               ok = ok && sm.n_vertices == nv && v[0] == 0xDEADu;
               sm = segment_mesh_struct(); sm.triangles = t; sm.face_capacity = nf - 1;
               T(GCFSEG_BUFFER_TOO_SMALL, "segment_mesh.face_capacity needs", gcfseg_get_segment_mesh(h, 1, &sm));
               ok = ok && sm.n_faces == nf && t[0] == 0xDEADu;
               sm = segment_mesh_struct(); sm.vertices = v; sm.vertex_capacity = nv;
               sm.faces = f; sm.triangles = t; sm.face_capacity = nf;
               T(GCFSEG_OK, NULL, gcfseg_get_segment_mesh(h, 1, &sm));
               ok = ok && v[nv] == 0xDEADu && f[nf] == 0xDEADu && t[3 * nf] == 0xDEADu;
               for (size_t i = 0; ok && i < 3 * nf; i++) ok = t[i] < nv;
               for (size_t i = 1; ok && i < nv; i++) ok = v[i] > v[i - 1] && v[i] < m.nv;
               free(v); free(f); free(t);)
}

static int boundaries_capacities_too_small(void) {
    WITH_FRESH(gcfseg_boundaries bd = boundaries_struct();
               T(GCFSEG_OK, NULL, gcfseg_fiedler_segment(h, NULL));
               T(GCFSEG_OK, NULL, gcfseg_get_boundaries(h, &bd));
               size_t nc = bd.n_curves; size_t np = bd.n_points; ok = ok && nc == 2 && np > 4;
               uint32_t labels[6];
               uint32_t closed[3];
               uint32_t *pts = malloc((np + 1) * sizeof *pts);
               size_t counts[3];
               for (int i = 0; i < 6; i++) labels[i] = 0xDEADu;
               for (size_t i = 0; i <= np; i++) pts[i] = 0xDEADu;
               bd = boundaries_struct(); bd.labels = labels; bd.curve_capacity = nc - 1;
               T(GCFSEG_BUFFER_TOO_SMALL, "boundaries.curve_capacity needs", gcfseg_get_boundaries(h, &bd));
               ok = ok && labels[0] == 0xDEADu;
               bd = boundaries_struct(); bd.points = pts; bd.point_capacity = np - 1;
               T(GCFSEG_BUFFER_TOO_SMALL, "boundaries.point_capacity needs", gcfseg_get_boundaries(h, &bd));
               ok = ok && pts[0] == 0xDEADu && bd.n_points == np;
               bd = boundaries_struct(); bd.labels = labels; bd.closed = closed; bd.point_counts = counts;
               bd.curve_capacity = nc; bd.points = pts; bd.point_capacity = np;
               T(GCFSEG_OK, NULL, gcfseg_get_boundaries(h, &bd));
               ok = ok && pts[np] == 0xDEADu && labels[2 * nc] == 0xDEADu && counts[0] + counts[1] == np;
               for (size_t i = 0; ok && i < nc; i++) ok = labels[2 * i] < labels[2 * i + 1] && labels[2 * i + 1] < 3 && closed[i] == 1;
               free(pts);)
}

/* One segment: no curve. A border, a non-manifold fin and an unreferenced vertex: segment
 * meshes hold every face once and no unreferenced vertex; curves only between labels. */
static int export_odd_mesh(void) {
    mesh_t m = {0};
    add_grid(&m, 8, 4);
    uint32_t apex = vtx(&m, 0.5, 0.0, 1.0);
    tri(&m, 0, 1, apex); /* a fin on the border edge (0, 1) */
    vtx(&m, 9, 9, 9);    /* unreferenced */
    gcfseg_mesh *h = mk(&m);
    int ok = h != NULL;
    gcfseg_fiedler_params p = params_k(1);
    gcfseg_boundaries bd = boundaries_struct();
    T(GCFSEG_OK, NULL, gcfseg_fiedler_segment(h, &p));
    T(GCFSEG_OK, NULL, gcfseg_get_boundaries(h, &bd));
    ok = ok && bd.n_curves == 0 && bd.n_points == 0;
    p = params_k(2);
    T(GCFSEG_OK, NULL, gcfseg_fiedler_segment(h, &p));
    size_t faces = 0;
    for (uint32_t s = 0; ok && s < 2; s++) {
        gcfseg_segment_mesh sm = segment_mesh_struct();
        uint32_t v[64];
        sm.vertices = v;
        sm.vertex_capacity = 64;
        T(GCFSEG_OK, NULL, gcfseg_get_segment_mesh(h, s, &sm));
        faces += sm.n_faces;
        for (size_t i = 0; ok && i < sm.n_vertices; i++) ok = v[i] != m.nv - 1;
    }
    ok = ok && faces == m.nt;
    bd = boundaries_struct();
    T(GCFSEG_OK, NULL, gcfseg_get_boundaries(h, &bd));
    ok = ok && bd.n_curves >= 1;
    if (!ok) why("%zu faces over the segments of %zu, %zu curves", faces, m.nt, bd.n_curves);
    gcfseg_mesh_free(h);
    mesh_clear(&m);
    return ok;
}

static int remesh_params_default_sized_sizes(void) {
    EXPECT(GCFSEG_NULL_POINTER, "params is NULL", gcfseg_remesh_params_default_sized(NULL, sizeof(gcfseg_remesh_params)));
    unsigned char buf[sizeof(gcfseg_remesh_params) + 16];
    memset(buf, 0xA5, sizeof buf);
    EXPECT(GCFSEG_INVALID_ARGUMENT, "size = 0", gcfseg_remesh_params_default_sized((gcfseg_remesh_params *)(void *)buf, 0));
    EXPECT(GCFSEG_INVALID_ARGUMENT, "size = 7", gcfseg_remesh_params_default_sized((gcfseg_remesh_params *)(void *)buf, 7));
    for (size_t i = 0; i < sizeof buf; i++) REQUIRE(buf[i] == 0xA5);
    EXPECT(GCFSEG_OK, NULL, gcfseg_remesh_params_default_sized((gcfseg_remesh_params *)(void *)buf, 16));
    REQUIRE(*(size_t *)(void *)buf == 16);
    for (size_t i = 16; i < sizeof buf; i++) REQUIRE(buf[i] == 0xA5);
    memset(buf, 0xA5, sizeof buf);
    EXPECT(GCFSEG_OK, NULL, gcfseg_remesh_params_default_sized((gcfseg_remesh_params *)(void *)buf, sizeof buf));
    REQUIRE(*(size_t *)(void *)buf == sizeof(gcfseg_remesh_params));
    for (size_t i = sizeof(gcfseg_remesh_params); i < sizeof buf; i++) REQUIRE(buf[i] == 0xA5);
    return 1;
}

/* Every bad remesh parameter: its own message, `*out` NULL, nothing made. */
static int remesh_bad_params(void) {
    WITH_FRESH(gcfseg_mesh *r = (gcfseg_mesh *)(void *)&m; gcfseg_remesh_params rp = rp_fast();
               rp.target_edge_length = NAN;
               T(GCFSEG_INVALID_ARGUMENT, "target_edge_length = NaN", gcfseg_isotropic_remesh(h, &rp, &r));
               ok = ok && r == NULL;
               rp = rp_fast(); rp.target_edge_length = -1;
               T(GCFSEG_INVALID_ARGUMENT, "target_edge_length = -1", gcfseg_isotropic_remesh(h, &rp, &r));
               rp = rp_fast(); rp.target_edge_length = INFINITY;
               T(GCFSEG_INVALID_ARGUMENT, "target_edge_length = inf", gcfseg_isotropic_remesh(h, &rp, &r));
               rp = rp_fast(); rp.iterations = 0;
               T(GCFSEG_INVALID_ARGUMENT, "iterations = 0", gcfseg_isotropic_remesh(h, &rp, &r));
               rp = rp_fast(); rp.feature_angle_deg = NAN;
               T(GCFSEG_INVALID_ARGUMENT, "feature_angle_deg = NaN", gcfseg_isotropic_remesh(h, &rp, &r));
               rp = rp_fast(); rp.feature_angle_deg = -1;
               T(GCFSEG_INVALID_ARGUMENT, "feature_angle_deg = -1", gcfseg_isotropic_remesh(h, &rp, &r));
               rp = rp_fast(); rp.feature_angle_deg = 180.5;
               T(GCFSEG_INVALID_ARGUMENT, "feature_angle_deg = 180.5", gcfseg_isotropic_remesh(h, &rp, &r));
               rp = rp_fast(); rp.struct_size = 0;
               T(GCFSEG_INVALID_ARGUMENT, "gcfseg_remesh_params.struct_size is 0", gcfseg_isotropic_remesh(h, &rp, &r));
               rp = rp_fast(); rp.struct_size = sizeof rp + 8;
               T(GCFSEG_INVALID_ARGUMENT, "expects at most", gcfseg_isotropic_remesh(h, &rp, &r));
               rp = rp_fast();
               T(GCFSEG_NULL_POINTER, "mesh is NULL", gcfseg_isotropic_remesh(NULL, &rp, &r));
               T(GCFSEG_NULL_POINTER, "out is NULL", gcfseg_isotropic_remesh(h, &rp, NULL));
               ok = ok && r == NULL;)
}

/* A prefix of the struct: the fields past struct_size take their defaults (L = 0: the
 * default length), OK. */
static int remesh_params_prefix_only(void) {
    WITH_FRESH(gcfseg_mesh *r = NULL; gcfseg_remesh_params rp = rp_fast();
               rp.struct_size = sizeof(size_t); rp.iterations = 0; /* past the prefix: ignored */
               T(GCFSEG_OK, NULL, gcfseg_isotropic_remesh(h, &rp, &r));
               ok = ok && r != NULL; gcfseg_mesh_free(r);)
}

/* Output size refused before allocating: a tiny L (50 M faces), the memory limit (about 200
 * bytes per face), and a zero-area strip with a tiny L (no area, but its edges would be
 * split without end). */
static int remesh_output_too_large(void) {
    WITH_FRESH(gcfseg_mesh *r = (gcfseg_mesh *)(void *)&m; gcfseg_remesh_params rp = rp_fast();
               rp.target_edge_length = 1e-300;
               T(GCFSEG_TOO_LARGE, "more than 50000000", gcfseg_isotropic_remesh(h, &rp, &r));
               ok = ok && r == NULL;
               rp = rp_fast();
               T(GCFSEG_OK, NULL, gcfseg_mesh_set_memory_limit(h, 1000));
               T(GCFSEG_TOO_LARGE, "over the memory limit of 1000 bytes", gcfseg_isotropic_remesh(h, &rp, &r));
               gcfseg_fiedler_params p = params_k(2);
               T(GCFSEG_TOO_LARGE, "over the memory limit of 1000 bytes", gcfseg_fiedler_segment_homogenised(h, &p, &rp));
               T(GCFSEG_OK, NULL, gcfseg_mesh_set_memory_limit(h, 0));
               T(GCFSEG_OK, NULL, gcfseg_isotropic_remesh(h, &rp, &r));
               gcfseg_mesh_free(r);
               mesh_t line = {0};
               for (int i = 0; i < 4; i++) vtx(&line, i, 0, 0);
               tri(&line, 0, 1, 2); tri(&line, 1, 3, 2);
               gcfseg_mesh *hl = mk(&line); ok = ok && hl != NULL;
               rp.target_edge_length = 1e-9;
               T(GCFSEG_TOO_LARGE, "more than 50000000", gcfseg_isotropic_remesh(hl, &rp, &r));
               rp.target_edge_length = 0;
               T(GCFSEG_INVALID_MESH, "zero area: give a target edge length", gcfseg_isotropic_remesh(hl, &rp, &r));
               rp.target_edge_length = 0.25;
               T(GCFSEG_OK, NULL, gcfseg_isotropic_remesh(hl, &rp, &r));
               gcfseg_mesh_free(r); gcfseg_mesh_free(hl); mesh_clear(&line);)
}

/* Meshes with no surface: every face repeats an index; huge coordinates (area +inf:
 * NUMERICAL_FAILURE, as the cotangent weights of such a mesh). */
static int remesh_no_surface_and_huge(void) {
    mesh_t m = {0};
    vtx(&m, 0, 0, 0);
    vtx(&m, 1, 0, 0);
    tri(&m, 0, 0, 1);
    tri(&m, 1, 1, 1);
    gcfseg_mesh *h = mk(&m), *r = (gcfseg_mesh *)(void *)&m;
    int ok = h != NULL;
    gcfseg_remesh_params rp = rp_fast();
    T(GCFSEG_INVALID_MESH, "every triangle repeats a vertex index", gcfseg_isotropic_remesh(h, &rp, &r));
    ok = ok && r == NULL;
    gcfseg_fiedler_params p = params_k(1);
    T(GCFSEG_INVALID_MESH, "no surface to remesh", gcfseg_fiedler_segment_homogenised(h, &p, &rp));
    gcfseg_gcf_params gp = gcf_k(1);
    T(GCFSEG_INVALID_MESH, "no surface to remesh", gcfseg_gcf_segment_homogenised(h, &gp, &rp));
    gcfseg_mesh_free(h);
    mesh_clear(&m);
    make_capsule(&m);
    for (size_t i = 0; i < 3 * m.nv; i++) m.pos[i] *= 1e300;
    h = mk(&m);
    ok = ok && h != NULL;
    rp.target_edge_length = 0;
    T(GCFSEG_NUMERICAL_FAILURE, "overflows a double: scale the mesh down", gcfseg_isotropic_remesh(h, &rp, &r));
    ok = ok && r == NULL;
    gcfseg_mesh_free(h);
    mesh_clear(&m);
    return ok;
}

/* Remeshing odd meshes: components, an unreferenced vertex, a duplicate face, a repeated
 * index, a fin: OK, no unreferenced vertex and every coordinate finite in the result. */
static int remesh_odd_mesh(void) {
    mesh_t m = {0};
    vtx(&m, 9, 9, 9); /* unreferenced */
    make_capsule(&m);
    tri(&m, m.tri[0], m.tri[1], m.tri[2]); /* duplicate */
    tri(&m, m.tri[3], m.tri[3], m.tri[4]); /* repeated index */
    add_tet(&m, 20, 0, 0);
    uint32_t apex = vtx(&m, 20.5, -1, 0);
    tri(&m, (uint32_t)m.nv - 5, (uint32_t)m.nv - 4, apex); /* a fin on the tetrahedron */
    gcfseg_mesh *h = mk(&m), *r = NULL;
    int ok = h != NULL;
    gcfseg_remesh_params rp = rp_fast();
    T(GCFSEG_OK, NULL, gcfseg_isotropic_remesh(h, &rp, &r));
    gcfseg_mesh_stats st = {.struct_size = sizeof(gcfseg_mesh_stats)};
    T(GCFSEG_OK, NULL, gcfseg_mesh_info(r, &st));
    ok = ok && st.n_components == 2 && st.n_unreferenced_vertices == 0;
    double *pos = malloc(3 * st.n_vertices * sizeof *pos);
    T(GCFSEG_OK, NULL, gcfseg_mesh_get_geometry(r, pos, 3 * st.n_vertices, NULL, 0));
    for (size_t i = 0; ok && i < 3 * st.n_vertices; i++) ok = isfinite(pos[i]);
    free(pos);
    gcfseg_mesh_free(r);
    /* The homogenised segmentations label it: NO_LABEL exactly on the unreferenced vertex. */
    gcfseg_fiedler_params p = params_k(2);
    T(GCFSEG_OK, NULL, gcfseg_fiedler_segment_homogenised(h, &p, &rp));
    ok = ok && check_result(h, &m, 0);
    gcfseg_gcf_params gp = gcf_k(2);
    gp.mode = GCFSEG_MODE_LANDMARK;
    gp.landmarks = 8;
    T(GCFSEG_OK, NULL, gcfseg_gcf_segment_homogenised(h, &gp, &rp));
    g_gcf_result = 1;
    ok = ok && check_result(h, &m, 0);
    g_gcf_result = 0;
    gcfseg_mesh_free(h);
    mesh_clear(&m);
    return ok;
}

static int geometry_bad_buffers(void) {
    WITH_FRESH(double *pos = malloc((3 * m.nv + 1) * sizeof *pos); uint32_t *t = malloc((3 * m.nt + 1) * sizeof *t);
               pos[0] = -7; t[0] = 0xDEADu;
               T(GCFSEG_NULL_POINTER, "mesh is NULL", gcfseg_mesh_get_geometry(NULL, pos, 3 * m.nv, t, 3 * m.nt));
               T(GCFSEG_OK, NULL, gcfseg_mesh_get_geometry(h, NULL, 3 * m.nv, NULL, 3 * m.nt)); /* a no-op */
               T(GCFSEG_BUFFER_TOO_SMALL, "positions needs 366 entries but the buffer holds 365", gcfseg_mesh_get_geometry(h, pos, 3 * m.nv - 1, t, 3 * m.nt));
               T(GCFSEG_BUFFER_TOO_SMALL, "triangles needs 720 entries but the buffer holds 0", gcfseg_mesh_get_geometry(h, pos, 3 * m.nv, t, 0));
               ok = ok && pos[0] == -7 && t[0] == 0xDEADu; /* nothing written by a refused call */
               pos[3 * m.nv] = -7; t[3 * m.nt] = 0xDEADu;
               T(GCFSEG_OK, NULL, gcfseg_mesh_get_geometry(h, pos, SIZE_MAX, NULL, 0));
               T(GCFSEG_OK, NULL, gcfseg_mesh_get_geometry(h, NULL, 0, t, 3 * m.nt + 1));
               ok = ok && pos[3 * m.nv] == -7 && t[3 * m.nt] == 0xDEADu;
               ok = ok && memcmp(pos, m.pos, 3 * m.nv * sizeof *pos) == 0 && memcmp(t, m.tri, 3 * m.nt * sizeof *t) == 0;
               free(pos); free(t);)
}

/* The homogenised Fiedler segmentation: bad Fiedler and remesh parameters (their own
 * messages), GCF weights, a threshold count refused before the array is read; every failure
 * keeps the earlier result. k beyond what the remeshed mesh allows: OK with a warning. */
static int fiedler_homogenised_bad_params(void) {
    WITH_FRESH(gcfseg_remesh_params rp = rp_fast(); gcfseg_fiedler_params p = params_k(2);
               T(GCFSEG_OK, NULL, gcfseg_fiedler_segment_homogenised(h, &p, &rp));
               ok = ok && check_result(h, &m, 2);
               p.window = NAN;
               T(GCFSEG_INVALID_ARGUMENT, "window", gcfseg_fiedler_segment_homogenised(h, &p, &rp));
               p = params_k(2); p.weights = GCFSEG_WEIGHTS_GCF;
               T(GCFSEG_INVALID_ARGUMENT, "use unit or cotangent weights", gcfseg_fiedler_segment_homogenised(h, &p, &rp));
               p = params_k(2); p.weights = 9;
               T(GCFSEG_INVALID_ARGUMENT, "weights = 9", gcfseg_fiedler_segment_homogenised(h, &p, &rp));
               p = params_k(2); double one = 0.0; p.thresholds = &one; p.n_thresholds = SIZE_MAX / 4;
               T(GCFSEG_INVALID_ARGUMENT, "takes at most 121 thresholds", gcfseg_fiedler_segment_homogenised(h, &p, &rp));
               p = params_k(2); p.struct_size = 0;
               T(GCFSEG_INVALID_ARGUMENT, "gcfseg_fiedler_params.struct_size is 0", gcfseg_fiedler_segment_homogenised(h, &p, &rp));
               p = params_k(2); rp.feature_angle_deg = NAN;
               T(GCFSEG_INVALID_ARGUMENT, "feature_angle_deg = NaN", gcfseg_fiedler_segment_homogenised(h, &p, &rp));
               rp = rp_fast(); p = params_k(UINT32_MAX); /* best effort, a warning */
               T(GCFSEG_OK, NULL, gcfseg_fiedler_segment_homogenised(h, &p, &rp));
               ok = ok && WARNED(h, "k = 4294967295 is more than the mesh allows");
               p = params_k(2);
               T(GCFSEG_OK, NULL, gcfseg_fiedler_segment_homogenised(h, &p, &rp));
               T(GCFSEG_NULL_POINTER, "mesh is NULL", gcfseg_fiedler_segment_homogenised(NULL, NULL, NULL));
               ok = ok && check_result(h, &m, 2);
               /* What stays: labels, NaN-free interpolated Fiedler values, no profile. */
               size_t nc = 9; T(GCFSEG_OK, NULL, gcfseg_fiedler_component_count(h, &nc)); ok = ok && nc == 0;
               gcfseg_fiedler_profile pr; memset(&pr, 0, sizeof pr); pr.struct_size = sizeof pr;
               T(GCFSEG_INVALID_ARGUMENT, "component 0 does not exist", gcfseg_get_fiedler_profile(h, 0, &pr));
               gcfseg_fiedler_peaks pk = peaks_struct();
               T(GCFSEG_INVALID_ARGUMENT, "component 0 does not exist", gcfseg_get_fiedler_peaks(h, 0, &pk));)
}

/* The homogenised GCF segmentation: bad enums, NaN or negative flow parameters, struct
 * sizes, NULL handle (each before any remeshing), k beyond the remeshed mesh's vertices, the
 * exact metric of the remeshed mesh over the memory limit; earlier results kept. */
static int gcf_homogenised_bad_params(void) {
    WITH_FRESH(gcfseg_remesh_params rp = rp_fast(); gcfseg_gcf_params p = gcf_k(2);
               p.mode = GCFSEG_MODE_LANDMARK; p.landmarks = 8;
               T(GCFSEG_OK, NULL, gcfseg_gcf_segment_homogenised(h, &p, &rp));
               g_gcf_result = 1; ok = ok && check_result(h, &m, 2); g_gcf_result = 0;
               gcfseg_gcf_params q = p; q.initial_metric = 4;
               T(GCFSEG_INVALID_ARGUMENT, "initial_metric = 4", gcfseg_gcf_segment_homogenised(h, &q, &rp));
               q = p; q.mode = 3;
               T(GCFSEG_INVALID_ARGUMENT, "mode = 3", gcfseg_gcf_segment_homogenised(h, &q, &rp));
               q = p; q.time_step = NAN;
               T(GCFSEG_INVALID_ARGUMENT, "time_step", gcfseg_gcf_segment_homogenised(h, &q, &rp));
               q = p; q.tolerance = -1;
               T(GCFSEG_INVALID_ARGUMENT, "tolerance", gcfseg_gcf_segment_homogenised(h, &q, &rp));
               q = p; q.sigma = -1;
               T(GCFSEG_INVALID_ARGUMENT, "sigma must be finite and >= 0", gcfseg_gcf_segment_homogenised(h, &q, &rp));
               q = p; q.feature_weight = NAN;
               T(GCFSEG_INVALID_ARGUMENT, "feature", gcfseg_gcf_segment_homogenised(h, &q, &rp));
               q = p; q.dims = 5000;
               T(GCFSEG_INVALID_ARGUMENT, "dims = 5000", gcfseg_gcf_segment_homogenised(h, &q, &rp));
               q = p; q.struct_size = 0;
               T(GCFSEG_INVALID_ARGUMENT, "gcfseg_gcf_params.struct_size is 0", gcfseg_gcf_segment_homogenised(h, &q, &rp));
               q = p; rp.struct_size = 3;
               T(GCFSEG_INVALID_ARGUMENT, "gcfseg_remesh_params.struct_size is 3", gcfseg_gcf_segment_homogenised(h, &q, &rp));
               rp = rp_fast();
               T(GCFSEG_NULL_POINTER, "mesh is NULL", gcfseg_gcf_segment_homogenised(NULL, &p, &rp));
               /* A limit the remeshing fits in (its estimate, under 0.5 MB) but the remeshed
                * mesh's exact metric (8 n^2 bytes) does not. */
               gcfseg_mesh *r = NULL; gcfseg_mesh_stats rs; memset(&rs, 0, sizeof rs); rs.struct_size = sizeof rs;
               T(GCFSEG_OK, NULL, gcfseg_isotropic_remesh(h, &rp, &r));
               T(GCFSEG_OK, NULL, gcfseg_mesh_info(r, &rs)); gcfseg_mesh_free(r);
               uint64_t exact = 8 * (uint64_t)rs.n_vertices * rs.n_vertices; ok = ok && exact > 500000;
               q = p; q.mode = GCFSEG_MODE_EXACT;
               T(GCFSEG_OK, NULL, gcfseg_mesh_set_memory_limit(h, exact - 1));
               T(GCFSEG_TOO_LARGE, "in exact mode needs", gcfseg_gcf_segment_homogenised(h, &q, &rp));
               T(GCFSEG_OK, NULL, gcfseg_mesh_set_memory_limit(h, 0));
               g_gcf_result = 1; ok = ok && check_result(h, &m, 2); g_gcf_result = 0;)
}

/* Cancelling the remesher and the homogenised segmentations at their first report, and in
 * the middle of the remeshing rounds: CANCELLED naming the stage, no result, nothing left
 * allocated (valgrind, ASan), the earlier result kept, the handle usable. */
static int remesh_cancel(void) {
    WITH_FRESH(gcfseg_remesh_params rp = rp_fast(); gcfseg_fiedler_params p = params_k(3);
               T(GCFSEG_OK, NULL, gcfseg_fiedler_segment(h, &p));
               cb_state st = {0};
               T(GCFSEG_OK, NULL, gcfseg_mesh_set_progress(h, cb, &st));
               gcfseg_gcf_params gp = gcf_k(2); gp.mode = GCFSEG_MODE_LANDMARK; gp.landmarks = 8;
               for (int which = 0; ok && which < 3; which++) {
                   for (int at = 1; ok && at <= 9; at += 8) { /* the first report; report 9: round 1 */
                       memset(&st, 0, sizeof st); st.cancel_at = at;
                       gcfseg_mesh *r = (gcfseg_mesh *)(void *)&m;
                       int s = which == 0 ? (int)gcfseg_isotropic_remesh(h, &rp, &r)
                             : which == 1 ? (int)gcfseg_fiedler_segment_homogenised(h, &p, &rp)
                                          : (int)gcfseg_gcf_segment_homogenised(h, &gp, &rp);
                       T(GCFSEG_CANCELLED, at == 1 ? "during 'remesh'" : "during 'remesh-", s);
                       ok = ok && st.calls == at && (which != 0 || r == NULL);
                       ok = ok && check_result(h, &m, 3);
                   }
               }
               T(GCFSEG_OK, NULL, gcfseg_mesh_set_progress(h, NULL, NULL));
               T(GCFSEG_OK, NULL, gcfseg_gcf_segment_homogenised(h, &gp, &rp));
               g_gcf_result = 1; ok = ok && check_result(h, &m, 2); g_gcf_result = 0;)
}

/* The callback of a homogenised segmentation calling its own handle: BUSY inside, the outer
 * call OK. */
static int homogenised_progress_reenters(void) {
    WITH_FRESH(cb_state st = {0}; st.self = h; gcfseg_remesh_params rp = rp_fast();
               T(GCFSEG_OK, NULL, gcfseg_mesh_set_progress(h, cb, &st));
               gcfseg_fiedler_params p = params_k(2);
               T(GCFSEG_OK, NULL, gcfseg_fiedler_segment_homogenised(h, &p, &rp));
               ok = ok && st.reentry_status == GCFSEG_BUSY && check_result(h, &m, 2);)
}

/* ------------------------------------------------------------------------------------------ */

typedef struct {
    const char *name;
    const char *expected;
    int (*run)(void);
    int heavy; /* a second or more under valgrind (dense eigen solves, thousands of components) */
} hostile_case;

#define CASE(fn, expected) {#fn, expected, fn, 0}
#define HEAVY(fn, expected) {#fn, expected, fn, 1}

static const hostile_case k_cases[] = {
    /* geometry and topology */
    HEAVY(huge_coordinates_unit_weights, "OK, the unscaled mesh's labels"),
    CASE(huge_coordinates_cotangent, "NUMERICAL_FAILURE: weights overflowed"),
    CASE(huge_coordinates_info, "area +inf, finite diagonal"),
    CASE(huge_symmetric_tet, "OK, finite Fiedler vector (regression)"),
    HEAVY(denormal_coordinates_unit, "OK, the unscaled mesh's labels"),
    CASE(denormal_coordinates_cotangent, "OK (cotangents on the faces' own scale)"),
    HEAVY(all_vertices_coincident, "info: all degenerate; OK with unit and cotangent weights"),
    CASE(zero_area_faces, "OK, 2 segments"),
    CASE(needle_triangles, "OK, 3 segments"),
    HEAVY(repeated_indices, "info counts them degenerate; OK"),
    CASE(single_point_face, "OK, 1 segment"),
    CASE(duplicate_faces, "info: 2 duplicates, 6 non-manifold edges; OK"),
    CASE(nonmanifold_edge, "info: 1 non-manifold edge; OK"),
    HEAVY(nonmanifold_vertex, "info: 1 non-manifold vertex; OK"),
    CASE(unreferenced_vertices, "OK, NO_LABEL and NaN on unreferenced vertices"),
    CASE(single_triangle_k1, "OK, 1 segment"),
    CASE(single_triangle_k2, "OK, 1 segment, warning: at most k = 1"),
    CASE(single_triangle_k4, "OK, 1 segment, warning: k larger than the vertex count"),
    HEAVY(thousands_of_components, "OK, 3000 segments"),
    HEAVY(thousands_of_tets_and_a_capsule, "OK, 3 + 2000 segments (k per component, as many as each allows)"),
    HEAVY(thousands_of_tets_k2, "OK with a warning: no component takes k = 2, at most k = 1"),
    HEAVY(boundary_only_strip, "OK, k = 2 cuts across the strip, unit and cotangent"),
    CASE(float_mesh_of_f32_extremes, "OK"),
    CASE(handle_copies_input, "results independent of the caller's arrays"),
    /* parameters */
    CASE(k_zero, "OK: the automatic k"),
    CASE(k_one, "OK, 1 segment"),
    CASE(k_uint32_max, "OK with a warning: more than the mesh allows"),
    CASE(k_equal_to_vertex_count, "OK with a warning: more than the mesh allows"),
    CASE(window_zero, "INVALID_ARGUMENT"),
    CASE(window_one, "INVALID_ARGUMENT"),
    CASE(window_nan, "INVALID_ARGUMENT"),
    CASE(window_negative_and_infinite, "INVALID_ARGUMENT"),
    CASE(window_tiny, "OK (one vertex)"),
    HEAVY(window_almost_one, "OK with a warning for k = 2, OK for k = 1"),
    CASE(thresholds_unsorted, "INVALID_ARGUMENT: strictly increasing"),
    CASE(thresholds_equal, "INVALID_ARGUMENT: strictly increasing"),
    CASE(thresholds_nan, "INVALID_ARGUMENT: not finite"),
    CASE(thresholds_infinite, "INVALID_ARGUMENT: not finite"),
    CASE(thresholds_above_range, "INVALID_ARGUMENT: leaves a band empty"),
    CASE(thresholds_below_range, "INVALID_ARGUMENT: leaves a band empty"),
    CASE(thresholds_valid, "OK, 2 segments"),
    CASE(thresholds_null_with_count, "NULL_POINTER"),
    CASE(thresholds_count_overflows, "INVALID_ARGUMENT before reading"),
    CASE(thresholds_count_huge, "INVALID_ARGUMENT before reading (regression)"),
    CASE(weights_unknown, "INVALID_ARGUMENT"),
    CASE(filter_unknown, "INVALID_ARGUMENT"),
    CASE(split_connected_any_nonzero, "OK"),
    CASE(params_null_means_defaults, "OK"),
    CASE(params_struct_size_zero, "INVALID_ARGUMENT"),
    CASE(params_struct_size_too_small, "INVALID_ARGUMENT"),
    CASE(params_struct_size_prefix_only, "OK: fields past struct_size take defaults"),
    CASE(params_struct_size_larger, "INVALID_ARGUMENT: larger than this version's struct"),
    CASE(params_default_null, "NULL_POINTER"),
    CASE(params_default_sized_short, "only `size` bytes written"),
    CASE(stats_struct_sizes, "0 refused; short and long structs written up to their size"),
    /* results, buffers, handles */
    CASE(count_before_segmenting, "NOT_READY, out untouched"),
    CASE(labels_before_segmenting, "NOT_READY"),
    CASE(fiedler_before_segmenting, "NOT_READY"),
    CASE(components_before_segmenting, "NOT_READY"),
    CASE(profile_before_segmenting, "NOT_READY"),
    CASE(refine_before_segmenting, "NOT_READY"),
    CASE(labels_buffer_too_small, "BUFFER_TOO_SMALL with both lengths, buffer untouched"),
    CASE(labels_null_buffer, "NULL_POINTER"),
    CASE(labels_buffer_longer, "OK, nothing written past the labels"),
    CASE(labels_bad_element, "INVALID_ARGUMENT"),
    CASE(fiedler_buffer_too_small, "BUFFER_TOO_SMALL"),
    CASE(profile_capacity_too_small, "BUFFER_TOO_SMALL, scalars filled"),
    CASE(profile_bad_component, "INVALID_ARGUMENT"),
    CASE(profile_struct_sizes, "0 refused; a longer struct written up to sizeof"),
    CASE(null_handle_everywhere, "NULL_POINTER from every function"),
    CASE(null_out_pointers, "NULL_POINTER"),
    CASE(free_null, "no-op"),
    CASE(last_error_small_buffers, "truncated, NUL-terminated, full length returned"),
    CASE(status_str_unknown_codes, "\"unknown status\""),
    /* refinement */
    CASE(refine_bad_segment, "INVALID_ARGUMENT, results kept"),
    CASE(refine_bad_params, "INVALID_ARGUMENT, results kept"),
    CASE(refine_too_many_pieces, "OK with the refinement's warning"),
    CASE(refine_then_getters, "OK, 4 segments, profile of the refined part"),
    /* progress */
    CASE(progress_cancel_at_once, "CANCELLED at the first report, handle usable"),
    HEAVY(progress_cancel_at_the_end, "CANCELLED at fraction 1, earlier results kept"),
    CASE(progress_reenters_handle, "BUSY inside the callback, outer call OK"),
    CASE(progress_cancel_mid_solve, "CANCELLED during 'lanczos', memory freed, handle usable"),
    /* threads */
    HEAVY(many_threads_own_handles, "8 threads, own handles: bit for bit the serial results"),
    CASE(two_threads_one_handle, "BUSY for every call of the second thread, first intact"),
    HEAVY(two_threads_hammer_one_handle, "OK or BUSY only, results never mixed"),
    /* memory limit */
    CASE(memory_limit_dense_exact, "TOO_LARGE naming the bytes needed; that limit suffices"),
    CASE(memory_limit_sparse_steps, "TOO_LARGE for the basis, then the factor; totals suffice"),
    HEAVY(memory_limit_keeps_results, "TOO_LARGE, earlier results kept, 0 = default"),
    /* the GCF API */
    CASE(gcf_params_default_null, "NULL_POINTER; a short struct written up to its size"),
    CASE(gcf_bad_params, "INVALID_ARGUMENT naming the field, nothing computed"),
    CASE(gcf_k_more_than_the_mesh_allows, "OK with a warning: k above the vertices, dims 1"),
    CASE(gcf_weights_without_metric, "GCFSEG_WEIGHTS_GCF before a metric: NOT_READY"),
    CASE(gcf_null_handle_and_buffers, "NULL_POINTER"),
    CASE(gcf_distance_bad_source_and_buffer, "INVALID_ARGUMENT, BUFFER_TOO_SMALL, NULL_POINTER; then OK"),
    HEAVY(gcf_exact_metric_memory_limit, "TOO_LARGE in bytes before allocating; 0 = default works"),
    HEAVY(gcf_cancel_at_once, "CANCELLED, no metric kept, handle usable"),
    HEAVY(gcf_odd_mesh, "OK: components, unreferenced, duplicate, repeated index"),
    /* segmentation quality and the automatic k's peaks */
    CASE(compare_null_arguments, "NULL_POINTER naming mesh, out, labels_a, labels_b"),
    CASE(compare_wrong_face_count, "INVALID_ARGUMENT before reading (n_faces -1, +1, SIZE_MAX, 0)"),
    CASE(compare_struct_sizes, "0 refused; short and long structs written up to their size"),
    CASE(compare_any_label_values, "OK: any uint32 labels, relabelling identical, measures in range"),
    CASE(compare_odd_meshes, "OK: zero area (counts), a cut without counterpart (+inf), x 1e300 and x 1e-310 as unscaled (regression)"),
    CASE(peaks_not_ready_and_bad_arguments, "NOT_READY before and after GCF; INVALID_ARGUMENT; NULL_POINTER"),
    CASE(peaks_capacity_too_small, "BUFFER_TOO_SMALL, scalars filled, arrays untouched"),
    /* segment export */
    CASE(segment_mesh_not_ready_and_bad_arguments, "NOT_READY (also after a cancel); INVALID_ARGUMENT; NULL_POINTER"),
    CASE(segment_mesh_capacities_too_small, "BUFFER_TOO_SMALL naming the capacity, arrays untouched"),
    CASE(boundaries_capacities_too_small, "BUFFER_TOO_SMALL naming the capacity, arrays untouched"),
    CASE(export_odd_mesh, "OK: one segment no curve; border, fin, unreferenced vertex"),
    /* remeshing and the homogenised segmentations */
    CASE(remesh_params_default_sized_sizes, "NULL_POINTER; size < 8 refused; only `size` bytes written"),
    CASE(remesh_bad_params, "INVALID_ARGUMENT naming the field, *out = NULL"),
    CASE(remesh_params_prefix_only, "OK: fields past struct_size take defaults"),
    CASE(remesh_output_too_large, "TOO_LARGE before allocating (50 M faces, memory limit, zero-area strip)"),
    CASE(remesh_no_surface_and_huge, "INVALID_MESH: no surface; NUMERICAL_FAILURE: area +inf"),
    HEAVY(remesh_odd_mesh, "OK: components, unreferenced, duplicate, repeated index, fin"),
    CASE(geometry_bad_buffers, "NULL_POINTER; BUFFER_TOO_SMALL untouched; OK with one or no array"),
    HEAVY(fiedler_homogenised_bad_params, "INVALID_ARGUMENT naming the field, results kept"),
    HEAVY(gcf_homogenised_bad_params, "INVALID_ARGUMENT before remeshing; TOO_LARGE exact metric; results kept"),
    HEAVY(remesh_cancel, "CANCELLED at the first report and within a round, results kept"),
    CASE(homogenised_progress_reenters, "BUSY inside the callback, outer call OK"),
    /* GCF automatic k */
    CASE(gcf_spectrum_misuse, "NOT_READY, NULL_POINTER, INVALID_ARGUMENT, BUFFER_TOO_SMALL"),
    HEAVY(gcf_automatic_k_odd_mesh, "OK: k chosen per component, at most its vertex count"),
};

static double now_ms(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return 1e3 * (double)t.tv_sec + 1e-6 * (double)t.tv_nsec;
}

static int report(const char *name, const char *expected, int ok, double ms) {
    if (ok) {
        printf("ok   %-40s %7.1f ms  %s\n", name, ms, expected);
    } else {
        printf("FAIL %-40s %7.1f ms  expected: %s\n     %s\n", name, ms, expected,
               g_detail[0] ? g_detail : "(no detail)");
    }
    return ok;
}

int main(int argc, char **argv) {
    setvbuf(stdout, NULL, _IOLBF, 0);
    /* test_hostile [--light] [SUBSTRING]: --light skips the heavy cases (for valgrind, where a
     * dense eigen solve takes a second; they run natively and under ASan). */
    int light = argc > 1 && strcmp(argv[1], "--light") == 0;
    const char *only = argc > 1 + light ? argv[1 + light] : NULL;
    size_t ran = 0, passed = 0, skipped = 0;
    for (size_t i = 0; i < sizeof k_mesh_new_rows / sizeof k_mesh_new_rows[0]; i++) {
        const mesh_new_row *r = &k_mesh_new_rows[i];
        if (only && !strstr(r->name, only)) continue;
        g_detail[0] = '\0';
        double t0 = now_ms();
        int ok = mesh_new_refused(r);
        ran++;
        passed += report(r->name, r->expected, ok, now_ms() - t0) != 0;
    }
    for (size_t i = 0; i < sizeof k_cases / sizeof k_cases[0]; i++) {
        const hostile_case *c = &k_cases[i];
        if (only && !strstr(c->name, only)) continue;
        if (light && c->heavy) {
            skipped++;
            continue;
        }
        g_detail[0] = '\0';
        double t0 = now_ms();
        int ok = c->run();
        ran++;
        passed += report(c->name, c->expected, ok, now_ms() - t0) != 0;
    }
    if (skipped) printf("(%zu heavy cases skipped: --light)\n", skipped);
    printf("%zu cases ran, %zu ended as expected\n", ran, passed);
    return passed == ran && ran > 0 ? 0 : 1;
}
