/* Segments a mesh read from an OFF file with the C API: the Fiedler method and the GCF method,
 * each with k = 0 (the number of segments chosen automatically), then writes the GCF face
 * labels, one per line. From the repository root:
 *
 *   cargo build --release -p gcfseg-capi
 *   cc examples/c/segment_off.c -Iinclude -Ltarget/release -lgcfseg \
 *       -Wl,-rpath,$PWD/target/release -o segment_off
 *   ./segment_off tests/data/decimated-knight.off knight.labels
 *
 * The whole API: docs/c-api.md. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gcfseg.h"

/* A small OFF reader: "OFF", the counts, the vertices, then faces as "N i0 ... iN-1" (polygons
 * are fanned into triangles). Comments (#) are not handled. Returns 0 on success. */
static int read_off(const char *path, double **positions, size_t *n_vertices, uint32_t **triangles,
                    size_t *n_triangles) {
    FILE *f = fopen(path, "r");
    char magic[4] = {0};
    unsigned long nv = 0, nf = 0, ne = 0;
    int ok = f && fscanf(f, "%3s %lu %lu %lu", magic, &nv, &nf, &ne) == 4 && strcmp(magic, "OFF") == 0;
    *positions = ok ? malloc(3 * nv * sizeof(double) + 1) : NULL;
    *triangles = NULL;
    *n_vertices = nv;
    *n_triangles = 0;
    for (size_t i = 0; ok && i < 3 * nv; i++) ok = fscanf(f, "%lf", &(*positions)[i]) == 1;
    size_t capacity = 0;
    for (size_t face = 0; ok && face < nf; face++) {
        unsigned long corners, first, previous, next;
        ok = fscanf(f, "%lu %lu %lu", &corners, &first, &previous) == 3 && corners >= 3;
        for (unsigned long c = 2; ok && c < corners; c++, previous = next) {
            ok = fscanf(f, "%lu", &next) == 1;
            if (ok && *n_triangles == capacity) {
                capacity = capacity ? 2 * capacity : nf + 1;
                uint32_t *grown = realloc(*triangles, 3 * capacity * sizeof(uint32_t));
                ok = grown != NULL;
                if (ok) *triangles = grown;
            }
            if (ok) {
                uint32_t *t = *triangles + 3 * (*n_triangles)++;
                t[0] = (uint32_t)first, t[1] = (uint32_t)previous, t[2] = (uint32_t)next;
            }
        }
    }
    if (f) fclose(f);
    if (!ok) {
        fprintf(stderr, "%s: cannot read it as an OFF file\n", path);
        free(*positions);
        free(*triangles);
    }
    return ok ? 0 : 1;
}

/* Prints the status with the library's message for the failed call; returns 1. */
static int report(const char *what, gcfseg_status s) {
    char message[512];
    gcfseg_last_error_message(message, sizeof message);
    fprintf(stderr, "%s: %s: %s\n", what, gcfseg_status_str(s), message);
    return 1;
}

/* Prints what the last segmentation call did other than asked (a k it could not reach...). */
static void print_warnings(const gcfseg_mesh *mesh) {
    size_t n = 0;
    char text[512];
    gcfseg_warning_count(mesh, &n);
    for (size_t w = 0; w < n; w++)
        if (gcfseg_get_warning(mesh, w, text, sizeof text) > 0) printf("warning: %s\n", text);
}

/* Both methods on `mesh`, then the GCF face labels written to `output`. Returns 0 on success. */
static int segment(gcfseg_mesh *mesh, size_t n_triangles, const char *output) {
    size_t count = 0;

    /* The Fiedler method: start from the defaults, then change what you need. */
    gcfseg_fiedler_params fiedler;
    gcfseg_fiedler_params_default(&fiedler);
    fiedler.k = 0; /* automatic, per connected component */
    gcfseg_status s = gcfseg_fiedler_segment(mesh, &fiedler);
    if (s == GCFSEG_OK) s = gcfseg_segment_count(mesh, &count);
    if (s != GCFSEG_OK) return report("gcfseg_fiedler_segment", s);
    printf("Fiedler: %zu segments\n", count);
    print_warnings(mesh);
    if (count == 0) return fprintf(stderr, "Fiedler: no segment\n"), 1;

    /* The GCF method; its result replaces the Fiedler one on the mesh. */
    gcfseg_gcf_params gcf;
    gcfseg_gcf_params_default(&gcf);
    gcf.k = 0; /* automatic */
    s = gcfseg_gcf_segment(mesh, &gcf);
    if (s == GCFSEG_OK) s = gcfseg_segment_count(mesh, &count);
    if (s != GCFSEG_OK) return report("gcfseg_gcf_segment", s);
    printf("GCF: %zu segments\n", count);
    print_warnings(mesh);
    if (count == 0) return fprintf(stderr, "GCF: no segment\n"), 1;

    /* One label per triangle, in the order given to gcfseg_mesh_new. */
    uint32_t *labels = malloc(n_triangles * sizeof(uint32_t) + 1);
    if (!labels) return fprintf(stderr, "out of memory\n"), 1;
    s = gcfseg_get_labels(mesh, GCFSEG_FACE, labels, n_triangles);
    if (s != GCFSEG_OK) {
        free(labels);
        return report("gcfseg_get_labels", s);
    }
    FILE *out = fopen(output, "w");
    for (size_t t = 0; out && t < n_triangles; t++) fprintf(out, "%u\n", labels[t]);
    free(labels);
    if (!out || fclose(out) != 0) return fprintf(stderr, "cannot write %s\n", output), 1;
    printf("wrote %s\n", output);
    return 0;
}

int main(int argc, char **argv) {
    const char *input = argc > 1 ? argv[1] : "tests/data/decimated-knight.off";
    const char *output = argc > 2 ? argv[2] : "segment_off.labels";
    if (gcfseg_abi_version() != GCFSEG_ABI_VERSION) {
        fprintf(stderr, "libgcfseg's ABI differs from gcfseg.h's\n");
        return 1;
    }

    double *positions;
    uint32_t *triangles;
    size_t n_vertices, n_triangles;
    if (read_off(input, &positions, &n_vertices, &triangles, &n_triangles)) return 1;
    printf("%s: %zu vertices, %zu triangles\n", input, n_vertices, n_triangles);

    /* The library copies the arrays: they may be freed once the mesh exists. */
    gcfseg_mesh *mesh = NULL;
    gcfseg_status s = gcfseg_mesh_new(positions, n_vertices, triangles, n_triangles, &mesh);
    free(positions);
    free(triangles);
    if (s != GCFSEG_OK) return report("gcfseg_mesh_new", s);

    int failed = segment(mesh, n_triangles, output);
    gcfseg_mesh_free(mesh);
    return failed;
}
