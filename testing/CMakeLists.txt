# penumbra::testing, GoogleTest helpers for shader tests: golden images (golden.h), probes with
# fragment histories (probe.h, history.h), replayable frames (frame.h), one-line draws
# (draws.h) and stage helpers (stages.h). Our own tests use it as a consumer's do.
file(GLOB TESTING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(penumbra_testing STATIC ${TESTING_SOURCES})
add_library(penumbra::testing ALIAS penumbra_testing)
set_target_properties(penumbra_testing PROPERTIES EXPORT_NAME testing)
target_include_directories(penumbra_testing PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/penumbra>)
# The comparison uses OpenImageIO's ImageBufAlgo; OIIO stays behind the .cpp files.
target_link_libraries(penumbra_testing PUBLIC penumbra::pipeline GTest::gtest PRIVATE OpenImageIO::OpenImageIO)
