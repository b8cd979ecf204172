# penumbra::pipeline, the software GPU. It knows nothing of shadows or scenes.
file(GLOB PIPELINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(penumbra_pipeline ${PIPELINE_SOURCES})
add_library(penumbra::pipeline ALIAS penumbra_pipeline)
target_include_directories(penumbra_pipeline PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(penumbra_pipeline
  PUBLIC penumbra::flags glm::glm Threads::Threads
  PRIVATE OpenImageIO::OpenImageIO)
