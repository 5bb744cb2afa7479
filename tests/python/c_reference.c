/*
 * The C side of the Python binding's cross-checks: compiled by tests/python/conftest.py
 * against include/gcfseg.h and the very libgcfseg.so the installed package bundles.
 *
 *   c_reference layout
 *       prints "name value" lines: sizeof and offsetof of every field of the header's structs,
 *       the default parameters and the header's constants (checks the ctypes declarations).
 *   c_reference segment MESH.bin OUT.bin [key=value...]
 *       reads a raw mesh (u64 n_vertices, u64 n_faces, f64 xyz[n_vertices], u32 tri[n_faces]),
 *       segments it with gcfseg_fiedler_params_default() changed by the keys
 *         k=U weights=U window=F filter=U split=0|1 thresholds=F,F,...
 *         refine=SEGMENT refine_k=U
 *       (gcf.FIELD=VALUE keys set fields of gcfseg_gcf_params_default(); with any of them, or
 *       gcf_metric=1, gcfseg_compute_gcf_metric runs first, for weights=2 = GCFSEG_WEIGHTS_GCF)
 *       and writes OUT.bin: i32 status, then on success the mesh stats (13 x u64/f64), u64
 *       segment count, u32 vertex labels, u32 face labels, f64 Fiedler vector, u64 component
 *       count and, per component, u64 n, window, n_cuts, f64 lambda2, lambda3, u32
 *       multiplicity, u32 vertices[n], f64 sorted[n], second_diff[n], filtered[n], u32
 *       cut_positions[n_cuts], f64 thresholds[n_cuts]; on failure the message (u64 length,
 *       bytes).
 *   c_reference gcf MESH.bin OUT.bin [FIELD=VALUE...] [distance=SOURCE] [refine=S refine_k=U]
 *       gcfseg_gcf_segment with gcfseg_gcf_params_default() changed by the keys (k,
 *       initial_metric, mode, landmarks, iterations, threads, dims, restarts, split_connected,
 *       time_step, tolerance, feature_weight, sigma, seed, flow_vertices), optionally followed by
 *       gcfseg_fiedler_refine; writes i32 status, then on success u64 segment count, u32 vertex
 *       labels, u32 face labels; with distance=SOURCE instead gcfseg_gcf_distance: i32 status,
 *       f64 field[n_vertices]. On failure the message as above.
 */
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gcfseg.h"

#define FIELD(S, F) printf("%s.%s %zu %zu\n", #S, #F, offsetof(S, F), sizeof(((S *)0)->F))

