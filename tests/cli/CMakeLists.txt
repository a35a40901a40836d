# The keylight command on bad input (issue 6): every case must exit 1 (no crash, no hang) with a
# message naming the file or flag and what was expected, and write no output file. The inputs are
# generated at test time in the scratch folder.
keylight_add_test(NAME cli_bad_input LABELS cli
  SOURCES bad_input_test.cpp LIBS keylight_common ZLIB::ZLIB)
target_compile_definitions(cli_bad_input PRIVATE KEYLIGHT_BINARY="$<TARGET_FILE:keylight>")
add_dependencies(cli_bad_input keylight)
