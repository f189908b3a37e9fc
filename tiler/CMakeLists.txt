# The tiled parallel path, built on core/.
add_library(raster_tiler STATIC binning.cpp packed_triangle.cpp tiled_renderer.cpp vertices.cpp)
target_link_libraries(raster_tiler PUBLIC raster_core TBB::tbb)
