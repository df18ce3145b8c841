# cropnav_core: plugin SDK, plugin host, scenario config, navigation scheme, evaluator.
# A shared library so the host and every plugin see one copy of the interfaces' type info.
# Every source under src/ belongs to the core library (modules add files without editing this).
file(GLOB CROPNAV_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(cropnav_core SHARED ${CROPNAV_CORE_SOURCES})
add_library(cropnav::core ALIAS cropnav_core)
target_include_directories(cropnav_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_definitions(cropnav_core PRIVATE
  CROPNAV_INSTALL_PLUGIN_DIR="${CROPNAV_PLUGIN_INSTALL_DIR}")
target_link_libraries(cropnav_core
  PUBLIC Boost::boost
  PRIVATE Boost::filesystem yaml-cpp Eigen3::Eigen ${CMAKE_DL_LIBS})
install(TARGETS cropnav_core LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

add_subdirectory(tools)
# The `cropnav` executable (cli/) is declared by the top level after the modules, so it can
# link what they built.
