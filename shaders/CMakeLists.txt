# penumbra::shaders, header-only C++ shader programs, one header per family.
add_library(penumbra_shaders INTERFACE)
add_library(penumbra::shaders ALIAS penumbra_shaders)
set_target_properties(penumbra_shaders PROPERTIES EXPORT_NAME shaders)
target_link_libraries(penumbra_shaders INTERFACE penumbra::pipeline)
