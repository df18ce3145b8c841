# Sanitizer and fuzzing builds (scripts/test-sanitizers, scripts/fuzz).
#   -DCROPNAV_SANITIZE=address,undefined  every target, plugins included, is instrumented
#   -DCROPNAV_FUZZ=ON (clang only)         libFuzzer targets of tests/fuzz (implies ASan+UBSan)
# The flags go into the global compile and link flags, so every module and every plugin (a
# MODULE library loaded with Boost.DLL, hence linked with CMAKE_MODULE_LINKER_FLAGS) gets them
# without touching its CMakeLists.
set(CROPNAV_SANITIZE "" CACHE STRING "sanitizers for every target, e.g. address,undefined")
option(CROPNAV_FUZZ "build the libFuzzer targets of tests/fuzz (clang)" OFF)

if(CROPNAV_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "CROPNAV_FUZZ needs clang (libFuzzer): configure with "
                        "-DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++")
  endif()
  if(NOT CROPNAV_SANITIZE)
    set(CROPNAV_SANITIZE "address,undefined")
  endif()
endif()

if(CROPNAV_SANITIZE)
  # No recovery: a report ends the process with an error, so CTest and the fuzzer see it.
  set(CROPNAV_SANITIZE_FLAGS
      "-fsanitize=${CROPNAV_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all")
  if(CROPNAV_FUZZ)
    # Coverage feedback for the fuzzer in every library; the fuzz targets add -fsanitize=fuzzer.
    string(APPEND CROPNAV_SANITIZE_FLAGS " -fsanitize=fuzzer-no-link")
  endif()
  string(APPEND CMAKE_C_FLAGS " ${CROPNAV_SANITIZE_FLAGS}")
  string(APPEND CMAKE_CXX_FLAGS " ${CROPNAV_SANITIZE_FLAGS}")
  foreach(kind EXE SHARED MODULE)
    string(APPEND CMAKE_${kind}_LINKER_FLAGS " -fsanitize=${CROPNAV_SANITIZE}")
  endforeach()
  # Executables keep every library mapped until exit (tests/sanitizers/keep_loaded.c), so leak
  # reports name the library and the suppressions can match it.
  set(CROPNAV_KEEP_LOADED_OBJECT ${CMAKE_BINARY_DIR}/cropnav_keep_loaded.o)
  execute_process(
    COMMAND ${CMAKE_C_COMPILER} -c -fPIC ${CMAKE_CURRENT_LIST_DIR}/../tests/sanitizers/keep_loaded.c
            -o ${CROPNAV_KEEP_LOADED_OBJECT}
    RESULT_VARIABLE keep_loaded_result)
  if(NOT keep_loaded_result EQUAL 0)
    message(FATAL_ERROR "cannot compile tests/sanitizers/keep_loaded.c")
  endif()
  if(NOT CROPNAV_FUZZ)  # the fuzzers keep their plugins with RTLD_NODELETE themselves
    string(APPEND CMAKE_EXE_LINKER_FLAGS " ${CROPNAV_KEEP_LOADED_OBJECT}")
  endif()
  message(STATUS "cropnav: sanitizers ${CROPNAV_SANITIZE}")
endif()
