# Benchmarks: a separate target, never part of `make test` (run with `make bench`).
add_executable(quadcrust_bench EXCLUDE_FROM_ALL read_bench.cpp)
target_link_libraries(quadcrust_bench PRIVATE quadcrust::io TBB::tbb quadcrust_warnings)
set_target_properties(quadcrust_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# The anisotropic geodesics study of issue [A]: error vs runtime table + PNG, refinement table.
add_executable(quadcrust_geodesy_bench EXCLUDE_FROM_ALL geodesy_bench.cpp)
target_compile_definitions(quadcrust_geodesy_bench PRIVATE QUADCRUST_SHARED_DATA="${QUADCRUST_SHARED_DATA}")
target_link_libraries(quadcrust_geodesy_bench PRIVATE quadcrust::geodesy quadcrust::io quadcrust_warnings)
set_target_properties(quadcrust_geodesy_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# Crust rasterise / dilate / erode rates at 256³–1024³, 1 and 2 threads, with peak memory.
add_executable(quadcrust_voxel_bench EXCLUDE_FROM_ALL voxel_bench.cpp)
target_compile_definitions(quadcrust_voxel_bench PRIVATE QUADCRUST_SHARED_DATA="${QUADCRUST_SHARED_DATA}")
target_link_libraries(quadcrust_voxel_bench PRIVATE quadcrust::voxel quadcrust::io TBB::tbb quadcrust_warnings)
set_target_properties(quadcrust_voxel_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# Crust geodesics (issue [G]), with OpenVDB's fast sweeping as the outside baseline.
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(OpenVDB REQUIRED)
# Error vs exact polyhedral distances, node updates per second.
add_executable(quadcrust_crust_distance_bench EXCLUDE_FROM_ALL crust_distance_bench.cpp)
target_compile_definitions(quadcrust_crust_distance_bench PRIVATE QUADCRUST_SHARED_DATA="${QUADCRUST_SHARED_DATA}")
target_link_libraries(quadcrust_crust_distance_bench PRIVATE quadcrust::geodesy quadcrust::io TBB::tbb OpenVDB::openvdb quadcrust_warnings)
set_target_properties(quadcrust_crust_distance_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# The layout pipeline on shared clean models and on broken variants it writes itself (issue
# [P]): the `quadcrust` binary per run as a child process, time and peak RSS against the clean
# mesh's run. Takes many minutes: `make bench-layout`.
add_executable(quadcrust_layout_bench EXCLUDE_FROM_ALL layout_bench.cpp)
target_compile_definitions(quadcrust_layout_bench PRIVATE QUADCRUST_SHARED_DATA="${QUADCRUST_SHARED_DATA}"
  QUADCRUST_CLI="$<TARGET_FILE:quadcrust>")
target_link_libraries(quadcrust_layout_bench PRIVATE quadcrust::io nlohmann_json::nlohmann_json quadcrust_warnings)
add_dependencies(quadcrust_layout_bench quadcrust)
set_target_properties(quadcrust_layout_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