static int layout(void) {
    printf("sizeof.gcfseg_mesh_stats %zu\n", sizeof(gcfseg_mesh_stats));
    FIELD(gcfseg_mesh_stats, struct_size);
    FIELD(gcfseg_mesh_stats, n_vertices);
    FIELD(gcfseg_mesh_stats, n_faces);
    FIELD(gcfseg_mesh_stats, n_edges);
    FIELD(gcfseg_mesh_stats, n_components);
    FIELD(gcfseg_mesh_stats, n_boundary_edges);
    FIELD(gcfseg_mesh_stats, n_nonmanifold_edges);
    FIELD(gcfseg_mesh_stats, n_nonmanifold_vertices);
    FIELD(gcfseg_mesh_stats, n_degenerate_faces);
    FIELD(gcfseg_mesh_stats, n_duplicate_faces);
    FIELD(gcfseg_mesh_stats, n_unreferenced_vertices);
    FIELD(gcfseg_mesh_stats, surface_area);
    FIELD(gcfseg_mesh_stats, bbox_diagonal);
    printf("sizeof.gcfseg_fiedler_params %zu\n", sizeof(gcfseg_fiedler_params));
    FIELD(gcfseg_fiedler_params, struct_size);
    FIELD(gcfseg_fiedler_params, k);
    FIELD(gcfseg_fiedler_params, weights);
    FIELD(gcfseg_fiedler_params, window);
    FIELD(gcfseg_fiedler_params, thresholds);
    FIELD(gcfseg_fiedler_params, n_thresholds);
    FIELD(gcfseg_fiedler_params, split_connected);
    FIELD(gcfseg_fiedler_params, filter);
    FIELD(gcfseg_fiedler_params, raw_boundaries);
    printf("sizeof.gcfseg_fiedler_profile %zu\n", sizeof(gcfseg_fiedler_profile));
    FIELD(gcfseg_fiedler_profile, struct_size);
    FIELD(gcfseg_fiedler_profile, n_vertices);
    FIELD(gcfseg_fiedler_profile, window);
    FIELD(gcfseg_fiedler_profile, n_cuts);
    FIELD(gcfseg_fiedler_profile, lambda2);
    FIELD(gcfseg_fiedler_profile, lambda3);
    FIELD(gcfseg_fiedler_profile, multiplicity);
    FIELD(gcfseg_fiedler_profile, capacity);
    FIELD(gcfseg_fiedler_profile, vertices);
    FIELD(gcfseg_fiedler_profile, sorted);
    FIELD(gcfseg_fiedler_profile, second_diff);
    FIELD(gcfseg_fiedler_profile, filtered);
    FIELD(gcfseg_fiedler_profile, cut_capacity);
    FIELD(gcfseg_fiedler_profile, cut_positions);
    FIELD(gcfseg_fiedler_profile, thresholds);
    printf("sizeof.gcfseg_segment_mesh %zu\n", sizeof(gcfseg_segment_mesh));
    FIELD(gcfseg_segment_mesh, struct_size);
    FIELD(gcfseg_segment_mesh, n_vertices);
    FIELD(gcfseg_segment_mesh, n_faces);
    FIELD(gcfseg_segment_mesh, vertex_capacity);
    FIELD(gcfseg_segment_mesh, vertices);
    FIELD(gcfseg_segment_mesh, face_capacity);
    FIELD(gcfseg_segment_mesh, faces);
    FIELD(gcfseg_segment_mesh, triangles);
    printf("sizeof.gcfseg_boundaries %zu\n", sizeof(gcfseg_boundaries));
    FIELD(gcfseg_boundaries, struct_size);
    FIELD(gcfseg_boundaries, n_curves);
    FIELD(gcfseg_boundaries, n_points);
    FIELD(gcfseg_boundaries, curve_capacity);
    FIELD(gcfseg_boundaries, labels);
    FIELD(gcfseg_boundaries, closed);
    FIELD(gcfseg_boundaries, point_counts);
    FIELD(gcfseg_boundaries, point_capacity);
    FIELD(gcfseg_boundaries, points);
    printf("sizeof.gcfseg_remesh_params %zu\n", sizeof(gcfseg_remesh_params));
    FIELD(gcfseg_remesh_params, struct_size);
    FIELD(gcfseg_remesh_params, target_edge_length);
    FIELD(gcfseg_remesh_params, iterations);
    FIELD(gcfseg_remesh_params, feature_angle_deg);
    printf("sizeof.gcfseg_gcf_params %zu\n", sizeof(gcfseg_gcf_params));
    FIELD(gcfseg_gcf_params, struct_size);
    FIELD(gcfseg_gcf_params, k);
    FIELD(gcfseg_gcf_params, initial_metric);
    FIELD(gcfseg_gcf_params, mode);
    FIELD(gcfseg_gcf_params, landmarks);
    FIELD(gcfseg_gcf_params, iterations);
    FIELD(gcfseg_gcf_params, threads);
    FIELD(gcfseg_gcf_params, dims);
    FIELD(gcfseg_gcf_params, restarts);
    FIELD(gcfseg_gcf_params, split_connected);
    FIELD(gcfseg_gcf_params, time_step);
    FIELD(gcfseg_gcf_params, tolerance);
    FIELD(gcfseg_gcf_params, feature_weight);
    FIELD(gcfseg_gcf_params, sigma);
    FIELD(gcfseg_gcf_params, seed);
    FIELD(gcfseg_gcf_params, flow_vertices);
    FIELD(gcfseg_gcf_params, raw_boundaries);
    printf("sizeof.gcfseg_quality %zu\n", sizeof(gcfseg_quality));
    FIELD(gcfseg_quality, struct_size);
    FIELD(gcfseg_quality, rand_index_error);
    FIELD(gcfseg_quality, hamming_distance);
    FIELD(gcfseg_quality, missing_rate);
    FIELD(gcfseg_quality, false_alarm_rate);
    FIELD(gcfseg_quality, gce);
    FIELD(gcfseg_quality, lce);
    FIELD(gcfseg_quality, cut_discrepancy);
    FIELD(gcfseg_quality, average_radius);
    FIELD(gcfseg_quality, n_segments_a);
    FIELD(gcfseg_quality, n_segments_b);
    FIELD(gcfseg_quality, n_cut_vertices_a);
    FIELD(gcfseg_quality, n_cut_vertices_b);
    printf("sizeof.gcfseg_fiedler_peaks %zu\n", sizeof(gcfseg_fiedler_peaks));
    FIELD(gcfseg_fiedler_peaks, struct_size);
    FIELD(gcfseg_fiedler_peaks, n_peaks);
    FIELD(gcfseg_fiedler_peaks, level);
    FIELD(gcfseg_fiedler_peaks, floor_ratio);
    FIELD(gcfseg_fiedler_peaks, gap_ratio);
    FIELD(gcfseg_fiedler_peaks, automatic_k);
    FIELD(gcfseg_fiedler_peaks, capacity);
    FIELD(gcfseg_fiedler_peaks, positions);
    FIELD(gcfseg_fiedler_peaks, prominences);
    FIELD(gcfseg_fiedler_peaks, peak_rule_k);
    printf("sizeof.gcfseg_gcf_spectrum %zu\n", sizeof(gcfseg_gcf_spectrum));
    FIELD(gcfseg_gcf_spectrum, struct_size);
    FIELD(gcfseg_gcf_spectrum, n_vertices);
    FIELD(gcfseg_gcf_spectrum, n_eigenvalues);
    FIELD(gcfseg_gcf_spectrum, automatic_k);
    FIELD(gcfseg_gcf_spectrum, k);
    FIELD(gcfseg_gcf_spectrum, max_k);
    FIELD(gcfseg_gcf_spectrum, epsilon);
    FIELD(gcfseg_gcf_spectrum, capacity);
    FIELD(gcfseg_gcf_spectrum, eigenvalues);
    FIELD(gcfseg_gcf_spectrum, gaps);
    FIELD(gcfseg_gcf_spectrum, eigengap_k);
    gcfseg_gcf_params g;
    if (gcfseg_gcf_params_default(&g) != GCFSEG_OK) return 1;
    printf("gcf_default.struct_size %zu\n", g.struct_size);
    printf("gcf_default.k %u\n", g.k);
    printf("gcf_default.initial_metric %u\n", g.initial_metric);
    printf("gcf_default.mode %u\n", g.mode);
    printf("gcf_default.landmarks %u\n", g.landmarks);
    printf("gcf_default.iterations %u\n", g.iterations);
    printf("gcf_default.threads %u\n", g.threads);
    printf("gcf_default.dims %u\n", g.dims);
    printf("gcf_default.restarts %u\n", g.restarts);
    printf("gcf_default.split_connected %u\n", g.split_connected);
    printf("gcf_default.time_step %.17g\n", g.time_step);
    printf("gcf_default.tolerance %.17g\n", g.tolerance);
    printf("gcf_default.feature_weight %.17g\n", g.feature_weight);
    printf("gcf_default.sigma %.17g\n", g.sigma);
    printf("gcf_default.seed %llu\n", (unsigned long long)g.seed);
    printf("gcf_default.flow_vertices %u\n", g.flow_vertices);
    printf("const.GCFSEG_METRIC_HEAT %d\n", GCFSEG_METRIC_HEAT);
    printf("const.GCFSEG_METRIC_DIJKSTRA %d\n", GCFSEG_METRIC_DIJKSTRA);
    printf("const.GCFSEG_METRIC_EUCLIDEAN %d\n", GCFSEG_METRIC_EUCLIDEAN);
    printf("const.GCFSEG_METRIC_GPS %d\n", GCFSEG_METRIC_GPS);
    printf("const.GCFSEG_MODE_AUTO %d\n", GCFSEG_MODE_AUTO);
    printf("const.GCFSEG_MODE_EXACT %d\n", GCFSEG_MODE_EXACT);
    printf("const.GCFSEG_MODE_LANDMARK %d\n", GCFSEG_MODE_LANDMARK);
    gcfseg_fiedler_params p;
    if (gcfseg_fiedler_params_default(&p) != GCFSEG_OK) return 1;
    printf("default.k %u\n", p.k);
    printf("default.weights %u\n", p.weights);
    printf("default.window %.17g\n", p.window);
    printf("default.n_thresholds %zu\n", p.n_thresholds);
    printf("default.split_connected %u\n", p.split_connected);
    printf("default.filter %u\n", p.filter);
    printf("const.GCFSEG_ABI_VERSION %d\n", GCFSEG_ABI_VERSION);
    printf("const.GCFSEG_NO_LABEL %u\n", (unsigned)GCFSEG_NO_LABEL);
    printf("const.GCFSEG_WEIGHTS_UNIT %d\n", GCFSEG_WEIGHTS_UNIT);
    printf("const.GCFSEG_WEIGHTS_COTANGENT %d\n", GCFSEG_WEIGHTS_COTANGENT);
    printf("const.GCFSEG_WEIGHTS_GCF %d\n", GCFSEG_WEIGHTS_GCF);
    printf("const.GCFSEG_FILTER_ABSOLUTE_THEN_AVERAGE %d\n", GCFSEG_FILTER_ABSOLUTE_THEN_AVERAGE);
    printf("const.GCFSEG_FILTER_AVERAGE_THEN_ABSOLUTE %d\n", GCFSEG_FILTER_AVERAGE_THEN_ABSOLUTE);
    printf("const.GCFSEG_VERTEX %d\n", GCFSEG_VERTEX);
    printf("const.GCFSEG_FACE %d\n", GCFSEG_FACE);
    for (int s = GCFSEG_OK; s <= GCFSEG_INTERNAL_ERROR; s++) printf("status.%d %d\n", s, s);
    printf("version %s\n", gcfseg_version());
    return 0;
}

