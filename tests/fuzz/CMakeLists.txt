# libFuzzer targets (PENUMBRA_FUZZ=ON, Clang): each is linked with -fsanitize=fuzzer, which
# brings libFuzzer's main; the libraries they link were instrumented by penumbra::flags.
# Run: build-fuzz/tests/fuzz/fuzz_gltf tests/fuzz/corpus/gltf (bench/FUZZ.md).
add_executable(fuzz_gltf fuzz_gltf.cpp)
target_link_libraries(fuzz_gltf PRIVATE penumbra::scene)
add_executable(fuzz_draw fuzz_draw.cpp)
target_link_libraries(fuzz_draw PRIVATE penumbra::pipeline)
add_executable(fuzz_technique fuzz_technique.cpp)
target_link_libraries(fuzz_technique PRIVATE penumbra::app)
foreach(t fuzz_gltf fuzz_draw fuzz_technique)
  target_link_options(${t} PRIVATE -fsanitize=fuzzer)
endforeach()
