# Detector tests: the core's robust row fit, the exg and hough plugins, and the detect /
# eval-rows commands (these run the built `cropnav` with the plugins of this build tree).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)

cropnav_add_test(test_row_fit SOURCES test_row_fit.cpp)

cropnav_add_test(test_detector_plugins SOURCES test_detector_plugins.cpp LIBS ${OpenCV_LIBS})
if(TARGET cropnav_detector_exg AND TARGET cropnav_detector_hough)
  add_dependencies(test_detector_plugins cropnav_detector_exg cropnav_detector_hough)
endif()

# The shared segmentation under sensor noise, linked directly.
if(TARGET cropnav_vegetation)
  cropnav_add_test(test_exg_noise SOURCES test_exg_noise.cpp LIBS cropnav_vegetation ${OpenCV_LIBS})
  # Closed canopy: shadowed leaves, rows joined by their leaves.
  cropnav_add_test(test_exg_canopy SOURCES test_exg_canopy.cpp LIBS cropnav_vegetation ${OpenCV_LIBS})
  # Straw (crop residue) is not a plant.
  cropnav_add_test(test_exg_residue SOURCES test_exg_residue.cpp LIBS cropnav_vegetation ${OpenCV_LIBS})
endif()

cropnav_add_test(test_detect_cli SOURCES test_detect_cli.cpp LIBS ${OpenCV_LIBS})
# GCC 12 warns falsely (-Wrestrict, GCC bug 105329) on "literal" + std::string at -O3.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(test_detect_cli PRIVATE -Wno-restrict)
endif()
add_dependencies(test_detect_cli cropnav)
if(TARGET cropnav_detector_exg AND TARGET cropnav_detector_hough)
  add_dependencies(test_detect_cli cropnav_detector_exg cropnav_detector_hough)
endif()

# The hough detector's joint row model, linked directly.
if(TARGET cropnav_lattice)
  cropnav_add_test(test_lattice SOURCES test_lattice.cpp LIBS cropnav_lattice)
endif()
