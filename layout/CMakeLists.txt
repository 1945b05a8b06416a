# quadcrust::layout — surface domains, curvature, cross fields, singularities (issue [L1]);
# dual loops and embedding follow ([L2], [L3], [P]).
find_package(OpenMesh REQUIRED CONFIG PATHS /usr/lib/x86_64-linux-gnu/cmake/OpenMesh)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# Debian 12's libsuitesparse-dev ships no CMake config for CHOLMOD: locate it by hand.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)

add_library(quadcrust_layout STATIC
  surface_domain.cpp
  triangle_mesh_domain.cpp
  point_domain.cpp
  curvature.cpp
  cross_field.cpp
  singularities.cpp
  detail/greedy_mixed_integer.cpp
  # [L2] stage 2
  covering.cpp
  dual_loops.cpp
  separation.cpp
  primalize.cpp
  dual_loop_layout.cpp
  refinement.cpp
  # [L3] stage 3
  aligned_param.cpp
  sizing_field.cpp
  layout_embedding.cpp
  quad_extraction.cpp
  base_complex.cpp
  # [P] point domain over the crust
  crust_samples.cpp
)
add_library(quadcrust::layout ALIAS quadcrust_layout)
target_include_directories(quadcrust_layout PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(quadcrust_layout PUBLIC quadcrust::io)
target_link_libraries(quadcrust_layout PUBLIC quadcrust::geodesy)
target_include_directories(quadcrust_layout SYSTEM PRIVATE ${CHOLMOD_INCLUDE_DIR})
target_compile_definitions(quadcrust_layout PRIVATE _USE_MATH_DEFINES)
target_link_libraries(quadcrust_layout PRIVATE
  quadcrust_warnings OpenMeshCore Eigen3::Eigen ${CHOLMOD_LIBRARY} ${SUITESPARSECONFIG_LIBRARY}
  TBB::tbb)
# GCC 12 reports a false -Wmaybe-uninitialized inside OpenMesh's property container (a
# value-initialised VectorT pushed into a std::vector); nothing of ours is involved.
set_source_files_properties(triangle_mesh_domain.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