static void *read_all(FILE *f, size_t bytes) {
    void *p = malloc(bytes ? bytes : 1);
    if (!p || fread(p, 1, bytes, f) != bytes) {
        fprintf(stderr, "c_reference: short mesh file\n");
        exit(2);
    }
    return p;
}

static void put(FILE *f, const void *p, size_t bytes) {
    if (bytes && fwrite(p, 1, bytes, f) != bytes) {
        fprintf(stderr, "c_reference: write failed\n");
        exit(2);
    }
}

static void put_u64(FILE *f, uint64_t v) { put(f, &v, sizeof v); }
static void put_f64(FILE *f, double v) { put(f, &v, sizeof v); }

static int fail(FILE *out, gcfseg_status s) {
    int32_t status = (int32_t)s;
    put(out, &status, sizeof status);
    char msg[4096];
    size_t n = gcfseg_last_error_message(msg, sizeof msg);
    if (n >= sizeof msg) n = sizeof msg - 1;
    put_u64(out, n);
    put(out, msg, n);
    fclose(out);
    return 0;
}

/* Sets one field of *g from "key=value"; returns 0 when the key is not a field. */
static int set_gcf_field(gcfseg_gcf_params *g, const char *key, const char *val) {
    unsigned long u = strtoul(val, NULL, 10);
    if (!strcmp(key, "k")) g->k = (uint32_t)u;
    else if (!strcmp(key, "initial_metric")) g->initial_metric = (uint32_t)u;
    else if (!strcmp(key, "mode")) g->mode = (uint32_t)u;
    else if (!strcmp(key, "landmarks")) g->landmarks = (uint32_t)u;
    else if (!strcmp(key, "iterations")) g->iterations = (uint32_t)u;
    else if (!strcmp(key, "threads")) g->threads = (uint32_t)u;
    else if (!strcmp(key, "dims")) g->dims = (uint32_t)u;
    else if (!strcmp(key, "restarts")) g->restarts = (uint32_t)u;
    else if (!strcmp(key, "split_connected")) g->split_connected = (uint32_t)u;
    else if (!strcmp(key, "time_step")) g->time_step = strtod(val, NULL);
    else if (!strcmp(key, "tolerance")) g->tolerance = strtod(val, NULL);
    else if (!strcmp(key, "feature_weight")) g->feature_weight = strtod(val, NULL);
    else if (!strcmp(key, "sigma")) g->sigma = strtod(val, NULL);
    else if (!strcmp(key, "seed")) g->seed = (uint64_t)strtoull(val, NULL, 10);
    else if (!strcmp(key, "flow_vertices")) g->flow_vertices = (uint32_t)u;
    else return 0;
    return 1;
}

