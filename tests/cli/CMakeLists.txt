# The keylight command on bad input (issue 6): every case must exit 1 (no crash, no hang) with a
# message naming the file or flag and what was expected, and write no output file. The inputs are
# generated at test time in the scratch folder.
keylight_add_test(NAME cli_bad_input LABELS cli
  SOURCES bad_input_test.cpp LIBS keylight_common ZLIB::ZLIB)
target_compile_definitions(cli_bad_input PRIVATE KEYLIGHT_BINARY="$<TARGET_FILE:keylight>")
add_dependencies(cli_bad_input keylight)

# `keylight presets`: the names --tf accepts and a file's presets.
keylight_add_test(NAME cli_presets LABELS cli SOURCES presets_test.cpp LIBS keylight_common)
target_compile_definitions(cli_presets PRIVATE KEYLIGHT_BINARY="$<TARGET_FILE:keylight>")
add_dependencies(cli_presets keylight)

# Progress lines of `keylight render` (common/progress.h), and --quiet.
keylight_add_test(NAME cli_progress LABELS cli SOURCES progress_test.cpp LIBS keylight_common)
target_compile_definitions(cli_progress PRIVATE KEYLIGHT_BINARY="$<TARGET_FILE:keylight>")
add_dependencies(cli_progress keylight)

# The memory plan of `keylight render` under a cap (issue 13): --storage auto, the errors.
keylight_add_test(NAME cli_memory_plan LABELS cli SOURCES memory_plan_test.cpp LIBS keylight_common)
target_compile_definitions(cli_memory_plan PRIVATE KEYLIGHT_BINARY="$<TARGET_FILE:keylight>")
add_dependencies(cli_memory_plan keylight)

# The integration names (issue 12): split-box accepted as split in the parser, saved views and
# `keylight render`.
keylight_add_test(NAME cli_integration_names LABELS cli SOURCES integration_names_test.cpp
  LIBS keylight_common nlohmann_json::nlohmann_json)
target_compile_definitions(cli_integration_names PRIVATE KEYLIGHT_BINARY="$<TARGET_FILE:keylight>")
add_dependencies(cli_integration_names keylight)
