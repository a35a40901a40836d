# Embeds one data file into a C++ function returning its bytes, at build time (run with cmake -P).
# Inputs: INPUT (the file), OUTPUT (the .cpp to write), FUNCTION (the name, in namespace keylight).
file(READ "${INPUT}" hex HEX)
string(LENGTH "${hex}" hex_length)
math(EXPR size "${hex_length} / 2")
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," bytes "${hex}")
get_filename_component(name "${INPUT}" NAME)
file(WRITE "${OUTPUT}.tmp"
  "// Generated from ${name} by cmake/embed_file.cmake; do not edit.\n"
  "#include <string_view>\n\nnamespace keylight {\n\nnamespace {\n"
  "const unsigned char kBytes[] = {${bytes}};\n}\n\n"
  "std::string_view ${FUNCTION}() {\n"
  "    return {reinterpret_cast<const char*>(kBytes), ${size}};\n}\n\n} // namespace keylight\n")
execute_process(COMMAND ${CMAKE_COMMAND} -E copy_if_different "${OUTPUT}.tmp" "${OUTPUT}")
file(REMOVE "${OUTPUT}.tmp")