static int segment(int argc, char **argv) {
    FILE *in = fopen(argv[2], "rb");
    if (!in) {
        perror(argv[2]);
        return 2;
    }
    uint64_t nv = 0, nf = 0;
    if (fread(&nv, 8, 1, in) != 1 || fread(&nf, 8, 1, in) != 1) return 2;
    double *pos = read_all(in, nv * 3 * sizeof(double));
    uint32_t *tri = read_all(in, nf * 3 * sizeof(uint32_t));
    fclose(in);
    FILE *out = fopen(argv[3], "wb");
    if (!out) {
        perror(argv[3]);
        return 2;
    }

    gcfseg_fiedler_params p;
    gcfseg_fiedler_params_default(&p);
    gcfseg_gcf_params g;
    gcfseg_gcf_params_default(&g);
    int gcf_metric_first = 0;
    double thresholds[256];
    long refine = -1;
    unsigned refine_k = 2;
    for (int i = 4; i < argc; i++) {
        char *eq = strchr(argv[i], '=');
        if (!eq) return 2;
        *eq = 0;
        const char *key = argv[i], *val = eq + 1;
        if (!strcmp(key, "k")) p.k = (uint32_t)strtoul(val, NULL, 10);
        else if (!strcmp(key, "weights")) p.weights = (uint32_t)strtoul(val, NULL, 10);
        else if (!strcmp(key, "window")) p.window = strtod(val, NULL);
        else if (!strcmp(key, "filter")) p.filter = (uint32_t)strtoul(val, NULL, 10);
        else if (!strcmp(key, "split")) p.split_connected = (uint32_t)strtoul(val, NULL, 10);
        else if (!strcmp(key, "refine")) refine = strtol(val, NULL, 10);
        else if (!strcmp(key, "refine_k")) refine_k = (unsigned)strtoul(val, NULL, 10);
        else if (!strcmp(key, "gcf_metric")) gcf_metric_first = (int)strtol(val, NULL, 10);
        else if (!strncmp(key, "gcf.", 4)) {
            if (!set_gcf_field(&g, key + 4, val)) {
                fprintf(stderr, "c_reference: unknown key %s\n", key);
                return 2;
            }
            gcf_metric_first = 1;
        } else if (!strcmp(key, "thresholds")) {
            size_t n = 0;
            char *s = (char *)val, *end;
            while (*s && n < 256) {
                thresholds[n++] = strtod(s, &end);
                s = (*end == ',') ? end + 1 : end;
            }
            p.thresholds = thresholds;
            p.n_thresholds = n;
        } else {
            fprintf(stderr, "c_reference: unknown key %s\n", key);
            return 2;
        }
    }

    gcfseg_mesh *m = NULL;
    gcfseg_status s = gcfseg_mesh_new(pos, nv, tri, nf, &m);
    if (s != GCFSEG_OK) return fail(out, s);
    if (gcf_metric_first) {
        s = gcfseg_compute_gcf_metric(m, &g);
        if (s != GCFSEG_OK) return fail(out, s);
    }
    s = gcfseg_fiedler_segment(m, &p);
    if (s != GCFSEG_OK) return fail(out, s);
    if (refine >= 0) {
        gcfseg_fiedler_params r = p;
        r.k = refine_k;
        r.thresholds = NULL;
        r.n_thresholds = 0;
        s = gcfseg_fiedler_refine(m, (uint32_t)refine, &r);
        if (s != GCFSEG_OK) return fail(out, s);
    }

    int32_t ok = 0;
    put(out, &ok, sizeof ok);
    gcfseg_mesh_stats st;
    st.struct_size = sizeof st;
    if (gcfseg_mesh_info(m, &st) != GCFSEG_OK) return 3;
    uint64_t counts[11] = {st.n_vertices, st.n_faces, st.n_edges, st.n_components,
                           st.n_boundary_edges, st.n_nonmanifold_edges,
                           st.n_nonmanifold_vertices, st.n_degenerate_faces,
                           st.n_duplicate_faces, st.n_unreferenced_vertices, 0};
    put(out, counts, 10 * sizeof(uint64_t));
    put_f64(out, st.surface_area);
    put_f64(out, st.bbox_diagonal);

    size_t count = 0, ncomp = 0;
    if (gcfseg_segment_count(m, &count) != GCFSEG_OK) return 3;
    put_u64(out, count);
    uint32_t *vl = malloc((nv ? nv : 1) * sizeof *vl), *fl = malloc((nf ? nf : 1) * sizeof *fl);
    double *fv = malloc((nv ? nv : 1) * sizeof *fv);
    if (gcfseg_get_labels(m, GCFSEG_VERTEX, vl, nv) != GCFSEG_OK) return 3;
    if (gcfseg_get_labels(m, GCFSEG_FACE, fl, nf) != GCFSEG_OK) return 3;
    if (gcfseg_get_fiedler_vector(m, fv, nv) != GCFSEG_OK) return 3;
    put(out, vl, nv * sizeof *vl);
    put(out, fl, nf * sizeof *fl);
    put(out, fv, nv * sizeof *fv);
    if (gcfseg_fiedler_component_count(m, &ncomp) != GCFSEG_OK) return 3;
    put_u64(out, ncomp);
    for (size_t c = 0; c < ncomp; c++) {
        gcfseg_fiedler_profile pr;
        memset(&pr, 0, sizeof pr);
        pr.struct_size = sizeof pr;
        if (gcfseg_get_fiedler_profile(m, c, &pr) != GCFSEG_OK) return 3;
        size_t n = pr.n_vertices, nc = pr.n_cuts;
        pr.capacity = n;
        pr.cut_capacity = nc;
        pr.vertices = malloc((n ? n : 1) * sizeof(uint32_t));
        pr.sorted = malloc((n ? n : 1) * sizeof(double));
        pr.second_diff = malloc((n ? n : 1) * sizeof(double));
        pr.filtered = malloc((n ? n : 1) * sizeof(double));
        pr.cut_positions = malloc((nc ? nc : 1) * sizeof(uint32_t));
        pr.thresholds = malloc((nc ? nc : 1) * sizeof(double));
        if (gcfseg_get_fiedler_profile(m, c, &pr) != GCFSEG_OK) return 3;
        put_u64(out, n);
        put_u64(out, pr.window);
        put_u64(out, nc);
        put_f64(out, pr.lambda2);
        put_f64(out, pr.lambda3);
        put(out, &pr.multiplicity, sizeof pr.multiplicity);
        put(out, pr.vertices, n * sizeof(uint32_t));
        put(out, pr.sorted, n * sizeof(double));
        put(out, pr.second_diff, n * sizeof(double));
        put(out, pr.filtered, n * sizeof(double));
        put(out, pr.cut_positions, nc * sizeof(uint32_t));
        put(out, pr.thresholds, nc * sizeof(double));
        free(pr.vertices);
        free(pr.sorted);
        free(pr.second_diff);
        free(pr.filtered);
        free(pr.cut_positions);
        free(pr.thresholds);
    }
    fclose(out);
    gcfseg_mesh_free(m);
    free(vl);
    free(fl);
    free(fv);
    free(pos);
    free(tri);
    return 0;
}

