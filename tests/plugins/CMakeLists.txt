# Test-only plugin libraries, built into build/tests/plugins (never into build/lib/cropnav).
set(CROPNAV_TEST_PLUGIN_OUTPUT ${CMAKE_BINARY_DIR}/tests/plugins)

function(cropnav_test_plugin target file_name source define)
  add_library(${target} MODULE ${source})
  set_target_properties(${target} PROPERTIES
    OUTPUT_NAME ${file_name} PREFIX lib
    LIBRARY_OUTPUT_DIRECTORY ${CROPNAV_TEST_PLUGIN_OUTPUT}
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  target_compile_definitions(${target} PRIVATE ${define})
  target_link_libraries(${target} PRIVATE cropnav::core)
endfunction()

cropnav_test_plugin(test_fixture_detector cropnav_detector_fixture fixtures.cpp CROPNAV_FIXTURE_DETECTOR)
cropnav_test_plugin(test_fixture_controller cropnav_controller_fixture fixtures.cpp CROPNAV_FIXTURE_CONTROLLER)
cropnav_test_plugin(test_fixture_robot cropnav_robot_fixture fixtures.cpp CROPNAV_FIXTURE_ROBOT)
cropnav_test_plugin(test_fixture_backend cropnav_backend_fixture fixtures.cpp CROPNAV_FIXTURE_BACKEND)
cropnav_test_plugin(test_broken_wrong_abi cropnav_detector_wrong_abi broken.cpp BROKEN_WRONG_ABI)
cropnav_test_plugin(test_broken_fingerprint cropnav_detector_bad_fingerprint broken.cpp BROKEN_BAD_FINGERPRINT)
cropnav_test_plugin(test_broken_missing_factory cropnav_detector_missing_factory broken.cpp BROKEN_MISSING_FACTORY)
cropnav_test_plugin(test_broken_wrong_kind cropnav_detector_wrong_kind broken.cpp BROKEN_WRONG_KIND)
cropnav_test_plugin(test_broken_configure_throws cropnav_detector_configure_throws broken.cpp BROKEN_CONFIGURE_THROWS)
cropnav_test_plugin(test_broken_not_a_plugin cropnav_detector_not_a_plugin broken.cpp BROKEN_NOT_A_PLUGIN)

add_custom_target(cropnav_test_plugins DEPENDS
  test_fixture_detector test_fixture_controller test_fixture_robot test_fixture_backend
  test_broken_wrong_abi test_broken_fingerprint test_broken_missing_factory
  test_broken_wrong_kind test_broken_configure_throws test_broken_not_a_plugin)
