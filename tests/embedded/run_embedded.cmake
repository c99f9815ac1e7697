# The Cortex-M4F build check, run by ctest (embedded_cortex_m4) as
#   cmake -DSOURCE_DIR=<repo> -DEIGEN_INCLUDE_DIR=<dir> -DWORK_DIR=<dir> -P run_embedded.cmake
# 1. compiles one object per controller, per simulated plant, the C API (src/c) and a C
#    caller of it, the start-up code and main() with arm-none-eabi-g++/gcc;
# 2. links an image for a 1 MiB flash / 128 KiB RAM part with --gc-sections, every heap entry
#    point wrapped (--wrap=malloc, ...: a reference to one becomes an undefined __wrap_ symbol,
#    so the link itself fails if anything needs the heap);
# 3. checks with arm-none-eabi-nm that the image defines no heap function, operator new or
#    delete, no double-precision soft-float helper and no static constructor, and that a
#    probe object calling malloc and operator new does fail to link (the guard works);
# 4. prints the .text/.data/.bss table of every object and of the image (also written to
#    WORK_DIR/size_table.md).
cmake_minimum_required(VERSION 3.25)

set(debian_packages
    "gcc-arm-none-eabi binutils-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib")
foreach(var SOURCE_DIR EIGEN_INCLUDE_DIR WORK_DIR)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "run_embedded.cmake: -D${var}=... is required")
  endif()
endforeach()

foreach(tool g++ gcc nm size)
  string(TOUPPER "${tool}" var)
  string(REPLACE "+" "X" var "${var}")
  find_program(ARM_${var} arm-none-eabi-${tool})
  if(NOT ARM_${var})
    message(FATAL_ERROR "arm-none-eabi-${tool} not found. Install the Debian packages: "
                        "apt-get install ${debian_packages}")
  endif()
endforeach()

file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})

set(here ${SOURCE_DIR}/tests/embedded)
set(cpu_flags -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard)
set(common_flags ${cpu_flags} -O2 -ffunction-sections -fdata-sections -DNDEBUG)
set(cxx_flags -std=c++20 ${common_flags} -fno-exceptions -fno-rtti -DEIGEN_NO_MALLOC)
# The project's warnings; -Wdouble-promotion matters most here: the FPU is single precision
# and any double arithmetic becomes a software library call.
set(warnings -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
    -Wdouble-promotion -Werror)
set(includes -I${SOURCE_DIR}/include -isystem ${EIGEN_INCLUDE_DIR})

# name | source | language | linked into the image | what it is
set(units
    "modified_pid|${here}/mcu_modified_pid.cpp|CXX|yes|controller: ModifiedPid<float>"
    "bilateral_pd|${here}/mcu_bilateral_pd.cpp|CXX|yes|controller: BilateralPd<float>"
    "feedback_linearization|${here}/mcu_feedback_linearization.cpp|CXX|yes|controller: FeedbackLinearizationController<ArmatureArmDynamics<float>> + BlendedRampTrajectory"
    "near_min_time|${here}/mcu_near_min_time.cpp|CXX|yes|controller: NearMinTimeController<float, 3> (precomputed design)"
    "pd|${here}/mcu_pd.cpp|CXX|yes|controller: PdController<float, 1>"
    "rtmanip_c|${SOURCE_DIR}/src/c/rtmanip_c.cpp|CXX|yes|C API: ModifiedPid + BilateralPd, double and float"
    "c_api_caller|${here}/mcu_c_api.c|C|yes|C11 caller of the C API (float)"
    "flexible_link|${here}/mcu_flexible_link.cpp|CXX|yes|plant: FlexibleLink<2, float> + RK4"
    "master_slave|${here}/mcu_master_slave.cpp|CXX|yes|plant: TendonMasterSlave<float> + RK4"
    "armature_arm|${here}/mcu_armature_arm.cpp|CXX|yes|plant: ArmatureArm<float> + RK4"
    "dh_arm|${here}/mcu_dh_arm.cpp|CXX|yes|plant: DhArm<3, float> + RK4"
    "near_min_time_design|${here}/mcu_near_min_time_design.cpp|CXX|no|design_near_min_time<DhArm<3, float>> (size only)"
    "startup|${here}/mcu_startup.c|C|yes|vector table, reset handler"
    "main|${here}/mcu_main.cpp|CXX|yes|main(): a few samples of every loop")

