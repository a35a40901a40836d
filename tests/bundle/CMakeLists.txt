# The GPU-machine tooling (docs/gpu.md), run here on PoCL: the device bundle in an emptied
# environment, `keylight selftest` failing where it must, and scripts/device-check --quick.
find_program(KEYLIGHT_BASH bash REQUIRED)
foreach(name bundle selftest device_check)
  add_test(NAME bundle_${name}
    COMMAND ${KEYLIGHT_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/${name}_test.sh
      ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR} $<TARGET_FILE:keylight>)
  set_tests_properties(bundle_${name} PROPERTIES LABELS bundle SKIP_RETURN_CODE 77 TIMEOUT 300)
endforeach()
