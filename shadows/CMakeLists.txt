# penumbra::shadows, the techniques: sequences of passes over a scene.
file(GLOB SHADOWS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM SHADOWS_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/ground_truth.cpp)
add_library(penumbra_shadows ${SHADOWS_SOURCES})
add_library(penumbra::shadows ALIAS penumbra_shadows)
set_target_properties(penumbra_shadows PROPERTIES EXPORT_NAME shadows)
target_include_directories(penumbra_shadows PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/penumbra>)
target_link_libraries(penumbra_shadows PUBLIC penumbra::shaders penumbra::scene penumbra::pipeline)

# penumbra::ground_truth, the ray-traced reference (ground_truth.h): its own library so that
# only it needs Embree 3 (Debian libembree-dev). Embree stays behind ground_truth.h, so it is
# linked privately; an installed package offers this target only where Embree is found.
find_package(embree 3 REQUIRED)
add_library(penumbra_ground_truth ${CMAKE_CURRENT_SOURCE_DIR}/ground_truth.cpp)
add_library(penumbra::ground_truth ALIAS penumbra_ground_truth)
set_target_properties(penumbra_ground_truth PROPERTIES EXPORT_NAME ground_truth)
target_link_libraries(penumbra_ground_truth PUBLIC penumbra::shadows PRIVATE embree)
