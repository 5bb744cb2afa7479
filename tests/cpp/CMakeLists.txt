# The C++ tests (CTest), built from the top-level CMakeLists.txt with -DGCFSEG_BUILD_TESTS=ON;
# tests/run_cpp_tests.sh configures, builds and runs them.
#
#   GCFSEG_TEST_PYTHON  a python with pymeshlab and the gcfseg binding (the project's .venv):
#                       the OpenMesh cross-checks against pymeshlab need it (skipped without)
#   GCFSEG_TEST_VALGRIND ON: also run the wrapper and adapter tests under valgrind
set(GCFSEG_TEST_PYTHON "" CACHE FILEPATH "python with pymeshlab and the gcfseg binding")
option(GCFSEG_TEST_VALGRIND "Run the wrapper and adapter tests under valgrind too" ON)

set(_warnings -Wall -Wextra -Wpedantic -Werror)
set(_data "${PROJECT_SOURCE_DIR}/tests/data")

function(gcfseg_cpp_test name source)
    add_executable(${name} ${source})
    target_link_libraries(${name} PRIVATE gcfseg::gcfseg ${ARGN})
    target_compile_features(${name} PRIVATE cxx_std_17)
    set_target_properties(${name} PROPERTIES CXX_EXTENSIONS OFF)
    target_compile_options(${name} PRIVATE ${_warnings})
    target_include_directories(${name} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
    target_compile_definitions(${name} PRIVATE GCFSEG_TEST_DATA="${_data}")
    if("${ARGN}" MATCHES "openmesh")
        # GCC 12 at -O2 warns inside OpenMesh's PropertyT<VectorT>::push_back (its VectorT
        # default constructor leaves the values uninitialised on purpose): not our code.
        target_compile_options(${name} PRIVATE -Wno-maybe-uninitialized)
    endif()
endfunction()

find_package(Threads REQUIRED)

# The wrapper against direct C calls (exceptions, Results, progress, moves, threads).
gcfseg_cpp_test(test_wrapper test_wrapper.cpp Threads::Threads)
add_test(NAME wrapper COMMAND test_wrapper)

# The same under AddressSanitizer and UBSan (the C++ side instrumented; LeakSanitizer also
# sees what libgcfseg allocates through malloc).
include(CheckCXXSourceCompiles)
set(CMAKE_REQUIRED_FLAGS "-fsanitize=address,undefined")
set(CMAKE_REQUIRED_LINK_OPTIONS "-fsanitize=address,undefined")
check_cxx_source_compiles("int main() { return 0; }" GCFSEG_HAVE_ASAN)
unset(CMAKE_REQUIRED_FLAGS)
unset(CMAKE_REQUIRED_LINK_OPTIONS)
function(gcfseg_asan_test name source)
    if(GCFSEG_HAVE_ASAN)
        gcfseg_cpp_test(${name}_asan ${source} ${ARGN})
        target_compile_options(${name}_asan PRIVATE -fsanitize=address,undefined
                               -fno-omit-frame-pointer -fno-sanitize-recover=all)
        target_link_options(${name}_asan PRIVATE -fsanitize=address,undefined)
        add_test(NAME asan_${name} COMMAND ${name}_asan)
        set_tests_properties(asan_${name} PROPERTIES ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1")
    endif()
endfunction()
gcfseg_asan_test(wrapper test_wrapper.cpp Threads::Threads)

# The GCF wrappers against direct C calls on the knight (few flow steps: seconds).
gcfseg_cpp_test(test_gcf test_gcf.cpp)
add_test(NAME gcf_wrapper COMMAND test_gcf)
gcfseg_asan_test(gcf_wrapper test_gcf.cpp)

# The same header under -fno-exceptions: only the Result forms.
gcfseg_cpp_test(test_no_exceptions test_no_exceptions.cpp)
target_compile_options(test_no_exceptions PRIVATE -fno-exceptions)
add_test(NAME no_exceptions COMMAND test_no_exceptions)

# A library of another ABI version is refused.
gcfseg_cpp_test(test_abi_mismatch test_abi_mismatch.cpp)
add_test(NAME abi_mismatch COMMAND test_abi_mismatch)

set(_valgrind_tests wrapper test_wrapper gcf_wrapper test_gcf)

if(TARGET gcfseg_openmesh)
    # The adapter on meshes built in memory: arrays, triangulation, properties, colours.
    gcfseg_cpp_test(test_openmesh test_openmesh.cpp gcfseg::openmesh)
    add_test(NAME openmesh_adapter COMMAND test_openmesh)
    gcfseg_asan_test(openmesh_adapter test_openmesh.cpp gcfseg::openmesh)
    list(APPEND _valgrind_tests openmesh_adapter test_openmesh)

    gcfseg_cpp_test(openmesh_crosscheck openmesh_crosscheck.cpp gcfseg::openmesh)
    if(GCFSEG_TEST_PYTHON)
        set(_ref "${CMAKE_CURRENT_SOURCE_DIR}/reference_labels.py")
        set(_work "${CMAKE_CURRENT_BINARY_DIR}/crosscheck")
        # Each cross-check: NAME FILE [options and keys...] (see openmesh_crosscheck.cpp).
        function(gcfseg_crosscheck name file)
            file(MAKE_DIRECTORY "${_work}/${name}")
            add_test(NAME crosscheck_${name}
                     COMMAND openmesh_crosscheck "${GCFSEG_TEST_PYTHON}" "${_ref}" "${file}"
                             "${_work}/${name}" ${ARGN})
            # The binding loads the library under test, not a copy bundled earlier.
            set_tests_properties(crosscheck_${name} PROPERTIES
                ENVIRONMENT "GCFSEG_LIBRARY=$<TARGET_FILE:gcfseg>"
                FIXTURES_REQUIRED crosscheck_files)
        endfunction()

        # The real meshes as OFF (what tests/data holds), and rewritten by pymeshlab as binary
        # PLY, binary STL and OBJ, so that OpenMesh's four readers are exercised.
        set(_pairs)
        foreach(mesh bunny camelhead decimated-knight)
            foreach(ext ply stl obj)
                list(APPEND _pairs "${_data}/${mesh}.off" "${_work}/files/${mesh}.${ext}")
            endforeach()
        endforeach()
        file(MAKE_DIRECTORY "${_work}/files")
        add_test(NAME crosscheck_convert_files
                 COMMAND "${GCFSEG_TEST_PYTHON}" "${_ref}" convert ${_pairs})
        set_tests_properties(crosscheck_convert_files PROPERTIES FIXTURES_SETUP crosscheck_files)

        foreach(mesh bunny camelhead decimated-knight)
            gcfseg_crosscheck(${mesh}_off "${_data}/${mesh}.off" k=4)
            gcfseg_crosscheck(${mesh}_ply "${_work}/files/${mesh}.ply" k=4)
            gcfseg_crosscheck(${mesh}_stl "${_work}/files/${mesh}.stl" k=4)
            gcfseg_crosscheck(${mesh}_obj "${_work}/files/${mesh}.obj" k=4)
        endforeach()
        # Other kernels and parameters: a PolyMesh with double points, cotangent weights,
        # connected pieces.
        gcfseg_crosscheck(bunny_poly_double "${_data}/bunny.off" --kernel=poly --point=double
                          k=5 weights=cotangent split=1)
        gcfseg_crosscheck(knight_tri_double "${_data}/decimated-knight.off" --point=double
                          k=3 filter=average_then_absolute window=0.08)
        # More real meshes where available: pymeshlab's own samples (in its wheel: OBJ with
        # texture coordinates, PLY and OBJ with unreferenced vertices) and the shared collection
        # beside the repository (a CAD part, OBJ).
        execute_process(COMMAND "${GCFSEG_TEST_PYTHON}" -c
            "import os, pymeshlab; print(os.path.join(os.path.dirname(pymeshlab.__file__), 'tests', 'sample_meshes'))"
            OUTPUT_VARIABLE _samples OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
        foreach(sample cow.obj bone.ply airplane.obj)
            if(_samples AND EXISTS "${_samples}/${sample}")
                string(REPLACE "." "_" _name "pymeshlab_${sample}")
                gcfseg_crosscheck(${_name} "${_samples}/${sample}" k=4)
            endif()
        endforeach()
        set(_shared "${PROJECT_SOURCE_DIR}/../shared/meshes")
        foreach(shared fandisk.off spot.obj)
            if(EXISTS "${_shared}/${shared}")
                string(REPLACE "." "_" _name "shared_${shared}")
                gcfseg_crosscheck(${_name} "${_shared}/${shared}" k=4)
            endif()
        endforeach()

        # Odd meshes: OpenMesh detaches non-manifold spots onto copies of their vertices
        # (several components, boundaries, unreferenced vertices; a non-orientable strip of
        # quads), and merges STL corners.
        gcfseg_crosscheck(hourglass_ico "${_data}/hourglass_ico.obj" --expect=split k=2)
        gcfseg_crosscheck(fan3 "${_data}/fan3.obj" --expect=split k=1)
        gcfseg_crosscheck(moebius_poly "${_data}/moebius.obj" --kernel=poly --expect=split k=3
                          weights=cotangent)
        gcfseg_crosscheck(stl_box_ascii "${_data}/stl_box_ascii.stl" --expect=same k=2)
        gcfseg_crosscheck(stl_box_binary "${_data}/stl_box_binary.stl" --expect=same k=2)
    endif()
endif()

if(GCFSEG_TEST_VALGRIND)
    find_program(VALGRIND valgrind)
    if(VALGRIND)
        while(_valgrind_tests)
            list(POP_FRONT _valgrind_tests _name _exe)
            add_test(NAME valgrind_${_name}
                     COMMAND "${VALGRIND}" --leak-check=full
                             --errors-for-leak-kinds=definite,indirect
                             --show-leak-kinds=definite,indirect --error-exitcode=1 --quiet
                             $<TARGET_FILE:${_exe}>)
        endwhile()
    endif()
endif()
