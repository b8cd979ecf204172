# penumbra::scene, the edge that builds and loads scenes; it calls inward only.
file(GLOB SCENE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(penumbra_scene ${SCENE_SOURCES})
add_library(penumbra::scene ALIAS penumbra_scene)
target_include_directories(penumbra_scene PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(penumbra_scene PUBLIC penumbra::flags glm::glm)
