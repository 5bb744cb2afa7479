# gcfseg's MeshLab filter plugin, built out of tree against MeshLab 2020.09 as Debian ships it
# (for MeshLab 2025.07 and pymeshlab, see build-2025.sh).
#
#   cmake -S plugin/meshlab -B build/meshlab-plugin \
#         -DMESHLAB_SOURCE_DIR=<the unpacked `apt-get source meshlab`> [-DGCFSEG_LIBRARY=...]
#   cmake --build build/meshlab-plugin
#   cmake --install build/meshlab-plugin --prefix <MeshLab prefix: /usr, or a user-owned copy>
#
# The plugin only needs MeshLab's headers (src/common, vcglib) from the source; it links to the
# installed libmeshlab-common.so, so it must be the same MeshLab version (2020.09) and scalar
# type (float) as the installed binaries.
cmake_minimum_required(VERSION 3.13)
project(filter_gcfseg LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 14)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS ON)   # gnu++14, as MeshLab itself is built
set(CMAKE_AUTOMOC ON)          # the plugin class is a Q_OBJECT
if(NOT CMAKE_BUILD_TYPE)
    set(CMAKE_BUILD_TYPE Release)
endif()

get_filename_component(GCFSEG_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
set(MESHLAB_SOURCE_DIR "" CACHE PATH "Unpacked MeshLab 2020.09 source (apt-get source meshlab)")
set(MESHLAB_LIB_DIR "/usr/lib/x86_64-linux-gnu/meshlab" CACHE PATH "Directory of the installed libmeshlab-common.so")
set(GCFSEG_LIBRARY "${GCFSEG_ROOT}/target/release/libgcfseg.so" CACHE FILEPATH "libgcfseg.so (cargo build --release)")
# Where MeshLab looks for libraries and plugins, relative to its prefix (see README).
set(MESHLAB_INSTALL_LIBDIR "lib/x86_64-linux-gnu/meshlab" CACHE STRING "MeshLab's library directory under the install prefix")

if(NOT EXISTS "${MESHLAB_SOURCE_DIR}/src/common/interfaces.h")
    message(FATAL_ERROR "MESHLAB_SOURCE_DIR must point to the MeshLab 2020.09 source (apt-get source meshlab); got '${MESHLAB_SOURCE_DIR}'")
endif()
if(NOT EXISTS "${GCFSEG_LIBRARY}")
    message(FATAL_ERROR "${GCFSEG_LIBRARY} not found: run `cargo build --release` at ${GCFSEG_ROOT}")
endif()
find_library(MESHLAB_COMMON meshlab-common PATHS "${MESHLAB_LIB_DIR}" NO_DEFAULT_PATH REQUIRED)

find_package(Qt5 REQUIRED COMPONENTS Core Gui Widgets OpenGL Xml)
find_package(OpenGL REQUIRED)
find_package(GLEW REQUIRED)
find_path(EIGEN3_INCLUDE_DIR Eigen/Core PATH_SUFFIXES eigen3 REQUIRED)

# The MeshLab 2020.09 plugin class (meshlab2020/) and the filters it shares with the MeshLab
# 2025.07 build (build-2025.sh).
add_library(filter_gcfseg MODULE
    meshlab2020/filter_gcfseg.cpp
    gcfseg_filters.cpp
    fiedler_filters.cpp
    gcf_filters.cpp
    gcfseg_handle.cpp
    mesh_arrays.cpp
    segment_output.cpp)

target_include_directories(filter_gcfseg PRIVATE
    "${CMAKE_CURRENT_SOURCE_DIR}"
    "${GCFSEG_ROOT}/include"
    "${MESHLAB_SOURCE_DIR}/src"
    "${MESHLAB_SOURCE_DIR}/vcglib"
    "${EIGEN3_INCLUDE_DIR}")
# Must match how the installed MeshLab was built, or CMeshO's layout differs.
target_compile_definitions(filter_gcfseg PRIVATE MESHLAB_SCALAR=float GCFSEG_MESHLAB_API=2020 QT_NO_DEBUG_OUTPUT)
target_compile_options(filter_gcfseg PRIVATE -Wall -Wno-deprecated-declarations -Wno-unknown-pragmas)
target_link_libraries(filter_gcfseg PRIVATE
    "${MESHLAB_COMMON}" "${GCFSEG_LIBRARY}"
    Qt5::Core Qt5::Gui Qt5::Widgets Qt5::OpenGL Qt5::Xml GLEW::GLEW OpenGL::GL)

# libgcfseg.so is found through RUNPATH: beside libmeshlab-common.so once installed ($ORIGIN/..,
# the plugins directory's parent, where MeshLab does not look for plugins), and in cargo's
# target directory when the plugin is used from the build tree.
get_filename_component(GCFSEG_LIBRARY_DIR "${GCFSEG_LIBRARY}" DIRECTORY)
set_target_properties(filter_gcfseg PROPERTIES
    PREFIX "lib"
    BUILD_RPATH "${GCFSEG_LIBRARY_DIR}"
    INSTALL_RPATH "\$ORIGIN/.."
    LINK_FLAGS "-Wl,--enable-new-dtags")

install(TARGETS filter_gcfseg LIBRARY DESTINATION "${MESHLAB_INSTALL_LIBDIR}/plugins")
install(FILES "${GCFSEG_LIBRARY}" DESTINATION "${MESHLAB_INSTALL_LIBDIR}")
