# penumbra::scene, the edge that builds and loads scenes; it calls inward only.
# glTF through tinygltf (Debian builds it as a shared library), JSON checks through nlohmann_json,
# simplified casters through meshoptimizer. The embedded bunny data lives in data/.
find_package(TinyGLTF REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(meshoptimizer REQUIRED)
file(GLOB SCENE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(penumbra_scene ${SCENE_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/data/bunny_data.cpp)
add_library(penumbra::scene ALIAS penumbra_scene)
set_target_properties(penumbra_scene PROPERTIES EXPORT_NAME scene)
target_include_directories(penumbra_scene PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/penumbra>)
target_link_libraries(penumbra_scene PUBLIC penumbra::flags glm::glm
  PRIVATE TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json meshoptimizer::meshoptimizer)
