// gcfseg.hpp built with -fno-exceptions: only the try_ forms exist, and they report every
// failure as a Result (status and message), cancellation included.
#include "gcfseg.hpp"

#include "check.hpp"
#include "meshes.hpp"

#include <cmath>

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
    params.window = 2.0; // outside (0, 1); a k above what the mesh allows is best effort
    gcfseg::Result<void> r = mesh.try_fiedler_segment(params);
    CHECK(r.status() == gcfseg::Status::InvalidArgument && !r.message().empty());
    params = gcfseg::FiedlerParams();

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

    // The GCF forms (on the small box: a few exact flows).
    check::section("no exceptions: GCF Results");
    const meshes::Arrays box = meshes::box();
    auto small = gcfseg::Mesh::create(box.positions, box.triangles);
    CHECK(small.ok());
    gcfseg::FiedlerParams gcf_weights;
    gcf_weights.k = 2;
    gcf_weights.weights = gcfseg::Weights::Gcf;
    CHECK(small->try_fiedler_segment(gcf_weights).status() == gcfseg::Status::NotReady);
    const gcfseg::GcfParams gcf = gcfseg::GcfParams().with_k(2).with_iterations(3);
    auto refused = small->try_gcf_segment(gcfseg::GcfParams(gcf).with_time_step(-1));
    CHECK(refused.status() == gcfseg::Status::InvalidArgument && !refused.message().empty());
    CHECK(small->try_compute_gcf_metric(gcf).ok());
    CHECK(small->try_fiedler_segment(gcf_weights).ok());
    CHECK(small->try_gcf_segment(gcf).ok());
    auto count2 = small->try_segment_count();
    CHECK(count2.ok() && *count2 >= 2);
    auto field = small->try_gcf_distance(0, gcf);
    CHECK(field.ok() && field->size() == box.n_vertices() && std::isfinite((*field)[0]));
    CHECK(small->try_gcf_distance(99, gcf).status() == gcfseg::Status::InvalidArgument);
    calls = 0;
    CHECK(small->try_set_progress([&calls](float, const char *) { return ++calls < 2; }).ok());
    CHECK(small->try_compute_gcf_metric(gcfseg::GcfParams(gcf).with_iterations(4)).status() ==
          gcfseg::Status::Cancelled);
    return check::finish();
}
