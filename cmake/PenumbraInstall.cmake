# `cmake --install build --prefix P`: the headers under P/include/penumbra/ in their source
# layout (pipeline/, shaders/, shadows/, scene/, testing/), the static libraries under P/lib,
# and the CMake package P/lib/cmake/Penumbra (PenumbraConfig.cmake, its version file and the
# exported targets penumbra::flags, ::pipeline, ::shaders, ::scene, ::shadows, and where they
# were built ::testing and ::ground_truth). The exported targets put P/include/penumbra on the
# include path, so a consumer writes #include "pipeline/draw.h" as our own code does, and
# add_subdirectory of a checkout gives the same target names (the ALIAS targets).
include(CMakePackageConfigHelpers)

set(PENUMBRA_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/Penumbra)

foreach(dir pipeline shaders shadows scene testing)
  if(IS_DIRECTORY ${PROJECT_SOURCE_DIR}/${dir})
    install(DIRECTORY ${PROJECT_SOURCE_DIR}/${dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/penumbra/${dir}
      FILES_MATCHING PATTERN "*.h")
  endif()
endforeach()

install(TARGETS penumbra_flags penumbra_pipeline penumbra_shaders penumbra_scene penumbra_shadows
  EXPORT PenumbraTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT PenumbraTargets NAMESPACE penumbra:: DESTINATION ${PENUMBRA_CMAKE_DIR})

# The optional parts get export sets of their own, so PenumbraConfig.cmake can load them only
# where their dependency is found: GoogleTest for ::testing, Embree 3 for ::ground_truth.
if(TARGET penumbra_testing)
  install(TARGETS penumbra_testing EXPORT PenumbraTestingTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(EXPORT PenumbraTestingTargets NAMESPACE penumbra:: DESTINATION ${PENUMBRA_CMAKE_DIR})
endif()
install(TARGETS penumbra_ground_truth EXPORT PenumbraGroundTruthTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT PenumbraGroundTruthTargets NAMESPACE penumbra:: DESTINATION ${PENUMBRA_CMAKE_DIR})

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/PenumbraConfig.cmake.in
  ${PROJECT_BINARY_DIR}/PenumbraConfig.cmake INSTALL_DESTINATION ${PENUMBRA_CMAKE_DIR})
# 0.x: a minor version may change the API, so only the same major.minor is compatible.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/PenumbraConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/PenumbraConfig.cmake ${PROJECT_BINARY_DIR}/PenumbraConfigVersion.cmake
  ${PROJECT_SOURCE_DIR}/cmake/FixOpenImageIO.cmake DESTINATION ${PENUMBRA_CMAKE_DIR})
