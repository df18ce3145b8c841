# The hough detector reuses the exg segmentation (cropnav_vegetation, from detectors/exg).
if(TARGET cropnav_vegetation)
  cropnav_add_plugin(cropnav_detector_hough detector hough src/hough_detector.cpp)
  target_link_libraries(cropnav_detector_hough PRIVATE cropnav_vegetation)
else()
  message(WARNING "detectors/hough needs detectors/exg (cropnav_vegetation); skipped")
endif()
