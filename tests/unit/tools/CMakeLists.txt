# The experiment tools library (core/tools): sweeps, plots, reports, file and text helpers.
cropnav_add_test(cropnav_tools_tests
  SOURCES test_text_io.cpp test_sweep.cpp test_run_plots.cpp test_report.cpp
          test_run_summary.cpp test_sweep_limits.cpp
  LIBS cropnav::tools)
