// A library of another ABI version is refused when a Mesh is created. This program defines
// gcfseg_abi_version itself: the executable's definition comes first in symbol lookup, so
// the wrapper sees "a libgcfseg of ABI version GCFSEG_ABI_VERSION + 1" while every other
// function is the real library's.
#include "gcfseg.hpp"

#include "check.hpp"
#include "meshes.hpp"

extern "C" uint32_t gcfseg_abi_version(void) { return GCFSEG_ABI_VERSION + 1; }

int main() {
    check::section("ABI version checked at construction");
    const meshes::Arrays box = meshes::box();
    auto r = gcfseg::Mesh::create(box.positions, box.triangles);
    CHECK(r.status() == gcfseg::Status::AbiMismatch);
    CHECK(r.message().find("ABI version " + std::to_string(GCFSEG_ABI_VERSION + 1)) !=
          std::string::npos);
    bool thrown = false;
    try {
        gcfseg::Mesh mesh(box.positions, box.triangles);
    } catch (const gcfseg::Error &e) {
        thrown = e.status() == gcfseg::Status::AbiMismatch &&
                 std::string(e.what()).find("ABI mismatch") != std::string::npos;
    }
    CHECK(thrown);
    return check::finish();
}
