# Every tests/*.cmake adds its own test executables (one file per area, so
# that areas are added without touching each other's lists).
include(GoogleTest)
set(RASTER_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "the shared/ folder (glTF samples)")
file(GLOB RASTER_TEST_AREAS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cmake")
foreach(area IN LISTS RASTER_TEST_AREAS)
  include(${area})
endforeach()
