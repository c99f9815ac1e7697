# Google Benchmark programs (not part of ctest). Each bench/bench_*.cpp is one program.
#
# Every program links the global allocation counter of tests/support/alloc_counter.cpp (a
# replacement of operator new; it needs only Eigen) and tests/support/malloc_counter.cpp so
# that the per-call benchmarks (bench/support/per_call.hpp) report allocations per call.
# tests/support/malloc_counter.cpp counts the C allocation calls (Eigen's allocator uses
# std::malloc, not operator new) through the GNU linker's --wrap.
add_library(rtmanip_bench_support OBJECT ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cpp
  ${PROJECT_SOURCE_DIR}/tests/support/malloc_counter.cpp)
target_link_options(rtmanip_bench_support PUBLIC
  "LINKER:--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=aligned_alloc"
  "LINKER:--wrap=posix_memalign,--wrap=memalign")
target_link_libraries(rtmanip_bench_support PUBLIC rtmanip_core)
target_include_directories(rtmanip_bench_support PUBLIC
  ${PROJECT_SOURCE_DIR}/tests/support ${CMAKE_CURRENT_SOURCE_DIR})
# Eigen asserts (in builds with assertions) if it allocates while allocations are forbidden.
target_compile_definitions(rtmanip_bench_support PUBLIC EIGEN_RUNTIME_NO_MALLOC)

file(GLOB RTMANIP_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${RTMANIP_BENCH_SOURCES})
  get_filename_component(stem ${src} NAME_WE)
  # A program that includes the compiled part (rtmanip/io/, rtmanip/solvers/: CVODE, the
  # flexible link's modes, the URDF loader) needs rtmanip_io and rtmanip_solvers; without
  # them, it is left out and configure says so.
  file(STRINGS ${src} uses_compiled REGEX "#include \"rtmanip/(io|solvers)/")
  if(uses_compiled AND NOT TARGET rtmanip_solvers)
    message(STATUS "rtmanip: ${stem} left out: it needs rtmanip::io and rtmanip::solvers (RTMANIP_BUILD_IO_SOLVERS=ON)")
    continue()
  endif()
  add_executable(${stem} ${src})
  target_compile_definitions(${stem} PRIVATE RTMANIP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(${stem} PRIVATE rtmanip_bench_support rtmanip_core benchmark::benchmark)
  if(TARGET rtmanip_solvers)
    target_link_libraries(${stem} PRIVATE rtmanip_io rtmanip_solvers)
  endif()
  rtmanip_set_warnings(${stem})
endforeach()

# The rtmanip side of the peer comparison (bench/peers/run.sh): prints JSON timings.
if(TARGET rtmanip_solvers)
  add_executable(bench_peers_rtmanip ${CMAKE_CURRENT_SOURCE_DIR}/peers/bench_peers_rtmanip.cpp)
  target_link_libraries(bench_peers_rtmanip PRIVATE rtmanip_core rtmanip_io rtmanip_solvers)
  target_compile_definitions(bench_peers_rtmanip PRIVATE RTMANIP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  rtmanip_set_warnings(bench_peers_rtmanip)
endif()

# Inverse kinematics against KDL's ChainIkSolverPos_LMA, and the task-space laws against the
# same laws on KDL's solvers (bench/peers/run.sh), where Debian's liborocos-kdl-dev is
# installed (it is not part of the test toolchain).
find_package(orocos_kdl CONFIG QUIET)
if(TARGET rtmanip_solvers AND orocos_kdl_FOUND)
  add_executable(kdl_ik ${CMAKE_CURRENT_SOURCE_DIR}/peers/kdl_ik.cpp)
  target_include_directories(kdl_ik SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
  target_link_libraries(kdl_ik PRIVATE rtmanip_core rtmanip_io ${orocos_kdl_LIBRARIES})
  target_compile_definitions(kdl_ik PRIVATE RTMANIP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  rtmanip_set_warnings(kdl_ik)
  # The task-space laws (Cartesian impedance, operational space) against the same laws
  # computed with KDL's solvers, and the Panda's closed-loop sample in contact.
  add_executable(kdl_task_space ${CMAKE_CURRENT_SOURCE_DIR}/peers/kdl_task_space.cpp)
  target_include_directories(kdl_task_space SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
  target_link_libraries(kdl_task_space PRIVATE rtmanip_core rtmanip_io ${orocos_kdl_LIBRARIES})
  target_compile_definitions(kdl_task_space PRIVATE RTMANIP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  rtmanip_set_warnings(kdl_task_space)
else()
  message(STATUS "rtmanip: kdl_ik and kdl_task_space (the KDL peers) left out: they need liborocos-kdl-dev")
endif()

# The periodic real-time loop on this host (bench/rt_latency.sh): latency and step-time
# percentiles at 1 ms, with and without SCHED_FIFO, idle and under load.
if(TARGET rtmanip_rt AND TARGET rtmanip_solvers)
  add_executable(rt_latency ${CMAKE_CURRENT_SOURCE_DIR}/rt_latency.cpp)
  target_link_libraries(rt_latency PRIVATE rtmanip_rt rtmanip_io rtmanip_solvers)
  rtmanip_set_warnings(rt_latency)
endif()
