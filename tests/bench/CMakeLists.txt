# Benchmarks: a separate target, never part of `make test` (run with `make bench`).
add_executable(quadcrust_bench EXCLUDE_FROM_ALL read_bench.cpp)
target_link_libraries(quadcrust_bench PRIVATE quadcrust::io TBB::tbb quadcrust_warnings)
set_target_properties(quadcrust_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
