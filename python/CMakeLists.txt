# The Python module `keylight` (pybind11), built into build/python/ when pybind11 and the Python
# headers are found (Debian: pybind11-dev, python3-dev; numpy at run time: python3-numpy).
if(KEYLIGHT_SANITIZE OR KEYLIGHT_FUZZ)
  # An instrumented extension cannot be loaded into an uninstrumented interpreter.
  message(STATUS "keylight Python module: not built with KEYLIGHT_SANITIZE or KEYLIGHT_FUZZ")
  return()
endif()
if(NOT DEFINED Python_EXECUTABLE)
  # The first python3 on PATH may be another interpreter (e.g. pyenv's) without the system's
  # numpy and headers; the system's is the one on the default search path.
  execute_process(COMMAND sh -c "command -v -p python3" OUTPUT_VARIABLE system_python
    OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE found)
  if(found EQUAL 0 AND system_python)
    set(Python_EXECUTABLE ${system_python} CACHE FILEPATH "Python interpreter for the module")
  endif()
endif()
find_package(Python 3 COMPONENTS Interpreter Development.Module)
if(Python_FOUND)
  find_package(pybind11 CONFIG QUIET)
endif()
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "keylight Python module: not built (needs pybind11-dev and python3-dev)")
  return()
endif()
message(STATUS "keylight Python module: build/python for ${Python_EXECUTABLE}")

pybind11_add_module(keylight_python MODULE NO_EXTRAS keylight_module.cpp)
set_target_properties(keylight_python PROPERTIES
  OUTPUT_NAME keylight
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_compile_definitions(keylight_python PRIVATE KEYLIGHT_VERSION="${PROJECT_VERSION}")
target_link_libraries(keylight_python PRIVATE keylight_cli keylight_host keylight_reference
  keylight_compare keylight_warnings nlohmann_json::nlohmann_json)
set(KEYLIGHT_PYTHON_EXECUTABLE ${Python_EXECUTABLE} PARENT_SCOPE)
