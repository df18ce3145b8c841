# The simulator: field generator, terrain, Bullet world, EGL renderer (static library
# cropnav_sim, also used by the tests) and the `sim` backend plugin.
find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet)
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)

add_library(cropnav_sim STATIC
  src/field.cpp
  src/terrain.cpp
  src/world_params.cpp
  src/physics.cpp
  src/egl_context.cpp
  src/renderer.cpp
  src/ground.cpp
  src/plant_mesh.cpp
  src/image_noise.cpp
  src/camera_effects.cpp)
target_include_directories(cropnav_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cropnav_sim
  PUBLIC cropnav::core
  PRIVATE PkgConfig::BULLET OpenGL::OpenGL OpenGL::EGL ${OpenCV_LIBS})
set_target_properties(cropnav_sim PROPERTIES
  POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)

cropnav_add_plugin(cropnav_backend_sim backend sim src/sim_backend.cpp)
target_link_libraries(cropnav_backend_sim PRIVATE cropnav_sim)

# The simulation-only `truth` detector: reads the sim backend's ground truth, not pixels.
cropnav_add_plugin(cropnav_detector_truth detector truth truth_detector/truth_detector.cpp)
target_include_directories(cropnav_detector_truth PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
