# quadcrust::io — readers, writers, RawGeometry, mesh statistics. Depends on nothing above it.
find_package(PCL 1.10 REQUIRED COMPONENTS common io)
find_package(PNG REQUIRED)

add_library(quadcrust_io STATIC
  detail/atomic_file.cpp
  detail/file_buffer.cpp
  detail/text_scanner.cpp
  read.cpp
  read_obj.cpp
  read_off.cpp
  read_ply.cpp
  read_stl.cpp
  read_pcd.cpp
  read_xyz.cpp
  write_ply.cpp
  write_obj.cpp
  write_table.cpp
  mesh_stats.cpp
  synthetic.cpp
  write_png.cpp
  read_png.cpp
)
add_library(quadcrust::io ALIAS quadcrust_io)
target_include_directories(quadcrust_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(quadcrust_io PRIVATE quadcrust_warnings PNG::PNG)

# PCL headers and libraries stay private to read_pcd.cpp's target; its CMake config drags in
# many components, so only what PCD reading needs is linked.
target_include_directories(quadcrust_io SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(quadcrust_io PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(quadcrust_io PRIVATE ${PCL_COMMON_LIBRARIES} ${PCL_IO_LIBRARIES})
