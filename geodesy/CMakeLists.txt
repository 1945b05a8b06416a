# quadcrust::geodesy — Fast Marching, STVD, paths, parameterisations (issues [G], [A]).
# Eigen, Ipopt and TBB stay private: public headers expose only project types (geodesy/vec3.h).
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(PCL 1.10 REQUIRED COMPONENTS common kdtree)

add_library(quadcrust_geodesy STATIC
  surface_mesh.cpp
  surface_norm.cpp
  surface_distance.cpp
  detail/chain_measure.cpp
  dijkstra.cpp
  stvd.cpp
  stvd_meta_graph.cpp
  lanthier.cpp
  discrete_metric.cpp
  detail/quadratic_program.cpp
  mesh_fast_marching.cpp
  crust_distance.cpp
  crust_sweep.cpp
  detail/point_planes.cpp
  crust_path.cpp
  parameterization.cpp
)
add_library(quadcrust::geodesy ALIAS quadcrust_geodesy)
target_include_directories(quadcrust_geodesy PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(quadcrust_geodesy
  PUBLIC quadcrust::voxel
  PRIVATE Eigen3::Eigen PkgConfig::IPOPT TBB::tbb ${PCL_KDTREE_LIBRARIES} ${PCL_COMMON_LIBRARIES} quadcrust_warnings)
# PCL (kd-tree for point-cloud plane fits) stays private to detail/point_planes.cpp's target.
target_include_directories(quadcrust_geodesy SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(quadcrust_geodesy PRIVATE ${PCL_DEFINITIONS})
