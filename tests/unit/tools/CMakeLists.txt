# The experiment tools library (core/tools): sweeps, plots, reports, file and text helpers.
cropnav_add_test(cropnav_tools_tests
  SOURCES test_text_io.cpp test_sweep.cpp test_run_plots.cpp test_report.cpp
          test_run_summary.cpp test_sweep_limits.cpp
          test_run_outputs.cpp
  LIBS cropnav::tools)

# Further groups of tool tests keep their own list file (CMakeLists-<group>.cmake).
file(GLOB CROPNAV_TOOLS_TEST_LISTS ${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists-*.cmake)
foreach(list ${CROPNAV_TOOLS_TEST_LISTS})
  include(${list})
endforeach()
