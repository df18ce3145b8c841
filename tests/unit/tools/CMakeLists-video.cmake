# The MJPEG AVI writer of `cropnav run --video` (cropnav/tools/mjpeg_avi.hpp); OpenCV's videoio
# only here, to read the files back independently (cropnav itself does not link it).
cropnav_add_test(test_mjpeg_avi SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_mjpeg_avi.cpp
  LIBS cropnav::tools opencv_core opencv_imgcodecs opencv_videoio)
