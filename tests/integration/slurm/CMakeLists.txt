# Sweeps on Slurm against a real one-node cluster (scripts/local-slurm): a CTest fixture
# starts it before the tests and stops it after them, in a folder of this build tree. Without
# Debian's slurm-wlm and munge (scripts/install-deps installs them) the tests are skipped.
find_program(CROPNAV_SLURMCTLD slurmctld PATHS /usr/sbin /usr/local/sbin)
find_program(CROPNAV_SLURMD slurmd PATHS /usr/sbin /usr/local/sbin)
find_program(CROPNAV_MUNGED munged PATHS /usr/sbin /usr/local/sbin)
find_program(CROPNAV_SBATCH sbatch)
if(NOT CROPNAV_SLURMCTLD OR NOT CROPNAV_SLURMD OR NOT CROPNAV_MUNGED OR NOT CROPNAV_SBATCH)
  message(STATUS "tests/integration/slurm: slurm-wlm/munge not installed: Slurm tests skipped")
  add_test(NAME slurm_tests_skipped
           COMMAND sh -c "echo 'slurm-wlm and munge are not installed (scripts/install-deps installs them): Slurm sweep tests skipped'; exit 77")
  set_tests_properties(slurm_tests_skipped PROPERTIES SKIP_RETURN_CODE 77)
  return()
endif()

set(CROPNAV_TEST_SLURM_DIR ${CMAKE_BINARY_DIR}/tests/slurm-cluster)
set(CROPNAV_TEST_SLURM_ENV "CROPNAV_SLURM_DIR=${CROPNAV_TEST_SLURM_DIR}")
add_test(NAME slurm_cluster_up COMMAND ${CMAKE_SOURCE_DIR}/scripts/local-slurm up)
add_test(NAME slurm_cluster_down COMMAND ${CMAKE_SOURCE_DIR}/scripts/local-slurm down)
set_tests_properties(slurm_cluster_up PROPERTIES FIXTURES_SETUP slurm_cluster
                     ENVIRONMENT "${CROPNAV_TEST_SLURM_ENV}" TIMEOUT 60)
set_tests_properties(slurm_cluster_down PROPERTIES FIXTURES_CLEANUP slurm_cluster
                     ENVIRONMENT "${CROPNAV_TEST_SLURM_ENV}" TIMEOUT 60)

add_executable(cropnav_slurm_tests test_slurm_sweep.cpp)
target_link_libraries(cropnav_slurm_tests PRIVATE cropnav_test_main)
set_target_properties(cropnav_slurm_tests PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
add_dependencies(cropnav_slurm_tests cropnav cropnav_backend_sim cropnav_detector_exg
                 cropnav_controller_ibvs cropnav_robot_husky)
# The test sets SLURM_CONF itself: catch_discover_tests passes only the first element of an
# ENVIRONMENT list on. The tests share the cluster's CPUs: one at a time (RESOURCE_LOCK).
target_compile_definitions(cropnav_slurm_tests PRIVATE
  CROPNAV_TEST_SLURM_CONF="${CROPNAV_TEST_SLURM_DIR}/etc/slurm.conf")
catch_discover_tests(cropnav_slurm_tests WORKING_DIRECTORY ${CMAKE_BINARY_DIR}
                     PROPERTIES ENVIRONMENT "CROPNAV_PLUGIN_PATH="
                     FIXTURES_REQUIRED slurm_cluster RESOURCE_LOCK slurm_cluster TIMEOUT 300)
