# The `penumbra` command line program, placed at build/penumbra.
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
file(GLOB APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(penumbra ${APP_SOURCES})
target_link_libraries(penumbra PRIVATE penumbra::shadows penumbra::scene penumbra::pipeline CLI11::CLI11
  nlohmann_json::nlohmann_json)
target_include_directories(penumbra PRIVATE ${PROJECT_SOURCE_DIR})
set_target_properties(penumbra PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
