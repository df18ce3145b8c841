# cropnav_tools: the experiment tools as a library (sweeps, CRBD scoring, plots, reports, the
# run summary). The `cropnav` executable and the tests link it; plugins never do. Every
# source under src/ belongs to it, so a tool lands as files here without editing this list.
file(GLOB CROPNAV_TOOLS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(cropnav_tools STATIC ${CROPNAV_TOOLS_SOURCES})
add_library(cropnav::tools ALIAS cropnav_tools)
target_include_directories(cropnav_tools PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cropnav_tools PUBLIC cropnav::core
  PRIVATE yaml-cpp ${OpenCV_LIBS} Threads::Threads)
