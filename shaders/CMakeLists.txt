# penumbra::shaders, header-only C++ shader programs, one header per family.
add_library(penumbra_shaders INTERFACE)
add_library(penumbra::shaders ALIAS penumbra_shaders)
target_link_libraries(penumbra_shaders INTERFACE penumbra::pipeline)
