# quadcrust::voxel — the sparse crust (issue [V]). Depends on quadcrust::io only.
add_library(quadcrust_voxel STATIC
  grid_spec.cpp
)
add_library(quadcrust::voxel ALIAS quadcrust_voxel)
target_include_directories(quadcrust_voxel PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(quadcrust_voxel PUBLIC quadcrust::io PRIVATE quadcrust_warnings)
