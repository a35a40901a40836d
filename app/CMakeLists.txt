# The command line's flag parsing, shared with the Python module (python/).
add_library(keylight_cli STATIC
  cli_common.cpp
  render_flags.cpp
  cli_common.h
  render_flags.h)
target_link_libraries(keylight_cli
  PUBLIC keylight_host CLI11::CLI11
  PRIVATE keylight_flags)

# The keylight command: every command's code in one object library, linked into `keylight` and,
# in builds with MPI + IceT, into `keylight-local` as well (the same program without the
# distributed part, which scripts/device-bundle --from carries to the GPU machine: MPI and
# ParaView's libraries would not fit its budget).
add_library(keylight_commands OBJECT
  main.cpp
  cmd_render.cpp
  cmd_devices.cpp
  cmd_diff.cpp
  cmd_bench.cpp
  cmd_view.cpp
  cmd_selftest.cpp
  cmd_presets.cpp
  commands.h)
target_link_libraries(keylight_commands PUBLIC keylight_cli keylight_host keylight_reference
  keylight_compare keylight_bench keylight_flags CLI11::CLI11 nlohmann_json::nlohmann_json)
# `keylight view` links the optional viewer when viewer/ built it.
if(TARGET keylight_viewer)
  target_link_libraries(keylight_commands PUBLIC keylight_viewer)
  target_compile_definitions(keylight_commands PRIVATE KEYLIGHT_HAVE_VIEWER=1)
endif()
add_executable(keylight cmd_render_distributed.cpp)
target_link_libraries(keylight PRIVATE keylight_commands)
# `keylight render --distributed` links the optional MPI + IceT part when host/ built it.
if(TARGET keylight_distributed)
  target_link_libraries(keylight PRIVATE keylight_distributed)
  target_compile_definitions(keylight PRIVATE KEYLIGHT_HAVE_DISTRIBUTED=1)
  add_executable(keylight-local cmd_render_distributed.cpp)
  target_link_libraries(keylight-local PRIVATE keylight_commands)
endif()
