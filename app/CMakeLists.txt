# The `penumbra` command line program, placed at build/penumbra. Everything but main.cpp is the
# library penumbra_app, so tests/app/ can drive the subcommands in-process (app::run_cli, app/cli.h).
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
file(GLOB APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM APP_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(penumbra_app STATIC ${APP_SOURCES})
add_library(penumbra::app ALIAS penumbra_app)
target_link_libraries(penumbra_app PUBLIC penumbra::shadows penumbra::ground_truth penumbra::scene penumbra::pipeline CLI11::CLI11
  nlohmann_json::nlohmann_json)
# The bench's plots (app/plot.cpp) draw with OpenImageIO's ImageBufAlgo.
target_link_libraries(penumbra_app PRIVATE OpenImageIO::OpenImageIO)
target_include_directories(penumbra_app PUBLIC ${PROJECT_SOURCE_DIR})

add_executable(penumbra main.cpp)
target_link_libraries(penumbra PRIVATE penumbra::app)
set_target_properties(penumbra PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
