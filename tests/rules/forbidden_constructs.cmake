# The core (include/beeline, except the desktop helpers io/ and sim/) uses no
# heap, no exceptions, no RTTI and no iostream. The test reads the source, so
# that a violation is caught even in a template nobody instantiates.
file(GLOB_RECURSE headers ${INCLUDE_DIR}/beeline/*.hpp)
list(FILTER headers EXCLUDE REGEX "/beeline/(io|sim)/")
set(patterns
  "[^a-z_]throw[^a-z_]" "[^a-z_]try[ {]" "[^a-z_]catch[ (]"
  "[^a-z_:.]new [A-Za-z_]" "[^a-z_]delete " "[^a-z_]delete *<lb><rb>" "[^a-z_]malloc *\\(" "[^a-z_]calloc *\\(" "[^a-z_]realloc *\\(" "[^a-z_]free *\\("
  "typeid" "dynamic_cast"
  "#include <(iostream|fstream|sstream|ostream|istream|vector|string|map|unordered_map|list|deque|memory|functional|thread|mutex|regex)>")
set(bad "")
foreach(h IN LISTS headers)
  # Read whole lines: ';' and brackets would otherwise split or join list items.
  file(READ ${h} content)
  string(REPLACE ";" "<semi>" content "${content}")
  string(REPLACE "[" "<lb>" content "${content}")
  string(REPLACE "]" "<rb>" content "${content}")
  string(REPLACE "\n" ";" lines "${content}")
  set(n 0)
  foreach(line IN LISTS lines)
    math(EXPR n "${n} + 1")
    # Comments may name what the code avoids.
    string(REGEX REPLACE "//.*$" "" code "${line}")
    if(code MATCHES "^[ ]*\\*")
      continue()
    endif()
    foreach(p IN LISTS patterns)
      if(" ${code}" MATCHES "${p}")
        string(APPEND bad "${h}:${n}: ${line}\n")
      endif()
    endforeach()
  endforeach()
endforeach()
if(bad)
  message(FATAL_ERROR "forbidden constructs in core headers:\n${bad}")
endif()
list(LENGTH headers count)
message(STATUS "${count} core headers free of heap, exceptions, RTTI and iostream")
