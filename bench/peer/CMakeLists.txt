# penumbra_peer: the same scene and algorithms through OpenGL 3.3 core on Mesa's llvmpipe (issue 8),
# for `penumbra bench --peer`. Optional: built only when Debian's EGL and GL development packages
# are found (libegl-dev libgl-dev, plus libgl1-mesa-dri libegl-mesa0 to run; cmake/setup.sh lists
# them as an optional group). Without them the rest of the tree builds as before.
find_package(OpenGL QUIET COMPONENTS OpenGL EGL)
if(OpenGL_OpenGL_FOUND AND OpenGL_EGL_FOUND)
  message(STATUS "penumbra_peer: EGL and OpenGL found, building the llvmpipe peer")
  add_executable(penumbra_peer penumbra_peer.cpp)
  target_link_libraries(penumbra_peer PRIVATE penumbra::shadows penumbra::scene penumbra::pipeline
    OpenGL::OpenGL OpenGL::EGL)
  set_target_properties(penumbra_peer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
else()
  message(STATUS "penumbra_peer: EGL or OpenGL development files not found (Debian: libegl-dev libgl-dev); "
                 "the llvmpipe peer is not built and `penumbra bench --peer` will say so")
endif()
