// CGAL's shape-diameter-function segmentation of one OFF mesh, the reference of
// bench/cgal_side_by_side.py (a benchmark, not part of the library or its tests).
//
//     sdf_segment MESH.off K LABELS.seg
//
// Reads MESH.off into a CGAL::Surface_mesh, computes CGAL::sdf_values with its documented
// defaults (cone angle 2/3 pi, 25 rays, postprocessing) and CGAL::segmentation_from_sdf_values
// with K clusters and the default smoothing lambda (0.26), on one thread (CGAL's
// Surface_mesh_segmentation has no parallel code path). Writes one segment id per face and
// line to LABELS.seg, in the OFF file's face order: Surface_mesh numbers faces in the order it
// reads them, and the face count is checked against the file's header. Prints one line:
//
//     faces=F vertices=V k=K segments=S read_s=R sdf_s=T graphcut_s=G
//
// Exit status 0 on success; 1 with a message on stderr when the mesh cannot be read, is not a
// triangle mesh, or its face count differs from the header's.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/helpers.h>
#include <CGAL/mesh_segmentation.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
typedef CGAL::Surface_mesh<K::Point_3> Mesh;
typedef Mesh::Face_index Face;

static double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// The face count of an OFF header ("OFF" then "V F E", comments and blank lines skipped).
static long off_face_count(const char* path) {
  std::ifstream in(path);
  std::string line, magic;
  bool have_magic = false;
  while (std::getline(in, line)) {
    std::size_t hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    std::istringstream words(line);
    if (!have_magic) {
      if (!(words >> magic)) continue;
      have_magic = true;
      if (magic != "OFF") return -1;  // counts on the magic's line are not handled here
      long v, f;
      if (words >> v >> f) return f;
      continue;
    }
    long v, f;
    if (words >> v >> f) return f;
    if (!line.empty() && line.find_first_not_of(" \t\r") != std::string::npos) return -1;
  }
  return -1;
}

int main(int argc, char** argv) {
  if (argc != 4) {
    std::cerr << "usage: sdf_segment MESH.off K LABELS.seg\n";
    return 2;
  }
  const char* input = argv[1];
  long k = std::strtol(argv[2], nullptr, 10);
  if (k < 1) {
    std::cerr << "sdf_segment: K must be a positive integer\n";
    return 2;
  }

  auto t = std::chrono::steady_clock::now();
  Mesh mesh;
  std::ifstream in(input);
  if (!in || !CGAL::IO::read_OFF(in, mesh) || mesh.is_empty()) {
    std::cerr << "sdf_segment: " << input << ": CGAL cannot read it as a Surface_mesh\n";
    return 1;
  }
  double read_s = seconds_since(t);
  long expected = off_face_count(input);
  if (expected < 0 || static_cast<long>(mesh.number_of_faces()) != expected) {
    std::cerr << "sdf_segment: " << input << ": " << mesh.number_of_faces()
              << " faces read, the header says " << expected << "\n";
    return 1;
  }
  if (!CGAL::is_triangle_mesh(mesh)) {
    std::cerr << "sdf_segment: " << input << ": not a triangle mesh\n";
    return 1;
  }

  typedef Mesh::Property_map<Face, double> Sdf_map;
  typedef Mesh::Property_map<Face, std::size_t> Segment_map;
  Sdf_map sdf = mesh.add_property_map<Face, double>("f:sdf").first;
  Segment_map segment = mesh.add_property_map<Face, std::size_t>("f:segment").first;

  t = std::chrono::steady_clock::now();
  CGAL::sdf_values(mesh, sdf);
  double sdf_s = seconds_since(t);

  t = std::chrono::steady_clock::now();
  std::size_t segments =
      CGAL::segmentation_from_sdf_values(mesh, sdf, segment, static_cast<std::size_t>(k));
  double graphcut_s = seconds_since(t);

  std::ofstream out(argv[3]);
  // Face indices 0 .. F-1 in the order read_OFF added them: the file's order.
  for (std::size_t i = 0; i < mesh.number_of_faces(); ++i) out << segment[Face(i)] << '\n';
  out.close();
  if (!out) {
    std::cerr << "sdf_segment: cannot write " << argv[3] << "\n";
    return 1;
  }
  std::printf("faces=%zu vertices=%zu k=%ld segments=%zu read_s=%.6f sdf_s=%.6f graphcut_s=%.6f\n",
              static_cast<std::size_t>(mesh.number_of_faces()),
              static_cast<std::size_t>(mesh.number_of_vertices()), k, segments, read_s, sdf_s,
              graphcut_s);
  return 0;
}
