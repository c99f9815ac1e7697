# The ctest test `format`: every C++ file of the tree laid out as .clang-format says.
#   cmake -DCLANG_FORMAT=<clang-format-14> -DSOURCE_DIR=<tree> -P check_format.cmake
# scripts/format.sh applies the layout to the same files.
if(NOT CLANG_FORMAT OR NOT EXISTS "${CLANG_FORMAT}")
  message(FATAL_ERROR "format: needs clang-format-14 (Debian package clang-format-14; "
                      "scripts/deps.sh installs it), found: '${CLANG_FORMAT}'")
endif()
set(dirs include src apps tests bench python/src)
set(patterns "")
foreach(d ${dirs})
  list(APPEND patterns ${SOURCE_DIR}/${d}/*.cpp ${SOURCE_DIR}/${d}/*.hpp ${SOURCE_DIR}/${d}/*.h)
endforeach()
file(GLOB_RECURSE files RELATIVE ${SOURCE_DIR} ${patterns})
list(LENGTH files n)
if(n EQUAL 0)
  message(FATAL_ERROR "format: no C++ files found under ${SOURCE_DIR}")
endif()
execute_process(COMMAND ${CLANG_FORMAT} --dry-run --Werror ${files}
                WORKING_DIRECTORY ${SOURCE_DIR} RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_VARIABLE out)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${err}${out}\nformat: files above are not laid out as .clang-format says; "
                      "scripts/format.sh rewrites them.")
endif()
message(STATUS "format: ${n} files as .clang-format says")
