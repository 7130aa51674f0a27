# Benchmarks: side-by-side with peers in the same run (see docs/BENCHMARKS.md). `make bench`.
add_executable(bench_io io_bench.cpp)
target_link_libraries(bench_io PRIVATE mercator)
add_executable(bench_param param_bench.cpp)
target_link_libraries(bench_param PRIVATE mercator)
add_executable(bench_mips mips_bench.cpp)
target_link_libraries(bench_mips PRIVATE mercator)
add_executable(bench_atlas atlas_bench.cpp)
target_link_libraries(bench_atlas PRIVATE mercator)
add_executable(bench_optimize optimize_bench.cpp)
target_link_libraries(bench_optimize PRIVATE mercator)
add_executable(bench_fit fit_bench.cpp)  # reads the CAD files back through spline/detail
target_include_directories(bench_fit PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_include_directories(bench_fit SYSTEM PRIVATE ${OpenCASCADE_INCLUDE_DIR})
target_link_libraries(bench_fit PRIVATE mercator TKGeomAlgo TKG3d TKMath TKernel)
add_executable(bench_triangulate triangulate_bench.cpp)  # Open3D peer: bench/triangulate_peers.py
target_link_libraries(bench_triangulate PRIVATE mercator)
add_executable(bench_remesh remesh_bench.cpp)
target_link_libraries(bench_remesh PRIVATE mercator)
# bench/unwrap_bench.py (texture atlases next to xatlas and Blender) is a script that scripts/bench runs.
foreach(b IN ITEMS io param mips atlas optimize fit triangulate remesh)
  target_link_libraries(bench_${b} PRIVATE mercator_program)  # one BLAS thread (apps/program)
endforeach()
