# penumbra::pipeline, the software GPU. It knows nothing of shadows or scenes.
file(GLOB PIPELINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(penumbra_pipeline ${PIPELINE_SOURCES})
add_library(penumbra::pipeline ALIAS penumbra_pipeline)
set_target_properties(penumbra_pipeline PROPERTIES EXPORT_NAME pipeline)
target_include_directories(penumbra_pipeline PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/penumbra>)
target_link_libraries(penumbra_pipeline
  PUBLIC penumbra::flags glm::glm Threads::Threads
  PRIVATE OpenImageIO::OpenImageIO)
