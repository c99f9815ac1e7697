# The ctest test `layering`: includes run one way (docs/design.md).
#   cmake -DSOURCE_DIR=<tree> -P check_layering.cmake
# - the header-only library (include/rtmanip/) includes nothing of src/ or apps/;
# - the runner library (src/runner/) names no entry, experiment or design command;
# - the entries and experiments do not include the command line (apps/);
# - nothing of the project includes the deprecated forwarding headers rtmanip/reference/.
# Each rule lists the folder, the include prefixes it must not use and why.
set(rules
  "include/rtmanip|runner/,entries/,experiments/,design/|the header-only library depends on nothing compiled"
  "src/runner|entries/,experiments/,design/|the runner names no entry"
  "src/entries|experiments/,design/tune|an entry does not include an experiment or the tune command"
  "include/rtmanip/core|rtmanip/io/,rtmanip/solvers/|the header-only core does not depend on the compiled libraries"
  "include/rtmanip/models|rtmanip/io/,rtmanip/solvers/|the header-only models do not depend on the compiled libraries"
  "include/rtmanip/control|rtmanip/io/,rtmanip/solvers/|the header-only controllers do not depend on the compiled libraries"
  "include/rtmanip/analysis|rtmanip/io/,rtmanip/solvers/|the header-only analysis does not depend on the compiled libraries"
  "src|rtmanip/reference/|rtmanip/reference/ holds the deprecated forwarding headers of io/ and solvers/"
  "apps|rtmanip/reference/|rtmanip/reference/ holds the deprecated forwarding headers of io/ and solvers/"
  "python|rtmanip/reference/|rtmanip/reference/ holds the deprecated forwarding headers of io/ and solvers/"
  "tests|rtmanip/reference/|rtmanip/reference/ holds the deprecated forwarding headers of io/ and solvers/"
  "bench|rtmanip/reference/|rtmanip/reference/ holds the deprecated forwarding headers of io/ and solvers/"
)
set(bad "")
set(checked 0)
foreach(rule ${rules})
  string(REPLACE "|" ";" parts "${rule}")
  list(GET parts 0 dir)
  list(GET parts 1 prefixes)
  list(GET parts 2 why)
  string(REPLACE "," "|" alternatives "${prefixes}")
  file(GLOB_RECURSE files ${SOURCE_DIR}/${dir}/*.hpp ${SOURCE_DIR}/${dir}/*.cpp ${SOURCE_DIR}/${dir}/*.h)
  foreach(f ${files})
    math(EXPR checked "${checked} + 1")
    file(STRINGS ${f} lines REGEX "^#include \"(${alternatives})")
    foreach(l ${lines})
      file(RELATIVE_PATH rel ${SOURCE_DIR} ${f})
      string(APPEND bad "  ${rel}: ${l} (${why})\n")
    endforeach()
  endforeach()
endforeach()
if(checked EQUAL 0)
  message(FATAL_ERROR "layering: no files found under ${SOURCE_DIR}")
endif()
if(bad)
  message(FATAL_ERROR "layering: includes against the layers of docs/design.md:\n${bad}")
endif()
message(STATUS "layering: ${checked} files include one way")
