# The keylight command.
add_executable(keylight
  main.cpp
  cli_common.cpp
  cmd_render.cpp
  cmd_devices.cpp
  cmd_diff.cpp
  cmd_bench.cpp
  cmd_view.cpp
  cmd_presets.cpp
  cli_common.h
  commands.h)
target_link_libraries(keylight PRIVATE keylight_host keylight_reference keylight_compare
  keylight_bench keylight_flags CLI11::CLI11 nlohmann_json::nlohmann_json)
# `keylight view` links the optional viewer when viewer/ built it.
if(TARGET keylight_viewer)
  target_link_libraries(keylight PRIVATE keylight_viewer)
  target_compile_definitions(keylight PRIVATE KEYLIGHT_HAVE_VIEWER=1)
endif()
