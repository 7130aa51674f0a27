cmake_minimum_required(VERSION 3.25)
project(mercator VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(MERCATOR_SANITIZE "Build with AddressSanitizer + UBSan" OFF)
option(MERCATOR_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(MERCATOR_BENCH "Build the benchmarks in bench/" OFF)
option(MERCATOR_TESTS "Build the tests" ON)

find_program(CCACHE_PROGRAM ccache)
# ccache: pch_defines,time_macros let it cache the precompiled-header compiles too; paths relative
# to the source folder (and no working-directory hash) let every build folder and every fresh CI
# clone share one cache.
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER
      ${CMAKE_COMMAND} -E env CCACHE_SLOPPINESS=pch_defines,time_macros
      CCACHE_BASEDIR=${CMAKE_CURRENT_SOURCE_DIR} CCACHE_NOHASHDIR=true ${CCACHE_PROGRAM})
endif()

set(CGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE TRUE)
find_package(CGAL REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SuiteSparse REQUIRED)  # cmake/FindSuiteSparse.cmake: CHOLMOD, UMFPACK
find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
find_package(ZLIB REQUIRED)  # the checker texture's PNG (render/png_writer.cpp)
find_package(Threads REQUIRED)
pkg_check_modules(CLP REQUIRED IMPORTED_TARGET clp)  # Chebyshev fits as LPs (thesis 4.3.5)
find_package(OpenCASCADE REQUIRED)                   # STEP / IGES export of B-spline surfaces

include(GNUInstallDirs)

set(MERCATOR_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wno-unused-parameter)
if(MERCATOR_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(MERCATOR_FUZZ)  # coverage feedback + sanitizers in the library code the fuzz targets reach
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# ---------------------------------------------------------------- library
# One static library per module (src/<module>), linked in the one direction DESIGN.md allows;
# `mercator` links them all. Every module reuses one precompiled header of CGAL + Eigen.
add_library(mercator_pch STATIC cmake/pch.cpp)
target_include_directories(mercator_pch PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_options(mercator_pch PUBLIC $<BUILD_INTERFACE:${MERCATOR_WARNINGS}>)
target_compile_definitions(mercator_pch PUBLIC MERCATOR_VERSION="${PROJECT_VERSION}"
                                               CGAL_DISABLE_ROUNDING_MATH_CHECK)
target_link_libraries(mercator_pch PUBLIC CGAL::CGAL Eigen3::Eigen)
target_precompile_headers(mercator_pch PRIVATE src/pch.hpp)

if(MERCATOR_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

set(MERCATOR_MODULES)
# mercator_module(NAME [DEPS module...] [LIBS target...] [EXCLUDE regex])
function(mercator_module name)
  cmake_parse_arguments(ARG "" "EXCLUDE" "DEPS;LIBS" ${ARGN})
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS src/${name}/*.cpp)
  if(ARG_EXCLUDE)
    list(FILTER sources EXCLUDE REGEX "${ARG_EXCLUDE}")
  endif()
  if(NOT sources)
    return()
  endif()
  add_library(mercator_${name} STATIC ${sources})
  target_include_directories(mercator_${name} PRIVATE src)
  set(deps)
  foreach(d IN LISTS ARG_DEPS)
    if(TARGET mercator_${d})
      list(APPEND deps mercator_${d})
    endif()
  endforeach()
  target_link_libraries(mercator_${name} PUBLIC mercator_pch ${deps} PRIVATE ${ARG_LIBS})
  target_precompile_headers(mercator_${name} REUSE_FROM mercator_pch)
  set(MERCATOR_MODULES ${MERCATOR_MODULES} mercator_${name} PARENT_SCOPE)
  if(MERCATOR_TESTS)
    file(GLOB_RECURSE tests CONFIGURE_DEPENDS tests/${name}/*.cpp)
    if(tests)
      add_executable(test_${name} ${tests})
      target_include_directories(test_${name} PRIVATE tests src ${CMAKE_BINARY_DIR}/generated)
      target_link_libraries(test_${name} PRIVATE mercator_${name} mercator_program GTest::gtest
                                                 GTest::gtest_main)
      target_precompile_headers(test_${name} REUSE_FROM mercator_pch)
      gtest_discover_tests(test_${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900
                           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
    endif()
  endif()
endfunction()

# What mercator's own programs (CLI, tests, benchmarks) set for their process; never the library's.
add_library(mercator_program OBJECT apps/program/single_threaded_blas.cpp)
target_link_libraries(mercator_program PRIVATE ${CMAKE_DL_LIBS})

mercator_module(core LIBS TBB::tbb)
mercator_module(io DEPS core)
mercator_module(numerics DEPS core LIBS SuiteSparse::SuiteSparse TBB::tbb)
include(SerialCholmod)  # CHOLMOD's factorization without OpenMP, for our calls only
mercator_serial_cholmod(mercator_numerics)
mercator_module(metrics DEPS core numerics LIBS TBB::tbb)
mercator_module(param DEPS core numerics metrics LIBS SuiteSparse::SuiteSparse TBB::tbb)
mercator_module(render DEPS core metrics LIBS PkgConfig::CAIRO ZLIB::ZLIB)
if(TARGET test_render)  # the render tests decode PNGs with cairo
  target_link_libraries(test_render PRIVATE PkgConfig::CAIRO)
endif()
mercator_module(optimize DEPS core numerics metrics LIBS TBB::tbb)
mercator_module(points DEPS core numerics metrics param optimize LIBS TBB::tbb)
mercator_module(atlas DEPS core numerics metrics param LIBS TBB::tbb)    # thesis 1.4
mercator_module(remesh DEPS core numerics metrics param atlas LIBS TBB::tbb)
mercator_module(unwrap DEPS core numerics metrics param atlas render LIBS TBB::tbb)
mercator_module(spline DEPS core numerics metrics param remesh render LIBS TBB::tbb PkgConfig::CLP
                EXCLUDE "/cad_export[^/]*\\.cpp$")

# STEP / IGES export (src/spline/cad_export*.cpp), the only code that uses OpenCASCADE, whose 18
# shared libraries cost ~50 ms of loading and static constructors in every process that maps them.
# Compiled once (position-independent) into two targets:
#  - mercator_cad: a static module library like the others, in mercator::mercator, so a program
#    that links the library calls write_step / write_iges as before (and, linked with --as-needed,
#    maps OpenCASCADE only if it calls them: the linker takes cad_export.o only then);
#  - mercator_cad_module: libmercator_cad.so in <libdir>/mercator, which the CLI dlopens
#    (RTLD_LOCAL) on its first STEP / IGES output, found relative to the binary in the build tree
#    and in the install tree alike; it exports one C entry point (src/spline/cad_export_module.cpp).
set(MERCATOR_OCCT_LIBS TKernel TKMath TKG3d TKG2d TKGeomBase TKBRep TKTopAlgo TKShHealing TKXSBase
                       TKSTEP TKIGES)
if(IS_ABSOLUTE "${CMAKE_INSTALL_BINDIR}" OR IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}")
  message(FATAL_ERROR "CMAKE_INSTALL_BINDIR and CMAKE_INSTALL_LIBDIR must be relative to the prefix "
                      "(the CLI finds its CAD module from bin/ through the relative path between them)")
endif()
file(RELATIVE_PATH MERCATOR_CAD_MODULE_FROM_BIN ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_FULL_LIBDIR}/mercator)
cmake_path(SET MERCATOR_CAD_MODULE_BUILD_DIR NORMALIZE
           "${CMAKE_BINARY_DIR}/bin/${MERCATOR_CAD_MODULE_FROM_BIN}")  # the CLI is in bin/
function(mercator_cad_settings target)
  target_include_directories(${target} PRIVATE src include)
  target_include_directories(${target} SYSTEM PRIVATE ${OpenCASCADE_INCLUDE_DIR})
  target_compile_options(${target} PRIVATE ${MERCATOR_WARNINGS})
  target_compile_definitions(${target} PRIVATE MERCATOR_VERSION="${PROJECT_VERSION}"
                                               CGAL_DISABLE_ROUNDING_MATH_CHECK)
  target_link_libraries(${target} PRIVATE CGAL::CGAL Eigen3::Eigen ${MERCATOR_OCCT_LIBS})
endfunction()
add_library(mercator_cad_objects OBJECT src/spline/cad_export.cpp)
set_target_properties(mercator_cad_objects PROPERTIES POSITION_INDEPENDENT_CODE ON)
mercator_cad_settings(mercator_cad_objects)

add_library(mercator_cad STATIC $<TARGET_OBJECTS:mercator_cad_objects>
                                src/spline/cad_export_readback.cpp)  # + the tests' read-back
mercator_cad_settings(mercator_cad)
target_link_libraries(mercator_cad PUBLIC mercator_pch)

add_library(mercator_cad_module MODULE $<TARGET_OBJECTS:mercator_cad_objects>
                                       src/spline/cad_export_module.cpp)
mercator_cad_settings(mercator_cad_module)
set_target_properties(mercator_cad_module PROPERTIES
  OUTPUT_NAME mercator_cad
  LIBRARY_OUTPUT_DIRECTORY ${MERCATOR_CAD_MODULE_BUILD_DIR})
# the entry point only; everything else binds inside the module (nothing leaks into the host)
target_link_options(mercator_cad_module PRIVATE
  -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/src/spline/cad_export_module.map)
if(NOT MERCATOR_SANITIZE AND NOT MERCATOR_FUZZ)
  target_link_options(mercator_cad_module PRIVATE -Wl,--no-undefined)
endif()
set_property(TARGET mercator_cad_module APPEND PROPERTY LINK_DEPENDS
             ${CMAKE_CURRENT_SOURCE_DIR}/src/spline/cad_export_module.map)
if(TARGET test_spline)
  target_link_libraries(test_spline PRIVATE mercator_cad)
endif()
foreach(m IN ITEMS param atlas optimize points remesh spline unwrap)  # these tests read the shared meshes
  if(TARGET test_${m})
    target_link_libraries(test_${m} PRIVATE mercator_io)
  endif()
endforeach()

add_library(mercator INTERFACE)
target_link_libraries(mercator INTERFACE ${MERCATOR_MODULES} mercator_cad)

# Paths for the tests go through a generated header, not -D flags, so tests can reuse the PCH.
file(GENERATE OUTPUT ${CMAKE_BINARY_DIR}/generated/test_paths.hpp CONTENT
     "#pragma once\n#define MERCATOR_SOURCE_DIR \"${CMAKE_CURRENT_SOURCE_DIR}\"\n#define MERCATOR_CLI_PATH \"$<TARGET_FILE:mercator_cli>\"\n")

# ---------------------------------------------------------------- CLI
file(GLOB MERCATOR_APP_SOURCES CONFIGURE_DEPENDS apps/mercator/*.cpp)
add_executable(mercator_cli ${MERCATOR_APP_SOURCES})
set_target_properties(mercator_cli PROPERTIES OUTPUT_NAME mercator
                                              RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# every module but mercator_cad: STEP / IGES go through the module, loaded when written
target_link_libraries(mercator_cli PRIVATE ${MERCATOR_MODULES} mercator_program CLI11::CLI11
                                           nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
target_include_directories(mercator_cli PRIVATE src)  # spline/detail/cad_module_abi.hpp
target_compile_definitions(mercator_cli PRIVATE
                           MERCATOR_CAD_MODULE="${MERCATOR_CAD_MODULE_FROM_BIN}/libmercator_cad.so")
target_precompile_headers(mercator_cli REUSE_FROM mercator_pch)
add_dependencies(mercator_cli mercator_cad_module)

if(MERCATOR_TESTS)
  # tests/cli runs the real binary (and links the library only for helpers).
  file(GLOB MERCATOR_CLI_TESTS CONFIGURE_DEPENDS tests/cli/*.cpp)
  if(MERCATOR_CLI_TESTS)
    add_executable(test_cli ${MERCATOR_CLI_TESTS})
    target_include_directories(test_cli PRIVATE tests src ${CMAKE_BINARY_DIR}/generated)  # src: CAD read-back
    target_link_libraries(test_cli PRIVATE mercator mercator_program GTest::gtest GTest::gtest_main
                                           nlohmann_json::nlohmann_json)
    target_precompile_headers(test_cli REUSE_FROM mercator_pch)
    add_dependencies(test_cli mercator_cli)
    gtest_discover_tests(test_cli DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900
                         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  endif()
endif()

# ---------------------------------------------------------------- install
# `cmake --install BUILD --prefix P` (or `make install PREFIX=P`): the CLI, the public headers,
# the module libraries (static: no -fPIC cost on the default build, one link of the consumer,
# no ABI promise yet), the CMake package (mercator::mercator) and a pkg-config file.
install(TARGETS mercator_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS mercator_cad_module LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/mercator)
install(DIRECTORY include/mercator DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS mercator mercator_pch ${MERCATOR_MODULES} mercator_cad EXPORT mercatorTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
set(MERCATOR_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/mercator)
install(EXPORT mercatorTargets NAMESPACE mercator:: DESTINATION ${MERCATOR_CMAKE_DIR})
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/mercatorConfig.cmake.in
                              ${CMAKE_BINARY_DIR}/mercatorConfig.cmake
                              INSTALL_DESTINATION ${MERCATOR_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/mercatorConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)  # 0.x: no ABI promise
install(FILES ${CMAKE_BINARY_DIR}/mercatorConfig.cmake ${CMAKE_BINARY_DIR}/mercatorConfigVersion.cmake
              cmake/FindSuiteSparse.cmake DESTINATION ${MERCATOR_CMAKE_DIR})
# pkg-config: the modules in link order (each after those that use it), then what they need.
set(MERCATOR_PC_MODULES mercator_pch ${MERCATOR_MODULES} mercator_cad)
list(REVERSE MERCATOR_PC_MODULES)
list(TRANSFORM MERCATOR_PC_MODULES PREPEND -l)
list(JOIN MERCATOR_PC_MODULES " " MERCATOR_PC_MODULES)
set(MERCATOR_PC_DEPENDENCIES -L${OpenCASCADE_LIBRARY_DIR})
foreach(tk IN ITEMS TKSTEP TKIGES TKXSBase TKShHealing TKTopAlgo TKBRep TKGeomBase TKG2d TKG3d TKMath
                    TKernel)
  list(APPEND MERCATOR_PC_DEPENDENCIES -l${tk})
endforeach()
list(APPEND MERCATOR_PC_DEPENDENCIES ${SuiteSparse_LIBRARIES} ${LAPACK_LIBRARIES} ${BLAS_LIBRARIES}
            -lgmpxx -lmpfr -lgmp -lpthread)
list(REMOVE_DUPLICATES MERCATOR_PC_DEPENDENCIES)
list(JOIN MERCATOR_PC_DEPENDENCIES " " MERCATOR_PC_DEPENDENCIES)
file(RELATIVE_PATH MERCATOR_PC_TO_PREFIX /${CMAKE_INSTALL_LIBDIR}/pkgconfig /)  # relocatable
string(REGEX REPLACE "/$" "" MERCATOR_PC_TO_PREFIX "${MERCATOR_PC_TO_PREFIX}")
configure_file(cmake/mercator.pc.in ${CMAKE_BINARY_DIR}/mercator.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/mercator.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

if(MERCATOR_TESTS)
  # tests/install: the library as a consumer sees it.
  # Every public header compiles alone (twice: include guards), without the precompiled header.
  file(GLOB_RECURSE MERCATOR_PUBLIC_HEADERS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/include
       CONFIGURE_DEPENDS include/mercator/*.hpp)
  set(header_tus)
  foreach(h IN LISTS MERCATOR_PUBLIC_HEADERS)
    string(MAKE_C_IDENTIFIER ${h} tu)
    set(tu ${CMAKE_BINARY_DIR}/header_check/${tu}.cpp)
    file(CONFIGURE OUTPUT ${tu} CONTENT "#include <${h}>\n#include <${h}>\n")
    list(APPEND header_tus ${tu})
  endforeach()
  # ... and all of them in one translation unit: no two modules declare the same name.
  list(TRANSFORM MERCATOR_PUBLIC_HEADERS REPLACE "(.+)" "#include <\\1>\n" OUTPUT_VARIABLE all_includes)
  string(JOIN "" all_includes ${all_includes})
  file(CONFIGURE OUTPUT ${CMAKE_BINARY_DIR}/header_check/all_headers.cpp CONTENT "${all_includes}")
  list(APPEND header_tus ${CMAKE_BINARY_DIR}/header_check/all_headers.cpp)
  add_library(mercator_header_check OBJECT ${header_tus})
  target_link_libraries(mercator_header_check PRIVATE mercator_pch)
  if(MERCATOR_SANITIZE OR MERCATOR_FUZZ)  # the release build checks them
    set_target_properties(mercator_header_check PROPERTIES EXCLUDE_FROM_ALL TRUE)
  endif()
  add_test(NAME public_headers COMMAND ${CMAKE_COMMAND} -DINCLUDE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/include
                                       -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/install/check_public_headers.cmake)
  # A host with OpenMP and SuiteSparse hooks of its own: mercator changes nothing of its process.
  find_package(OpenMP REQUIRED COMPONENTS CXX)
  add_executable(test_openmp_host tests/install/openmp_host.cpp)
  target_link_libraries(test_openmp_host PRIVATE mercator_numerics SuiteSparse::SuiteSparse
                                                 OpenMP::OpenMP_CXX)
  add_test(NAME openmp_host COMMAND test_openmp_host)
  # Install into a temporary prefix, build examples/consumer against it (CMake and pkg-config).
  if(NOT MERCATOR_SANITIZE AND NOT MERCATOR_FUZZ)  # the consumer is an ordinary build
    add_test(NAME install_consumer
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/install/install_test.sh ${CMAKE_BINARY_DIR}
                     ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/../shared/data/meshes/nefertiti.off
                     ${CMAKE_GENERATOR})
    set_tests_properties(install_consumer PROPERTIES TIMEOUT 600)
  endif()
endif()

# ---------------------------------------------------------------- fuzzing
if(MERCATOR_FUZZ)
  add_executable(fuzz_readers fuzz/fuzz_readers.cpp)
  target_compile_options(fuzz_readers PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_readers PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_readers PRIVATE mercator_io)  # the readers only
endif()

# ---------------------------------------------------------------- benchmarks
if(MERCATOR_BENCH)
  add_subdirectory(bench)
endif()
