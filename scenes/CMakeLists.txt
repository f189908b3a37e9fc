add_library(raster_scenes STATIC cornell.cpp procedural.cpp registry.cpp framing.cpp gltf.cpp gltf_accessor.cpp
                                 gltf_image.cpp gltf_io.cpp gltf_validate.cpp gltf_export.cpp)
target_link_libraries(raster_scenes PUBLIC raster_core PRIVATE TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json PkgConfig::STB)
