// gcfseg.hpp built with -fno-exceptions: only the try_ forms exist, and they report every
// failure as a Result (status and message), cancellation included.
#include "gcfseg.hpp"

#include "check.hpp"
#include "meshes.hpp"

static_assert(GCFSEG_HPP_EXCEPTIONS == 0, "this test is compiled with -fno-exceptions");

int main() {
    check::section("no exceptions: Results");
    const meshes::Arrays bell = meshes::dumbbell();
    meshes::Arrays bad = bell;
    bad.triangles[5] = 1u << 30;
    auto failed = gcfseg::Mesh::create(bad.positions, bad.triangles);
    CHECK(!failed && failed.status() == gcfseg::Status::InvalidMesh);
    CHECK(failed.message().find("triangle 1") != std::string::npos);

    auto created = gcfseg::Mesh::create(bell.positions.data(), bell.n_vertices(),
                                        bell.triangles.data(), bell.n_triangles());
    CHECK(created.ok());
    gcfseg::Mesh mesh = std::move(created).value();
    CHECK(mesh.try_face_labels().status() == gcfseg::Status::NotReady);

    gcfseg::FiedlerParams params;
    params.k = 0;
    gcfseg::Result<void> r = mesh.try_fiedler_segment(params);
    CHECK(r.status() == gcfseg::Status::InvalidArgument && !r.message().empty());

    // Cancel from the callable, then succeed on the same handle.
    int calls = 0;
    CHECK(mesh.try_set_progress([&calls](float, const char *) { return ++calls < 2; }).ok());
    params.k = 3;
    CHECK(mesh.try_fiedler_segment(params).status() == gcfseg::Status::Cancelled);
    CHECK_EQ(calls, 2);
    CHECK(mesh.try_clear_progress().ok());
    CHECK(mesh.try_fiedler_segment(params).ok());
    auto labels = mesh.try_face_labels();
    CHECK(labels.ok() && labels->size() == bell.n_triangles());
    auto count = mesh.try_segment_count();
    CHECK(count.ok() && *count == 3);
    auto profile = mesh.try_fiedler_profile(0);
    CHECK(profile.ok() && profile->cut_positions.size() == 2);
    CHECK(mesh.try_fiedler_profile(3).status() == gcfseg::Status::InvalidArgument);
    return check::finish();
}
