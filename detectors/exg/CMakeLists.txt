# Vegetation segmentation shared by the exg and hough detector plugins (static, PIC: it is
# linked into each plugin so neither depends on the other at run time).
add_library(cropnav_vegetation STATIC src/vegetation.cpp src/canopy_split.cpp)
target_include_directories(cropnav_vegetation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cropnav_vegetation PUBLIC cropnav::core ${OpenCV_LIBS})
set_target_properties(cropnav_vegetation PROPERTIES CXX_VISIBILITY_PRESET hidden
                                                    VISIBILITY_INLINES_HIDDEN ON)

cropnav_add_plugin(cropnav_detector_exg detector exg src/exg_detector.cpp)
target_link_libraries(cropnav_detector_exg PRIVATE cropnav_vegetation)
