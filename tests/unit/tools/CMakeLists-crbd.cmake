# CRBD scoring (cropnav/tools/crbd.hpp) on synthetic ground truth.
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
cropnav_add_test(test_crbd SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_crbd.cpp
  LIBS cropnav::tools ${OpenCV_LIBS})
