# penumbra::shadows, the techniques: sequences of passes over a scene.
file(GLOB SHADOWS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(penumbra_shadows ${SHADOWS_SOURCES})
add_library(penumbra::shadows ALIAS penumbra_shadows)
target_include_directories(penumbra_shadows PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(penumbra_shadows PUBLIC penumbra::shaders penumbra::scene penumbra::pipeline)
# The ray-traced ground truth (ground_truth.cpp) traces occlusion rays with Embree 3 (Debian
# libembree-dev); Embree stays behind ground_truth.h, so it is linked privately.
find_package(embree 3 REQUIRED)
target_link_libraries(penumbra_shadows PRIVATE embree)
