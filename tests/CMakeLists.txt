# Test suite: one GoogleTest file per algorithm, mirroring the source tree.
find_package(GTest REQUIRED)
find_package(nlohmann_json REQUIRED)
include(GoogleTest)

add_library(quadcrust_test_support STATIC support/test_data.cpp)
target_include_directories(quadcrust_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(quadcrust_test_support PRIVATE
  QUADCRUST_SHARED_DATA="${QUADCRUST_SHARED_DATA}"
  QUADCRUST_CLI="$<TARGET_FILE:quadcrust>")
target_link_libraries(quadcrust_test_support PUBLIC GTest::gtest quadcrust::io PRIVATE quadcrust_warnings)
add_dependencies(quadcrust_test_support quadcrust)

# quadcrust_add_test(NAME SOURCES... LIBS ...)
function(quadcrust_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE quadcrust_test_support GTest::gtest_main ${T_LIBS} quadcrust_warnings)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  gtest_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_BINARY_DIR} DISCOVERY_TIMEOUT 60)
endfunction()

quadcrust_add_test(io_read_obj_test   SOURCES io/read_obj_test.cpp   LIBS quadcrust::io)
quadcrust_add_test(io_read_off_test   SOURCES io/read_off_test.cpp   LIBS quadcrust::io)
quadcrust_add_test(io_read_ply_test   SOURCES io/read_ply_test.cpp   LIBS quadcrust::io)
quadcrust_add_test(io_read_stl_test   SOURCES io/read_stl_test.cpp   LIBS quadcrust::io)
quadcrust_add_test(io_read_pcd_test   SOURCES io/read_pcd_test.cpp   LIBS quadcrust::io)
quadcrust_add_test(io_read_xyz_test   SOURCES io/read_xyz_test.cpp   LIBS quadcrust::io)
quadcrust_add_test(io_read_test       SOURCES io/read_test.cpp       LIBS quadcrust::io)
quadcrust_add_test(io_write_ply_test  SOURCES io/write_ply_test.cpp  LIBS quadcrust::io)
quadcrust_add_test(io_write_obj_test  SOURCES io/write_obj_test.cpp  LIBS quadcrust::io)
quadcrust_add_test(io_write_table_test SOURCES io/write_table_test.cpp LIBS quadcrust::io)
quadcrust_add_test(io_mesh_stats_test SOURCES io/mesh_stats_test.cpp LIBS quadcrust::io nlohmann_json::nlohmann_json)
quadcrust_add_test(io_fuzz_regressions_test SOURCES io/fuzz_regressions_test.cpp LIBS quadcrust::io)
target_compile_definitions(io_fuzz_regressions_test PRIVATE QUADCRUST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# --- voxel
quadcrust_add_test(voxel_grid_spec_test SOURCES voxel/grid_spec_test.cpp LIBS quadcrust::voxel)
# --- layout
quadcrust_add_test(layout_triangle_mesh_domain_test SOURCES layout/triangle_mesh_domain_test.cpp LIBS quadcrust::layout)
quadcrust_add_test(layout_curvature_test     SOURCES layout/curvature_test.cpp     LIBS quadcrust::layout TBB::tbb)
quadcrust_add_test(layout_cross_field_test   SOURCES layout/cross_field_test.cpp   LIBS quadcrust::layout TBB::tbb)
quadcrust_add_test(layout_singularities_test SOURCES layout/singularities_test.cpp LIBS quadcrust::layout TBB::tbb nlohmann_json::nlohmann_json)
quadcrust_add_test(layout_field_cli_test    SOURCES layout/field_cli_test.cpp    LIBS quadcrust::io nlohmann_json::nlohmann_json)
# --- geodesy
quadcrust_add_test(geodesy_surface_mesh_test SOURCES geodesy/surface_mesh_test.cpp LIBS quadcrust::geodesy)
quadcrust_add_test(geodesy_surface_norm_test SOURCES geodesy/surface_norm_test.cpp LIBS quadcrust::geodesy)
quadcrust_add_test(geodesy_dijkstra_test SOURCES geodesy/dijkstra_test.cpp LIBS quadcrust::geodesy)
quadcrust_add_test(geodesy_stvd_test SOURCES geodesy/stvd_test.cpp LIBS quadcrust::geodesy)
quadcrust_add_test(geodesy_stvd_meta_graph_test SOURCES geodesy/stvd_meta_graph_test.cpp LIBS quadcrust::geodesy)
quadcrust_add_test(geodesy_lanthier_test SOURCES geodesy/lanthier_test.cpp LIBS quadcrust::geodesy)
quadcrust_add_test(geodesy_mesh_fast_marching_test SOURCES geodesy/mesh_fast_marching_test.cpp LIBS quadcrust::geodesy)
quadcrust_add_test(geodesy_distance_cli_test SOURCES geodesy/distance_cli_test.cpp LIBS quadcrust::io nlohmann_json::nlohmann_json)
# --- tools
quadcrust_add_test(tools_info_shared_data_test SOURCES tools/info_shared_data_test.cpp LIBS nlohmann_json::nlohmann_json)
quadcrust_add_test(tools_cli_test     SOURCES tools/cli_test.cpp LIBS nlohmann_json::nlohmann_json quadcrust::io)

if(QUADCRUST_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
