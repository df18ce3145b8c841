# Integration tests. Each block belongs to one issue; add yours as a block of its own.

# --- navigation (issue 5): `cropnav run` end to end on the tiny field -----------------------
cropnav_add_test(test_run_end_to_end SOURCES test_run_tiny.cpp)
add_dependencies(test_run_end_to_end cropnav cropnav_backend_sim cropnav_detector_exg
                 cropnav_controller_ibvs cropnav_robot_husky)

# --- experiments (issue 6): sweeps of real runs, reports ---------------------------------------
cropnav_add_test(test_experiments SOURCES test_experiments.cpp)
add_dependencies(test_experiments cropnav cropnav_backend_sim cropnav_detector_exg
                 cropnav_controller_ibvs cropnav_robot_husky)

# --- sensor and actuator faults: each worlds/stress/faults_*.yaml on the tiny field ------------
cropnav_add_test(test_faults SOURCES test_faults.cpp)
add_dependencies(test_faults cropnav cropnav_backend_sim cropnav_detector_exg
                 cropnav_controller_ibvs cropnav_robot_husky cropnav_robot_bonnbot)

# --- issue 7 (ros1 backend, bag recording and replay): real rosmaster on loopback -----------
# CROPNAV_HAVE_ROS1 is set by plugins/ros1 when Debian's ROS 1 packages are installed.
if(CROPNAV_HAVE_ROS1 AND TARGET cropnav_backend_ros1)
  add_subdirectory(ros1)
endif()

# --- sweeps on Slurm: a real one-node cluster started by a CTest fixture ----------
add_subdirectory(slurm)

# --- sweep report: rendered by a real headless chromium -------------------------
add_subdirectory(report)

# --- reliability: `cropnav check` refuses what `run` would, with the location -----
cropnav_add_test(test_check_world SOURCES test_check_world.cpp)
add_dependencies(test_check_world cropnav cropnav_backend_sim cropnav_detector_exg
                 cropnav_controller_ibvs cropnav_robot_husky cropnav_robot_bonnbot)

# --- no silent data loss: full disks (tmpfs), killed and interrupted sweeps, videos
# of interrupted runs, detect's inputs -----------------------------------------------------------
cropnav_add_test(test_outputs SOURCES test_outputs.cpp LIBS ${OpenCV_LIBS} opencv_videoio)
add_dependencies(test_outputs cropnav cropnav_backend_sim cropnav_detector_exg
                 cropnav_controller_ibvs cropnav_robot_husky)

# --- stress suite: every worlds/stress file and stress sweep run passes `cropnav check`
cropnav_add_test(test_stress_files SOURCES test_stress_files.cpp LIBS cropnav::tools)
add_dependencies(test_stress_files cropnav cropnav_backend_sim cropnav_detector_exg
                 cropnav_controller_ibvs cropnav_robot_husky cropnav_robot_bonnbot)
# --- smooth steering: the ibvs row-feature filter lowers the yaw-rate change on tiny -
cropnav_add_test(test_smooth_steering SOURCES test_smooth_steering.cpp)
add_dependencies(test_smooth_steering cropnav cropnav_backend_sim cropnav_detector_exg
                 cropnav_controller_ibvs cropnav_robot_husky)

# --- reliability: Mesa's on-disk shader cache stays off unless the user asks for it ----------
cropnav_add_test(test_shader_cache SOURCES test_shader_cache.cpp)
add_dependencies(test_shader_cache cropnav cropnav_backend_sim cropnav_detector_exg
                 cropnav_controller_ibvs cropnav_robot_husky)

# --- CI's sanitizer stage: which sanitizer logs count as findings (scripts/sanitizer-reports) --
add_test(NAME "sanitizer logs: LeakSanitizer register notices alone are no finding, reports are"
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/sanitizers/test_sanitizer_reports.sh)
