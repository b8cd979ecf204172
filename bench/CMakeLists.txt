# Google Benchmark programs. Figures go into bench/RESULTS.md with command, machine and date.
add_executable(bench_pipeline bench_pipeline.cpp)
target_link_libraries(bench_pipeline PRIVATE penumbra::shaders benchmark::benchmark)
set_target_properties(bench_pipeline PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)

# A frame's peak heap against its buffers (issue 8 target 4): a counting operator new.
add_executable(bench_memory bench_memory.cpp)
target_link_libraries(bench_memory PRIVATE penumbra::app)
set_target_properties(bench_memory PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)

# The Mesa llvmpipe peer of `penumbra bench --peer` (issue 8): built only when EGL and GL are found.
add_subdirectory(peer)
