# The sweep report in a real headless browser (Debian's chromium, installed by
# scripts/install-deps): a small sweep of tiny runs, its report rendered to screenshots and its
# DOM checked for images that did not load. Without chromium the test is skipped.
find_program(CROPNAV_CHROMIUM NAMES chromium chromium-browser)
if(NOT CROPNAV_CHROMIUM)
  message(STATUS "tests/integration/report: chromium not installed: browser test skipped")
  add_test(NAME report_browser_test_skipped
           COMMAND sh -c "echo 'chromium is not installed (scripts/install-deps installs it): report browser test skipped'; exit 77")
  set_tests_properties(report_browser_test_skipped PROPERTIES SKIP_RETURN_CODE 77)
  return()
endif()

find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
cropnav_add_test(test_report_browser SOURCES test_report_browser.cpp LIBS ${OpenCV_LIBS})
target_compile_definitions(test_report_browser PRIVATE CROPNAV_CHROMIUM="${CROPNAV_CHROMIUM}")
add_dependencies(test_report_browser cropnav cropnav_backend_sim cropnav_detector_exg
                 cropnav_controller_ibvs cropnav_robot_husky)
