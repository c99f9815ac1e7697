# The Python module rtmanip._core (nanobind), built from the repository's CMake tree with
# RTMANIP_BUILD_PYTHON=ON: by `pip install ./python` (scikit-build-core, which installs the
# module and python/rtmanip/ into the wheel) or in a normal build tree, where the package is
# assembled in <build>/python/rtmanip (the .py files copied beside the module) and, with the
# tests on, pytest runs python/tests against it (one ctest test, `python_pytest`).
#
# nanobind comes from the Python package index: `python -m nanobind --cmake_dir` of the
# interpreter found (Python_EXECUTABLE; the repository's .venv by default).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS "${PROJECT_SOURCE_DIR}/.venv/bin/python")
  set(Python_EXECUTABLE "${PROJECT_SOURCE_DIR}/.venv/bin/python" CACHE FILEPATH "Python with nanobind")
endif()
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                OUTPUT_VARIABLE nanobind_ROOT OUTPUT_STRIP_TRAILING_WHITESPACE
                RESULT_VARIABLE nanobind_found)
if(NOT nanobind_found EQUAL 0)
  message(FATAL_ERROR "RTMANIP_BUILD_PYTHON: ${Python_EXECUTABLE} has no nanobind "
                      "(pip install nanobind; scripts/deps.sh makes .venv with it)")
endif()
find_package(nanobind CONFIG REQUIRED)

nanobind_add_module(rtmanip_python NB_STATIC NOMINSIZE NB_DOMAIN rtmanip src/core.cpp)
set_target_properties(rtmanip_python PROPERTIES OUTPUT_NAME _core)
target_link_libraries(rtmanip_python PRIVATE rtmanip_entries)
# The runner's functions called from within the module bind to the module's own
# definitions, directly rather than through the PLT. (The runner's static libraries have
# default visibility, so the module exports their symbols as well as PyInit__core.)
target_link_options(rtmanip_python PRIVATE "LINKER:-Bsymbolic-functions")
rtmanip_set_warnings(rtmanip_python)
# nanobind's headers are not ours: no -Werror for what they trigger.
get_target_property(_nb_inc nanobind-static INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(rtmanip_python SYSTEM PRIVATE ${_nb_inc})

if(SKBUILD)
  install(TARGETS rtmanip_python LIBRARY DESTINATION rtmanip COMPONENT python)
else()
  # The package in the build tree: <build>/python/rtmanip/{_core*.so, *.py}.
  set(pkg_dir "${CMAKE_CURRENT_BINARY_DIR}/rtmanip")
  set_target_properties(rtmanip_python PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${pkg_dir}")
  file(GLOB pkg_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/rtmanip/*.py")
  set(pkg_copies "")
  foreach(src ${pkg_sources})
    get_filename_component(name ${src} NAME)
    add_custom_command(OUTPUT "${pkg_dir}/${name}"
                       COMMAND ${CMAKE_COMMAND} -E copy_if_different "${src}" "${pkg_dir}/${name}"
                       DEPENDS "${src}")
    list(APPEND pkg_copies "${pkg_dir}/${name}")
  endforeach()
  add_custom_target(rtmanip_python_package ALL DEPENDS ${pkg_copies})
  add_dependencies(rtmanip_python rtmanip_python_package)

  if(RTMANIP_BUILD_TESTS AND TARGET rtmanip)
    # pytest under the build's sanitizers: a module built with -fsanitize=address needs the
    # ASan runtime loaded first into the (uninstrumented) interpreter.
    # RTMANIP_PYTEST_UNDER_CTEST: a test that lacks what it needs fails instead of skipping
    # (python/tests/conftest.py).
    set(py_env "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}" "RTMANIP_CLI=$<TARGET_FILE:rtmanip>"
               "RTMANIP_SOURCE_DIR=${PROJECT_SOURCE_DIR}" "PYTHONDONTWRITEBYTECODE=1"
               "RTMANIP_PYTEST_UNDER_CTEST=1")
    if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=[^ ]*address")
      execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libclang_rt.asan-x86_64.so
                      OUTPUT_VARIABLE asan_rt OUTPUT_STRIP_TRAILING_WHITESPACE)
      list(APPEND py_env "LD_PRELOAD=${asan_rt}" "ASAN_OPTIONS=detect_leaks=0"
                         "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
    endif()
    add_test(NAME python_pytest
             COMMAND ${CMAKE_COMMAND} -E env ${py_env}
                     "${Python_EXECUTABLE}" -m pytest -q -p no:cacheprovider "${CMAKE_CURRENT_SOURCE_DIR}/tests")
    set_tests_properties(python_pytest PROPERTIES LABELS python TIMEOUT 600)
    add_dependencies(rtmanip_python rtmanip)
  endif()
endif()
