# CRBD scoring (cropnav/tools/crbd.hpp) on synthetic ground truth.
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
cropnav_add_test(test_crbd SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_crbd.cpp
  LIBS cropnav::tools ${OpenCV_LIBS})

# The synthetic CRBD-form ground truth (cropnav/tools/dataset.hpp) against the camera model.
cropnav_add_test(test_dataset SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_dataset.cpp
  LIBS cropnav::tools ${OpenCV_LIBS})
