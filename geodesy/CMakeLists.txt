# quadcrust::geodesy — Fast Marching, STVD, paths, parameterisations (issues [G], [A]).
# No sources yet: an interface target so that the dependency chain io <- voxel <- geodesy is final.
add_library(quadcrust_geodesy INTERFACE)
add_library(quadcrust::geodesy ALIAS quadcrust_geodesy)
target_link_libraries(quadcrust_geodesy INTERFACE quadcrust::voxel)
