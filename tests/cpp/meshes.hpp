// Generated test meshes (flat arrays: 3 doubles per vertex, 3 indices per triangle).
#ifndef GCFSEG_TESTS_MESHES_HPP
#define GCFSEG_TESTS_MESHES_HPP

#include <cmath>
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

namespace meshes {
struct Arrays {
    std::vector<double> positions;
    std::vector<std::uint32_t> triangles;
    std::size_t n_vertices() const { return positions.size() / 3; }
    std::size_t n_triangles() const { return triangles.size() / 3; }
};

/// The README's closed 2 x 1 x 1 box: rings of 4 vertices at x = 0, 1, 2; 12 vertices,
/// 20 triangles (two end caps, 16 sides).
inline Arrays box() {
    Arrays m;
    for (int x = 0; x < 3; x++)
        for (int j = 0; j < 4; j++)
            m.positions.insert(m.positions.end(),
                               {double(x), double(j == 1 || j == 2), double(j >= 2)});
    m.triangles = {0, 2, 1, 0, 3, 2, 8, 9, 10, 8, 10, 11};
    for (std::uint32_t x = 0; x < 2; x++)
        for (std::uint32_t j = 0; j < 4; j++) {
            std::uint32_t a = 4 * x + j, b = 4 * x + (j + 1) % 4, c = b + 4, d = a + 4;
            m.triangles.insert(m.triangles.end(), {a, b, c, a, c, d});
        }
    return m;
}

/// A closed tube of `rings` rings of `around` vertices along x whose radius narrows in the
/// middle (a dumbbell-like surface of revolution), capped at both ends by a centre vertex.
/// Big enough (rings * around > 400) to take the sparse solver path. Consistently oriented
/// (OpenMesh refuses faces that are not).
inline Arrays dumbbell(int rings = 60, int around = 24) {
    const double pi = 3.14159265358979323846;
    Arrays m;
    for (int i = 0; i < rings; i++) {
        double x = 4.0 * i / (rings - 1) - 2.0;
        double r = 0.25 + 0.75 * std::fabs(std::sin(pi * x / 2.0));
        for (int j = 0; j < around; j++) {
            double t = 2 * pi * j / around;
            m.positions.insert(m.positions.end(), {x, r * std::cos(t), r * std::sin(t)});
        }
    }
    const auto ring = [&](int i, int j) {
        return static_cast<std::uint32_t>(i * around + (j % around));
    };
    for (int i = 0; i + 1 < rings; i++)
        for (int j = 0; j < around; j++)
            m.triangles.insert(m.triangles.end(), {ring(i, j), ring(i + 1, j), ring(i + 1, j + 1),
                                                   ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)});
    const std::uint32_t left = static_cast<std::uint32_t>(m.n_vertices());
    m.positions.insert(m.positions.end(), {-2.1, 0.0, 0.0});
    const std::uint32_t right = left + 1;
    m.positions.insert(m.positions.end(), {2.1, 0.0, 0.0});
    for (int j = 0; j < around; j++) {
        m.triangles.insert(m.triangles.end(), {left, ring(0, j), ring(0, j + 1)});
        m.triangles.insert(m.triangles.end(), {right, ring(rings - 1, j + 1), ring(rings - 1, j)});
    }
    return m;
}
/// A triangle-only ASCII OFF file, as the project's test meshes in tests/data are (no
/// comments, one "3 a b c" line per face); an empty Arrays when the file is not that.
inline Arrays read_off(const std::string &path) {
    Arrays m;
    std::ifstream in(path);
    std::string magic;
    std::size_t nv = 0, nf = 0, ne = 0;
    if (!(in >> magic >> nv >> nf >> ne) || magic != "OFF") return {};
    m.positions.resize(3 * nv);
    for (double &x : m.positions)
        if (!(in >> x)) return {};
    for (std::size_t f = 0; f < nf; f++) {
        std::uint32_t n = 0, a = 0, b = 0, c = 0;
        if (!(in >> n >> a >> b >> c) || n != 3) return {};
        m.triangles.insert(m.triangles.end(), {a, b, c});
    }
    return m;
}
} // namespace meshes

#endif
