# quadcrust::voxel — the sparse crust (issue [V]). Depends on quadcrust::io only.
#
# OpenVDB headers are slow to compile: only crust.cpp, morphology.cpp, node_complex.cpp and
# crust_io.cpp include them (through detail/crust_impl.h); public headers expose plain project
# types.
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(OpenVDB REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_library(quadcrust_voxel STATIC
  grid_spec.cpp
  triangle_box.cpp
  simple_point.cpp
  crust.cpp
  morphology.cpp
  node_complex.cpp
  voxelize.cpp
  normals.cpp
  crust_io.cpp
  memory_estimate.cpp
)
add_library(quadcrust::voxel ALIAS quadcrust_voxel)
target_include_directories(quadcrust_voxel PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(quadcrust_voxel
  PUBLIC quadcrust::io TBB::tbb
  PRIVATE OpenVDB::openvdb Eigen3::Eigen quadcrust_warnings)
