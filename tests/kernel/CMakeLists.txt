# Kernel tests: offline syntax check with clang, a build of every variant on the device, and one
# small exact case per kernel. Each device test runs with both sampling paths.
find_program(KEYLIGHT_CLANG NAMES clang-14 clang)
set(variants
  ""
  "-DKL_USE_IMAGES"
  "-DKL_CUE_GI -DKL_CUE_L -DKL_CUE_O"
  "-DKL_CUE_GI -DKL_CUE_L -DKL_CUE_O -DKL_ORTHO -DKL_USE_IMAGES"
  "-DKL_RDRS10"
  "-DKL_RDRS10 -DKL_USE_IMAGES"
  "-DKL_CUE_GI -DKL_CUE_L -DKL_CUE_O -DKL_LIGHT_HALF -DKL_SHAPE_BYTE"
  "-DKL_CUE_GI -DKL_CUE_O -DKL_LIGHT_BYTE -DKL_SHAPE_HALF"
  "-DKL_CUE_GI -DKL_CUE_L -DKL_CUE_O -DKL_LIGHT_BYTE -DKL_SHAPE_HALF -DKL_USE_IMAGES"
  "-DKL_LANES=1 -DKL_SKIP_EMPTY"
  "-DKL_LANES=16 -DKL_RDRS10 -DKL_SKIP_EMPTY -DKL_PACK_CELLS=16"
  "-DKL_CUE_GI -DKL_CUE_L -DKL_CUE_O -DKL_PREINTEGRATED -DKL_SKIP_EMPTY"
  "-DKL_CUE_GI -DKL_CUE_L -DKL_CUE_O -DKL_PREINTEGRATED -DKL_SKIP_EMPTY -DKL_USE_IMAGES"
  "-DKL_DATA_UINT8 -DKL_DATA_SCALE=0x1.010102p-8f -DKL_DATA_OFFSET=0.0f -DKL_CUE_GI -DKL_CUE_L -DKL_CUE_O"
  "-DKL_LANES=1 -DKL_DATA_UINT16 -DKL_DATA_SCALE=1.0f -DKL_DATA_OFFSET=(-0.5f) -DKL_CUE_L -DKL_SKIP_EMPTY"
  "-DKL_LANES=16 -DKL_DATA_INT16 -DKL_DATA_SCALE=1.0f -DKL_DATA_OFFSET=0.5f -DKL_RDRS10"
  "-DKL_LANES=16 -DKL_INDEX64 -DKL_DATA_UINT8 -DKL_DATA_SCALE=1.0f -DKL_DATA_OFFSET=0.0f -DKL_CUE_GI -DKL_CUE_L -DKL_CUE_O -DKL_LIGHT_HALF -DKL_SHAPE_BYTE"
  "-DKL_CUE_GI -DKL_CUE_L -DKL_CUE_O -DKL_PART" # a distributed rank's part
  "-DKL_CUE_GI -DKL_CUE_L -DKL_CUE_O -DKL_PREINTEGRATED -DKL_SPLIT -DKL_SKIP_EMPTY" # split
  "-DKL_CUE_GI -DKL_CUE_L -DKL_CUE_O -DKL_PREINTEGRATED -DKL_SPLIT -DKL_PART") # split in a rank
foreach(file IN LISTS KEYLIGHT_KERNEL_FILES)
  get_filename_component(name ${file} NAME)
  if(NOT name MATCHES "\\.cl$")
    continue()
  endif()
  set(i 0)
  foreach(variant IN LISTS variants)
    separate_arguments(defs UNIX_COMMAND "${variant}")
    if(KEYLIGHT_CLANG)
      add_test(NAME kernel_syntax_${name}_${i}
        COMMAND ${KEYLIGHT_CLANG} -x cl -cl-std=CL1.2 -Xclang -finclude-default-header
                -fsyntax-only -Werror -I ${PROJECT_SOURCE_DIR}/kernels ${defs} ${file})
    else()
      add_test(NAME kernel_syntax_${name}_${i} COMMAND ${CMAKE_COMMAND} -E echo "SKIPPED: clang not found")
      set_tests_properties(kernel_syntax_${name}_${i} PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED")
    endif()
    set_tests_properties(kernel_syntax_${name}_${i} PROPERTIES LABELS "kernel;unit")
    math(EXPR i "${i} + 1")
  endforeach()
endforeach()

add_executable(kernel_tests
  kernel_build_test.cpp
  shape_filter_test.cpp
  light_volume_test.cpp
  light_blur_test.cpp
  raycast_test.cpp
  preintegration_test.cpp
  split_test.cpp
  recompute_test.cpp
  empty_space_test.cpp
  storage_test.cpp
  memory_plan_test.cpp
  device_data_test.cpp
  device_volume_test.cpp)
target_link_libraries(kernel_tests PRIVATE keylight_test_main keylight_test_cl keylight_reference
  keylight_flags)
# The lane kernels run on buffer devices only: the image-sampling entries leave their [lanes] cases
# out (run there, they skip with exit 77).
# A timeout, so that a kernel that never ends fails in minutes, not at CI's 90: the slowest entries
# (kernel_preintegration_*) take about 2 min alone and up to about 4 min beside another under
# ctest -j2 on the 2-core machine; 10 min is 2.5 times that. Debug and sanitizer builds run the
# host's reference renders several times slower: 4 times as long there.
set(kernel_timeout 600)
if(KEYLIGHT_SANITIZE OR CMAKE_BUILD_TYPE STREQUAL "Debug")
  set(kernel_timeout 2400)
endif()
foreach(sampling buffer image)
  set(spec "")
  if(sampling STREQUAL "image")
    set(spec "~[lanes]")
  endif()
  foreach(group build shape light raycast preintegration split recompute skip storage storage-half-g memory data volume)
    keylight_add_test(NAME kernel_${group}_${sampling} TARGET kernel_tests LABELS kernel
      ARGS "[${group}]${spec}" ENV "KEYLIGHT_SAMPLING=${sampling}" TIMEOUT ${kernel_timeout})
  endforeach()
endforeach()
