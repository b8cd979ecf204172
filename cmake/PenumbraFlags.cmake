# Compiler flags every Penumbra target gets (design contract 1: determinism).
# -ffp-contract=off: no fused multiply-add, so GCC and Clang, Debug and Release
# round every float operation the same way. Never -ffast-math.
#
# penumbra::flags is exported with the package (cmake/PenumbraInstall.cmake): a consumer's
# shaders are inlined into our draw templates, so they are compiled in the consumer's
# translation units and must round the same way, with the same glm configuration and C++20.
# The warnings and the linker option are ours only (BUILD_INTERFACE): they do not travel.
add_library(penumbra_flags INTERFACE)
add_library(penumbra::flags ALIAS penumbra_flags)
set_target_properties(penumbra_flags PROPERTIES EXPORT_NAME flags)
target_compile_features(penumbra_flags INTERFACE cxx_std_20)
target_compile_options(penumbra_flags INTERFACE -ffp-contract=off -fno-fast-math
  "$<BUILD_INTERFACE:-Wall;-Wextra;-Wpedantic;-Wshadow;-Wconversion;-Wno-sign-conversion>")
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC's -Wconversion on float expressions inside glm is noise, not signal.
  target_compile_options(penumbra_flags INTERFACE $<BUILD_INTERFACE:-Wno-float-conversion>)
  # Lane types wider than the enabled ISA (pipeline/lanes.h, Float<8> at baseline x86-64) are
  # inline templates that never cross a call ABI; GCC's note that their ABI would change is noise.
  target_compile_options(penumbra_flags INTERFACE $<BUILD_INTERFACE:-Wno-psabi>)
endif()
if(PENUMBRA_SANITIZE)
  target_compile_options(penumbra_flags INTERFACE
    -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(penumbra_flags INTERFACE -fsanitize=address,undefined)
endif()
if(PENUMBRA_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "PENUMBRA_FUZZ needs Clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Libraries get coverage instrumentation without libFuzzer's main (fuzzer-no-link); the fuzz
  # executables add -fsanitize=fuzzer at link time (tests/fuzz/CMakeLists.txt). Any UBSan
  # report aborts, so the fuzzer records it as a crash.
  target_compile_options(penumbra_flags INTERFACE
    -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(penumbra_flags INTERFACE -fsanitize=address,undefined)
endif()
target_compile_definitions(penumbra_flags INTERFACE
  GLM_FORCE_CXX17 GLM_ENABLE_EXPERIMENTAL)
# Link only the shared libraries a binary uses. Debian's GCC driver does this by default, its
# Clang does not: there every test executable loaded OpenImageIO's 260 dependencies (OpenCV,
# FFmpeg, OpenVDB, ...) at start-up, 0.4 s per test process, 2.4x the GCC stage's test time.
target_link_options(penumbra_flags INTERFACE $<BUILD_INTERFACE:LINKER:--as-needed>)