static int gcf(int argc, char **argv) {
    FILE *in = fopen(argv[2], "rb");
    if (!in) {
        perror(argv[2]);
        return 2;
    }
    uint64_t nv = 0, nf = 0;
    if (fread(&nv, 8, 1, in) != 1 || fread(&nf, 8, 1, in) != 1) return 2;
    double *pos = read_all(in, nv * 3 * sizeof(double));
    uint32_t *tri = read_all(in, nf * 3 * sizeof(uint32_t));
    fclose(in);
    FILE *out = fopen(argv[3], "wb");
    if (!out) {
        perror(argv[3]);
        return 2;
    }
    gcfseg_gcf_params g;
    gcfseg_gcf_params_default(&g);
    long distance = -1, refine = -1;
    unsigned refine_k = 2;
    for (int i = 4; i < argc; i++) {
        char *eq = strchr(argv[i], '=');
        if (!eq) return 2;
        *eq = 0;
        const char *key = argv[i], *val = eq + 1;
        if (!strcmp(key, "distance")) distance = strtol(val, NULL, 10);
        else if (!strcmp(key, "refine")) refine = strtol(val, NULL, 10);
        else if (!strcmp(key, "refine_k")) refine_k = (unsigned)strtoul(val, NULL, 10);
        else if (!set_gcf_field(&g, key, val)) {
            fprintf(stderr, "c_reference: unknown key %s\n", key);
            return 2;
        }
    }
    gcfseg_mesh *m = NULL;
    gcfseg_status s = gcfseg_mesh_new(pos, nv, tri, nf, &m);
    if (s != GCFSEG_OK) return fail(out, s);
    int32_t ok = 0;
    if (distance >= 0) {
        double *field = malloc((nv ? nv : 1) * sizeof *field);
        s = gcfseg_gcf_distance(m, (uint32_t)distance, &g, field, nv);
        if (s != GCFSEG_OK) return fail(out, s);
        put(out, &ok, sizeof ok);
        put(out, field, nv * sizeof *field);
        free(field);
    } else {
        s = gcfseg_gcf_segment(m, &g);
        if (s != GCFSEG_OK) return fail(out, s);
        if (refine >= 0) {
            gcfseg_fiedler_params r;
            gcfseg_fiedler_params_default(&r);
            r.k = refine_k;
            s = gcfseg_fiedler_refine(m, (uint32_t)refine, &r);
            if (s != GCFSEG_OK) return fail(out, s);
        }
        size_t count = 0;
        if (gcfseg_segment_count(m, &count) != GCFSEG_OK) return 3;
        uint32_t *vl = malloc((nv ? nv : 1) * sizeof *vl), *fl = malloc((nf ? nf : 1) * sizeof *fl);
        if (gcfseg_get_labels(m, GCFSEG_VERTEX, vl, nv) != GCFSEG_OK) return 3;
        if (gcfseg_get_labels(m, GCFSEG_FACE, fl, nf) != GCFSEG_OK) return 3;
        put(out, &ok, sizeof ok);
        put_u64(out, count);
        put(out, vl, nv * sizeof *vl);
        put(out, fl, nf * sizeof *fl);
        free(vl);
        free(fl);
    }
    fclose(out);
    gcfseg_mesh_free(m);
    free(pos);
    free(tri);
    return 0;
}

int main(int argc, char **argv) {
    if (argc >= 2 && !strcmp(argv[1], "layout")) return layout();
    if (argc >= 4 && !strcmp(argv[1], "segment")) return segment(argc, argv);
    if (argc >= 4 && !strcmp(argv[1], "gcf")) return gcf(argc, argv);
    fprintf(stderr, "usage: c_reference layout | segment MESH.bin OUT.bin [key=value...] | "
                    "gcf MESH.bin OUT.bin [key=value...]\n");
    return 2;
}