function(run_or_fail what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    list(JOIN ARGN " " cmd)
    message(FATAL_ERROR "${what} failed (${rc}):\n${cmd}\n${out}${err}\n"
                        "(the toolchain comes from the Debian packages ${debian_packages})")
  endif()
endfunction()

set(image_objects "")
set(all_objects "")
foreach(unit ${units})
  string(REPLACE "|" ";" fields "${unit}")
  list(GET fields 0 name)
  list(GET fields 1 src)
  list(GET fields 2 lang)
  list(GET fields 3 linked)
  set(obj ${WORK_DIR}/${name}.o)
  if(lang STREQUAL "C")
    run_or_fail("compiling ${name}" ${ARM_GCC} -std=c11 ${common_flags} ${warnings} ${includes}
                -c ${src} -o ${obj})
  else()
    run_or_fail("compiling ${name}" ${ARM_GXX} ${cxx_flags} ${warnings} ${includes}
                -c ${src} -o ${obj})
  endif()
  list(APPEND all_objects ${obj})
  if(linked STREQUAL "yes")
    list(APPEND image_objects ${obj})
  endif()
endforeach()

# Heap entry points of newlib(-nano) and libstdc++ (32-bit: size_t is unsigned int, 'j').
set(heap_symbols malloc free calloc realloc reallocf memalign valloc pvalloc aligned_alloc
    posix_memalign _malloc_r _free_r _calloc_r _realloc_r _memalign_r _sbrk _sbrk_r sbrk
    _Znwj _Znaj _ZnwjRKSt9nothrow_t _ZnajRKSt9nothrow_t _ZnwjSt11align_val_t
    _ZnajSt11align_val_t _ZnwjSt11align_val_tRKSt9nothrow_t _ZnajSt11align_val_tRKSt9nothrow_t
    _ZdlPv _ZdaPv _ZdlPvj _ZdaPvj _ZdlPvSt11align_val_t _ZdaPvSt11align_val_t
    _ZdlPvjSt11align_val_t _ZdaPvjSt11align_val_t _ZdlPvRKSt9nothrow_t _ZdaPvRKSt9nothrow_t)
set(wrap_flags "")
foreach(s ${heap_symbols})
  list(APPEND wrap_flags -Wl,--wrap=${s})
endforeach()
set(link_flags ${cpu_flags} -O2 -nostartfiles --specs=nano.specs --specs=nosys.specs
    -T ${here}/cortex_m4.ld -Wl,--gc-sections ${wrap_flags})

set(elf ${WORK_DIR}/rtmanip_cortex_m4.elf)
run_or_fail("linking the image (a __wrap_<symbol> error means that symbol needs the heap)"
            ${ARM_GXX} ${link_flags} -Wl,-Map=${WORK_DIR}/rtmanip_cortex_m4.map ${image_objects}
            -o ${elf})

# The image must define no heap function and have no static constructors.
execute_process(COMMAND ${ARM_NM} ${elf} OUTPUT_VARIABLE nm_out RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "arm-none-eabi-nm failed on ${elf}")
endif()
string(REPLACE "\n" ";" nm_lines "${nm_out}")
set(found "")
foreach(line ${nm_lines})
  if(line MATCHES "^[0-9a-fA-F ]+ [A-Za-z] (.+)$")
    set(sym ${CMAKE_MATCH_1})
    if(sym IN_LIST heap_symbols OR sym MATCHES "^__wrap_" OR sym MATCHES "^_Zn[wa]"
       OR sym MATCHES "^_Zd[la]")
      list(APPEND found ${sym})
    endif()
  endif()
endforeach()
if(found)
  message(FATAL_ERROR "the image contains heap symbols: ${found}")
endif()
if(nm_out MATCHES "__init_array_start" AND nm_out MATCHES "__init_array_end")
  string(REGEX MATCH "([0-9a-fA-F]+) [A-Za-z] __init_array_start" _ "${nm_out}")
  set(ia_start ${CMAKE_MATCH_1})
  string(REGEX MATCH "([0-9a-fA-F]+) [A-Za-z] __init_array_end" _ "${nm_out}")
  if(NOT ia_start STREQUAL CMAKE_MATCH_1)
    message(FATAL_ERROR "the image has static constructors (.init_array is not empty): "
                        "state must be constructed explicitly at start-up")
  endif()
endif()
# The image is float only: no double-precision soft-float helper (__aeabi_dadd, __aeabi_f2d,
# ...) may be linked, since the FPU is single precision and such a call costs ~100 cycles.
string(REGEX MATCHALL "[ \n]__aeabi_(d[a-z0-9]+|[fiul]+2d)[\n]" soft_double "${nm_out}")
if(soft_double)
  string(REGEX REPLACE "[ \n]" "" soft_double "${soft_double}")
  message(FATAL_ERROR "the float image uses double arithmetic (software): ${soft_double}; "
                      "see the map file ${WORK_DIR}/rtmanip_cortex_m4.map for the caller")
endif()
message(STATUS "no double-precision arithmetic in the image (no __aeabi_d* helper)")
list(LENGTH heap_symbols n_heap)
message(STATUS "none of ${n_heap} heap symbols (malloc, free, _sbrk, operator new/delete, ...) "
               "and no static constructor in the image")

# Negative control: the same link with an object that calls malloc and operator new fails.
file(WRITE ${WORK_DIR}/heap_probe.cpp
     "#include <cstdlib>\nint* volatile kept_p;\nvoid* volatile kept_q;\n"
     "int main() { kept_p = new int(1); kept_q = std::malloc(8); return 0; }\n")
run_or_fail("compiling the heap probe" ${ARM_GXX} ${cxx_flags} -c ${WORK_DIR}/heap_probe.cpp
            -o ${WORK_DIR}/heap_probe.o)
execute_process(COMMAND ${ARM_GXX} ${link_flags} ${WORK_DIR}/startup.o ${WORK_DIR}/heap_probe.o
                        -o ${WORK_DIR}/heap_probe.elf
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0 OR NOT err MATCHES "__wrap_malloc" OR NOT err MATCHES "__wrap__Znwj")
  message(FATAL_ERROR "the heap guard does not work: a probe calling malloc and operator new "
                      "linked (or failed for another reason):\n${out}${err}")
endif()
message(STATUS "heap guard works: a probe calling malloc and operator new fails to link")

# Size table (Berkeley format of arm-none-eabi-size).
function(sizes file out_text out_data out_bss)
  execute_process(COMMAND ${ARM_SIZE} -B ${file} OUTPUT_VARIABLE s RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "arm-none-eabi-size failed on ${file}")
  endif()
  string(REGEX MATCH "\n[ \t]*([0-9]+)[ \t]+([0-9]+)[ \t]+([0-9]+)" _ "${s}")
  set(${out_text} ${CMAKE_MATCH_1} PARENT_SCOPE)
  set(${out_data} ${CMAKE_MATCH_2} PARENT_SCOPE)
  set(${out_bss} ${CMAKE_MATCH_3} PARENT_SCOPE)
endfunction()

set(table "| object | .text | .data | .bss | in image | contents |\n|---|---:|---:|---:|---|---|\n")
foreach(unit ${units})
  string(REPLACE "|" ";" fields "${unit}")
  list(GET fields 0 name)
  list(GET fields 3 linked)
  list(GET fields 4 what)
  sizes(${WORK_DIR}/${name}.o t d b)
  string(APPEND table "| ${name}.o | ${t} | ${d} | ${b} | ${linked} | ${what} |\n")
endforeach()
sizes(${elf} t d b)
string(APPEND table "| **rtmanip_cortex_m4.elf** | ${t} | ${d} | ${b} | | linked image, --gc-sections (libc/libm/libgcc included; .bss includes the 8 KiB stack reservation) |\n")
file(WRITE ${WORK_DIR}/size_table.md "${table}")
message("\nCortex-M4F sizes in bytes (arm-none-eabi-size -B; object sizes before --gc-sections):\n\n${table}")
