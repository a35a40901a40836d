# Numerical stress tests (issue 6): the OpenCL renderer against the reference renderer on small,
# extreme inputs (light directions, volumes, transfer functions, parameters) and on randomized
# configurations (1,000 per entry, each entry its own seeds; a failure prints the seed to rerun
# with KEYLIGHT_STRESS_ONLY). Label `stress`.
add_executable(stress_tests
  light_sweep_test.cpp
  volumes_test.cpp
  parameters_test.cpp
  random_test.cpp)
target_link_libraries(stress_tests PRIVATE keylight_test_main keylight_test_cl keylight_reference
  keylight_compare keylight_flags)
foreach(group light-sweep volumes tf params random)
  keylight_add_test(NAME stress_${group} TARGET stress_tests LABELS stress ARGS "[${group}]")
endforeach()
# The image sampling path and PoCL's other work-group method, on other random seeds.
keylight_add_test(NAME stress_light-sweep_images TARGET stress_tests LABELS stress
  ARGS "[light-sweep]" ENV "KEYLIGHT_SAMPLING=image")
keylight_add_test(NAME stress_random_images TARGET stress_tests LABELS stress
  ARGS "[random]" ENV "KEYLIGHT_SAMPLING=image;KEYLIGHT_STRESS_SEED=30160601")
keylight_add_test(NAME stress_random_cbs TARGET stress_tests LABELS stress
  ARGS "[random]" ENV "POCL_WORK_GROUP_METHOD=cbs;KEYLIGHT_STRESS_SEED=40160601")
# The one-ray and one-cell kernels (what GPUs run) and skipping off, on other random seeds.
keylight_add_test(NAME stress_random_nolanes TARGET stress_tests LABELS "stress;variant"
  ARGS "[random]" ENV "KEYLIGHT_TEST_LANES=off;KEYLIGHT_STRESS_SEED=50160601")
keylight_add_test(NAME stress_random_noskip TARGET stress_tests LABELS "stress;variant"
  ARGS "[random]" ENV "KEYLIGHT_TEST_SKIP=off;KEYLIGHT_STRESS_SEED=60160601")
foreach(group light-sweep volumes tf params)
  keylight_add_test(NAME stress_${group}_nolanes TARGET stress_tests LABELS "stress;variant"
    ARGS "[${group}]" ENV "KEYLIGHT_TEST_LANES=off")
endforeach()
