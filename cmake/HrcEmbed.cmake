# Script mode: cmake -DOUT=<file.cpp> -DFILES=<a;b> -P HrcEmbed.cmake
# FILES is '|'-separated. Writes embedded_profiles(): "<file stem>" -> file contents, as raw string literals.
set(body "// Generated at build time by cmake/HrcEmbed.cmake from deploy/dds/*.xml. Do not edit.\n#include <map>\n#include <string>\nnamespace hrc::comm::detail {\nconst std::map<std::string, std::string>& embedded_profiles() {\n  static const std::map<std::string, std::string> m{\n")
string(REPLACE "|" ";" FILES "${FILES}")
foreach(f IN LISTS FILES)
  get_filename_component(stem ${f} NAME_WE)
  file(READ ${f} content)
  string(APPEND body "    {\"${stem}\", R\"hrcxml(${content})hrcxml\"},\n")
endforeach()
string(APPEND body "  };\n  return m;\n}\n}  // namespace hrc::comm::detail\n")
file(WRITE ${OUT}.tmp "${body}")
file(COPY_FILE ${OUT}.tmp ${OUT} ONLY_IF_DIFFERENT)
