# The hough detector reuses the exg segmentation (cropnav_vegetation, from detectors/exg). Its
# joint row model (lattice.hpp) is a static library so the unit tests reach it directly.
if(TARGET cropnav_vegetation)
  add_library(cropnav_lattice STATIC src/lattice.cpp)
  target_include_directories(cropnav_lattice PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  set_target_properties(cropnav_lattice PROPERTIES POSITION_INDEPENDENT_CODE ON
                        CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  # The run-time dispatched AVX-512 sums (lattice.cpp) must round as the scalar code does: no
  # fused multiply-adds, which -ffp-contract=fast (GCC's default) would form where FMA exists.
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(cropnav_lattice PRIVATE -ffp-contract=off)
  endif()
  cropnav_add_plugin(cropnav_detector_hough detector hough src/hough_detector.cpp)
  target_link_libraries(cropnav_detector_hough PRIVATE cropnav_vegetation cropnav_lattice)
else()
  message(WARNING "detectors/hough needs detectors/exg (cropnav_vegetation); skipped")
endif()
