# Copies the public headers into OUTPUT_DIR/keylight/ (run with cmake -P at build time), with
# the project's own includes ("common/params.h") spelled as installed ("keylight/common/
# params.h"), so that an installed header needs only PREFIX/include on the include path and
# names nothing a consumer's own "common/" could shadow.
# Inputs: SOURCE_DIR, OUTPUT_DIR, HEADERS (;-separated paths relative to SOURCE_DIR; those under
# include/keylight/ go to keylight/ itself).
foreach(header IN LISTS HEADERS)
  file(READ "${SOURCE_DIR}/${header}" text)
  string(REGEX REPLACE "#include \"(common|host|compare|reference|kernels)/" "#include \"keylight/\\1/"
    text "${text}")
  string(REGEX REPLACE "^include/keylight/" "" target "${header}")
  file(WRITE "${OUTPUT_DIR}/keylight/${target}.tmp" "${text}")
  execute_process(COMMAND ${CMAKE_COMMAND} -E copy_if_different "${OUTPUT_DIR}/keylight/${target}.tmp"
    "${OUTPUT_DIR}/keylight/${target}")
  file(REMOVE "${OUTPUT_DIR}/keylight/${target}.tmp")
endforeach()
