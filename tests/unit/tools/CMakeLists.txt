# Unit tests of the cropnav_tools library. Each group of tests keeps its own list file.
file(GLOB CROPNAV_TOOLS_TEST_LISTS ${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists-*.cmake)
foreach(list ${CROPNAV_TOOLS_TEST_LISTS})
  include(${list})
endforeach()
