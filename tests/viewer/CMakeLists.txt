# The viewer (issue 7). view_state needs only keylight_common; the rest needs the optional viewer
# library. The scripted tests run the real binary under xvfb-run (skipped when it is missing).
keylight_add_test(NAME viewer_view_state LABELS unit
  SOURCES view_state_test.cpp LIBS keylight_common nlohmann_json::nlohmann_json)

if(NOT TARGET keylight_viewer)
  # Built without GLFW/ImGui: `keylight view` must say so and exit 1.
  add_test(NAME viewer_not_built COMMAND keylight view)
  set_tests_properties(viewer_not_built PROPERTIES LABELS unit
    PASS_REGULAR_EXPRESSION "built without the viewer")
  return()
endif()

keylight_add_test(NAME viewer_controls LABELS unit
  SOURCES view_controls_test.cpp LIBS keylight_viewer)
keylight_add_test(NAME viewer_tf_editor LABELS unit
  SOURCES tf_editor_test.cpp LIBS keylight_viewer nlohmann_json::nlohmann_json)

add_executable(viewer_script_tests script_test.cpp)
target_link_libraries(viewer_script_tests PRIVATE keylight_test_main keylight_compare
  keylight_host keylight_flags nlohmann_json::nlohmann_json)
target_compile_definitions(viewer_script_tests PRIVATE KEYLIGHT_BINARY="$<TARGET_FILE:keylight>")
add_dependencies(viewer_script_tests keylight)
foreach(group camera light tf-editor no-display)
  keylight_add_test(NAME viewer_script_${group} TARGET viewer_script_tests LABELS viewer
    ARGS "[${group}]")
  # xvfb-run -a picks the first free display number; two at once can pick the same one and the
  # first to finish takes the other's X server with it (bench_smoke's peers failed so).
  set_tests_properties(viewer_script_${group} PROPERTIES RESOURCE_LOCK xvfb_display)
endforeach()

# The preview level of detail against the full frame (PSNR/SSIM printed; a loose floor checked).
keylight_add_test(NAME viewer_lod LABELS "viewer;image" SOURCES lod_test.cpp
  LIBS keylight_test_cl keylight_viewer keylight_compare ARGS "[lod]")
# The dataset half: its own entry, so that a missing dataset skips it (exit 77) and only it.
keylight_add_test(NAME viewer_lod_bonsai TARGET viewer_lod LABELS "viewer;image;dataset"
  ARGS "[lod-bonsai]")
