# The quadcrust executable: subcommands, progress, JSON summaries. Holds no algorithms.
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)

add_executable(quadcrust
  main.cpp
  cli_context.cpp
  progress_bar.cpp
  cmd_info.cpp
  cmd_demo.cpp
  cmd_voxelize.cpp
  cmd_field.cpp
  field_options.cpp
  cmd_distance.cpp
  cmd_path.cpp
  cmd_param.cpp
  cmd_decal.cpp
  cmd_render.cpp
  polyline_obj.cpp
  cmd_layout.cpp
  layout_domain.cpp
  crust_options.cpp
  render.cpp
  memory_budget.cpp
)
target_compile_definitions(quadcrust PRIVATE QUADCRUST_VERSION="${PROJECT_VERSION}")
target_include_directories(quadcrust PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(quadcrust PRIVATE
  quadcrust::layout quadcrust::geodesy quadcrust::voxel quadcrust::io TBB::tbb CLI11::CLI11 nlohmann_json::nlohmann_json quadcrust_warnings)
