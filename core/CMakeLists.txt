# The reference renderer: no tiles, no threads.
add_library(raster_core STATIC scene.cpp texture.cpp framebuffer.cpp frame.cpp setup.cpp raster.cpp reference.cpp)
target_link_libraries(raster_core PUBLIC glm::glm PRIVATE PkgConfig::STB)
