# Simulator tests: field generator and terrain (library level), the sim backend through its
# plugin interface (determinism, terrain, drive), rendering against the camera model, and the
# `cropnav render` command.
cropnav_add_test(test_sim_field SOURCES test_field.cpp test_terrain.cpp test_image_noise.cpp
  LIBS cropnav_sim)
cropnav_add_test(test_sim_backend SOURCES test_sim_backend.cpp)
# Sensor and actuator fault models (frame delivery, command latency, friction patches).
cropnav_add_test(test_sim_faults SOURCES test_sensor_faults.cpp LIBS cropnav_sim)
cropnav_add_test(test_sim_render SOURCES test_render.cpp LIBS cropnav_sim)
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
