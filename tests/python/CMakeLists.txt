# The Python module's tests (pytest, Debian's python3-pytest), run by the interpreter the module
# was built for. Without the module (no pybind11-dev / python3-dev) the test skips with a reason.
if(TARGET keylight_python)
  add_test(NAME python COMMAND ${KEYLIGHT_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
    ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(python PROPERTIES LABELS python ENVIRONMENT
    "PYTHONPATH=${PROJECT_BINARY_DIR}/python;KEYLIGHT_BINARY=$<TARGET_FILE:keylight>;PYTHONDONTWRITEBYTECODE=1")
else()
  add_test(NAME python COMMAND sh -c
    "echo 'SKIP: the keylight Python module was not built (needs pybind11-dev and python3-dev; not built with KEYLIGHT_SANITIZE)'; exit 77")
  set_tests_properties(python PROPERTIES LABELS python SKIP_RETURN_CODE 77)
endif()
