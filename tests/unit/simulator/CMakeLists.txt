# Simulator tests: field generator and terrain (library level), the sim backend through its
# plugin interface (determinism, terrain, drive), rendering against the camera model, and the
# `cropnav render` command.
cropnav_add_test(test_sim_field SOURCES test_field.cpp test_field_growth.cpp test_terrain.cpp
  test_image_noise.cpp LIBS cropnav_sim)
# The plant meshes' geometry (species, weed shapes) is tested on the simulator's own header.
target_include_directories(test_sim_field PRIVATE ${PROJECT_SOURCE_DIR}/simulator/src)
cropnav_add_test(test_sim_backend SOURCES test_sim_backend.cpp)
# Sensor and actuator fault models (frame delivery, command latency, friction patches).
cropnav_add_test(test_sim_faults SOURCES test_sensor_faults.cpp LIBS cropnav_sim)
cropnav_add_test(test_sim_render SOURCES test_render.cpp LIBS cropnav_sim)
# Sun, sky, cast shadows and the ground's appearance, at the library level.
cropnav_add_test(test_sim_shadows SOURCES test_shadows.cpp LIBS cropnav_sim)
target_include_directories(test_sim_shadows PRIVATE ${PROJECT_SOURCE_DIR}/simulator/src)
foreach(t test_sim_backend test_sim_render)
  add_dependencies(${t} cropnav_backend_sim cropnav_robot_husky cropnav_robot_bonnbot)
endforeach()

# The render command loads a whole scenario, so it needs the pipeline's plugins too.
cropnav_add_test(test_sim_render_cli SOURCES test_render_cli.cpp LIBS ${OpenCV_LIBS})
add_dependencies(test_sim_render_cli cropnav cropnav_backend_sim cropnav_robot_husky)
foreach(plugin cropnav_detector_exg cropnav_controller_ibvs)
  if(TARGET ${plugin})
    add_dependencies(test_sim_render_cli ${plugin})
  endif()
endforeach()

# The simulation-only truth detector and the render-free mode (needs the fixture backend for
# the refusal and the whole pipeline for the tiny run).
cropnav_add_test(test_sim_truth SOURCES test_truth_detector.cpp)
add_dependencies(test_sim_truth cropnav cropnav_backend_sim cropnav_detector_truth
  cropnav_robot_husky cropnav_test_plugins)
foreach(plugin cropnav_detector_exg cropnav_controller_ibvs)
  if(TARGET ${plugin})
    add_dependencies(test_sim_truth ${plugin})
  endif()
endforeach()

# The camera's image formation (camera_effects.hpp) and, through the backend, motion blur and
# the lens seen by the exg detector and the navigation.
cropnav_add_test(test_sim_camera_effects SOURCES test_camera_effects.cpp
  LIBS cropnav_sim ${OpenCV_LIBS})
add_dependencies(test_sim_camera_effects cropnav_backend_sim cropnav_robot_husky)
if(TARGET cropnav_detector_exg)
  add_dependencies(test_sim_camera_effects cropnav_detector_exg)
endif()
