# Embeds OpenCL sources into a C++ file at build time (run with cmake -P).
# Inputs: OUTPUT (the .cpp to write), SOURCES (;-separated absolute paths).
set(body "// Generated from kernels/ by cmake/embed_kernels.cmake; do not edit.\n#include \"host/kernel_sources.h\"\n\nnamespace keylight {\n\nconst std::map<std::string, std::string>& embeddedKernelSources() {\n    static const std::map<std::string, std::string> sources = {\n")
foreach(src IN LISTS SOURCES)
  get_filename_component(name "${src}" NAME)
  file(READ "${src}" hex HEX)
  string(REGEX REPLACE "([0-9a-f][0-9a-f])" "'\\\\x\\1'," bytes "${hex}")
  string(APPEND body "        {\"${name}\", std::string({${bytes}})},\n")
endforeach()
string(APPEND body "    };\n    return sources;\n}\n\n} // namespace keylight\n")
file(WRITE "${OUTPUT}.tmp" "${body}")
execute_process(COMMAND ${CMAKE_COMMAND} -E copy_if_different "${OUTPUT}.tmp" "${OUTPUT}")
file(REMOVE "${OUTPUT}.tmp")
