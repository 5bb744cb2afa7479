# gcfseg for C and C++ consumers: builds libgcfseg with cargo (or takes one already built),
# and installs it with its headers, a CMake package (find_package(gcfseg)) and pkg-config
# files (gcfseg.pc, gcfseg-openmesh.pc).
#
#   cmake -S . -B build/cpp -DCMAKE_BUILD_TYPE=Release
#   cmake --build build/cpp
#   cmake --install build/cpp --prefix /opt/gcfseg
#
# Options:
#   GCFSEG_LIBRARY=/path/libgcfseg.so  use this library instead of running cargo
#   GCFSEG_CARGO_TARGET_DIR=dir        cargo's target directory (default: the repository's
#                                      target/, so a `cargo build --release` is reused)
#   GCFSEG_BUILD_TESTS=ON              the C++ tests (tests/cpp, CTest; needs OpenMesh)
cmake_minimum_required(VERSION 3.16)

# One version, Cargo.toml's (the C header's version macros are checked against it too).
file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/Cargo.toml" _gcfseg_version_line
     REGEX "^version = \"[0-9]+\\.[0-9]+\\.[0-9]+\"" LIMIT_COUNT 1)
string(REGEX MATCH "[0-9]+\\.[0-9]+\\.[0-9]+" _gcfseg_version "${_gcfseg_version_line}")
project(gcfseg VERSION ${_gcfseg_version} LANGUAGES C CXX)

file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/include/gcfseg.h" _gcfseg_abi_line
     REGEX "^#define GCFSEG_ABI_VERSION [0-9]+")
string(REGEX MATCH "[0-9]+$" GCFSEG_ABI_VERSION "${_gcfseg_abi_line}")

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(GCFSEG_LIBRARY "" CACHE FILEPATH "A libgcfseg.so already built (empty: build it with cargo)")
set(GCFSEG_CARGO_TARGET_DIR "${CMAKE_CURRENT_SOURCE_DIR}/target" CACHE PATH
    "cargo's target directory")
option(GCFSEG_BUILD_TESTS "Build the C++ tests (tests/cpp)" OFF)

# -- the library ---------------------------------------------------------------------------------
if(GCFSEG_LIBRARY)
    set(_gcfseg_library "${GCFSEG_LIBRARY}")
else()
    find_program(GCFSEG_CARGO cargo HINTS "$ENV{HOME}/.cargo/bin" REQUIRED)
    set(_gcfseg_library "${GCFSEG_CARGO_TARGET_DIR}/release/libgcfseg.so")
    # Always run: cargo knows best whether the library is stale, and a no-op build takes
    # a fraction of a second.
    add_custom_target(gcfseg_cargo ALL
        COMMAND "${CMAKE_COMMAND}" -E env "CARGO_TARGET_DIR=${GCFSEG_CARGO_TARGET_DIR}"
                "${GCFSEG_CARGO}" build --release -p gcfseg-capi --lib
                --manifest-path "${CMAKE_CURRENT_SOURCE_DIR}/Cargo.toml"
        BYPRODUCTS "${_gcfseg_library}"
        WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}"
        COMMENT "cargo build --release -p gcfseg-capi --lib (libgcfseg.so)"
        USES_TERMINAL VERBATIM)
endif()

# An imported target: the library is built by cargo, not by CMake.
add_library(gcfseg SHARED IMPORTED GLOBAL)
set_target_properties(gcfseg PROPERTIES
    IMPORTED_LOCATION "${_gcfseg_library}"
    IMPORTED_NO_SONAME TRUE # see cmake/gcfsegConfig.cmake.in
    INTERFACE_INCLUDE_DIRECTORIES "${CMAKE_CURRENT_SOURCE_DIR}/include")
if(TARGET gcfseg_cargo)
    add_dependencies(gcfseg gcfseg_cargo)
endif()
add_library(gcfseg::gcfseg ALIAS gcfseg)

find_package(OpenMesh CONFIG QUIET)
if(OpenMesh_FOUND AND TARGET OpenMeshCore)
    add_library(gcfseg_openmesh INTERFACE)
    target_link_libraries(gcfseg_openmesh INTERFACE gcfseg OpenMeshCore)
    target_compile_features(gcfseg_openmesh INTERFACE cxx_std_17)
    add_library(gcfseg::openmesh ALIAS gcfseg_openmesh)
endif()

# -- install -------------------------------------------------------------------------------------
install(PROGRAMS "${_gcfseg_library}" DESTINATION "${CMAKE_INSTALL_LIBDIR}")
install(FILES include/gcfseg.h include/gcfseg.hpp include/gcfseg_openmesh.hpp
        DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")

set(_gcfseg_cmake_dir "${CMAKE_INSTALL_LIBDIR}/cmake/gcfseg")
configure_package_config_file(cmake/gcfsegConfig.cmake.in
    "${CMAKE_CURRENT_BINARY_DIR}/gcfsegConfig.cmake"
    INSTALL_DESTINATION "${_gcfseg_cmake_dir}"
    PATH_VARS CMAKE_INSTALL_LIBDIR CMAKE_INSTALL_INCLUDEDIR)
# 0.x: a minor version may break the API, so only the same minor version is compatible.
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/gcfsegConfigVersion.cmake"
    VERSION "${PROJECT_VERSION}" COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/gcfsegConfig.cmake"
              "${CMAKE_CURRENT_BINARY_DIR}/gcfsegConfigVersion.cmake"
        DESTINATION "${_gcfseg_cmake_dir}")

# The .pc files find the prefix relative to themselves (${pcfiledir}).
file(RELATIVE_PATH GCFSEG_PC_TO_PREFIX "/prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/prefix")
configure_file(cmake/gcfseg.pc.in "${CMAKE_CURRENT_BINARY_DIR}/gcfseg.pc" @ONLY)
configure_file(cmake/gcfseg-openmesh.pc.in "${CMAKE_CURRENT_BINARY_DIR}/gcfseg-openmesh.pc" @ONLY)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/gcfseg.pc" "${CMAKE_CURRENT_BINARY_DIR}/gcfseg-openmesh.pc"
        DESTINATION "${CMAKE_INSTALL_LIBDIR}/pkgconfig")

# -- tests ---------------------------------------------------------------------------------------
if(GCFSEG_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests/cpp)
endif()
