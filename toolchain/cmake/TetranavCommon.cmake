# Flags and helpers shared by every tetranav target.
# Eigen is header-only: use the Debian copy directly (works for host and the cross build alike).
find_path(TETRANAV_EIGEN_DIR Eigen/Core PATHS /usr/include/eigen3 NO_CMAKE_FIND_ROOT_PATH REQUIRED)

set(TETRANAV_IS_TARGET OFF)
if(NOT TETRANAV_PLATFORM STREQUAL "host")
  set(TETRANAV_IS_TARGET ON)
endif()

# Link-time optimisation of the target images (ON in the stm32f405 and qemu presets; docs/performance.md,
# "Board flash: link-time optimisation by default"): about 14 KB less board flash. GCC keeps each function's -O
# level through the link; toolchain/check_size_optimized.py reads the linked images then (an out-of-line copy
# takes the level of the copy the linker keeps, so a header function both -Os and -O2 files call is always
# inlined). The per-module size table (toolchain/map_sizes.py) needs it OFF: with it the map's input sections
# are the link's partitions.
option(TETRANAV_LTO "Link-time optimisation of the target images" OFF)
if(TETRANAV_LTO AND TETRANAV_IS_TARGET)
  set(CMAKE_INTERPROCEDURAL_OPTIMIZATION ON)
endif()

# Interface target every tetranav library and executable links: Eigen, language level, target flags. It gives
# no include root: each library publishes its own (tn_include_root below).
add_library(tn_common INTERFACE)
target_include_directories(tn_common SYSTEM INTERFACE ${TETRANAV_EIGEN_DIR})
target_compile_features(tn_common INTERFACE cxx_std_17)
target_compile_definitions(tn_common INTERFACE EIGEN_MPL2_ONLY)
if(TETRANAV_IS_TARGET)
  # No heap in Eigen on target; no exceptions, no RTTI (docs/architecture.md).
  target_compile_definitions(tn_common INTERFACE EIGEN_NO_MALLOC EIGEN_NO_IO TETRANAV_TARGET=1)
  target_compile_options(tn_common INTERFACE $<$<COMPILE_LANGUAGE:CXX>:-fno-exceptions -fno-rtti -fno-threadsafe-statics>)
  # Nothing on target reads errno, so sqrtf is the FPU's vsqrt alone: without this flag every call site also
  # carries a branch to libm's sqrtf (for errno on a negative argument, same NaN result), ~1 KB of flash.
  target_compile_options(tn_common INTERFACE -fno-math-errno)
endif()

# Strict warnings for project code (not for tests, whose gtest macros trip -Wconversion).
add_library(tn_warnings INTERFACE)
target_compile_options(tn_warnings INTERFACE
  -Wall -Wextra -Wshadow -Wconversion -Wdouble-promotion -Wimplicit-fallthrough
  $<$<BOOL:${TETRANAV_WERROR}>:-Werror>)

add_library(tn_test_warnings INTERFACE)
target_compile_options(tn_test_warnings INTERFACE -Wall -Wextra -Wshadow $<$<BOOL:${TETRANAV_WERROR}>:-Werror>)

# Precompiled headers on the host (docs/performance.md, "The test command's time: where it goes"): parsing Eigen
# and the standard headers is a large part of each host compile. Off by default under a compiler cache (ccache
# does not cache compiles that use a precompiled header unless its sloppiness allows it). The target presets
# have none: their -Os files (tn_size_optimized) define __OPTIMIZE_SIZE__, which GCC checks against the header.
set(tn_pch_default ON)
if(CMAKE_CXX_COMPILER_LAUNCHER MATCHES "ccache")
  set(tn_pch_default OFF)
endif()
option(TETRANAV_LIB_PCH "Precompiled header (Eigen, std) for the host libraries and tools" ${tn_pch_default})

# One header for every host library and tool (tn_reuse_lib_pch below), built once by tn_lib_pch with their flags
# (tn_common, tn_warnings and nothing else: GCC refuses a header whose command-line macros differ from the user's,
# and CMake's -Winvalid-pch with -Werror makes a refused header a build error, not a silent slowdown).
if(TETRANAV_LIB_PCH AND NOT TETRANAV_IS_TARGET)
  file(CONFIGURE OUTPUT ${CMAKE_BINARY_DIR}/tn_lib_pch.cpp CONTENT "// The donor of the host libraries' precompiled header.\n")
  add_library(tn_lib_pch OBJECT ${CMAKE_BINARY_DIR}/tn_lib_pch.cpp)
  target_link_libraries(tn_lib_pch PRIVATE tn_common tn_warnings)
  target_precompile_headers(tn_lib_pch PRIVATE
    <Eigen/Dense> <algorithm> <array> <cmath> <cstddef> <cstdint> <cstdio> <cstdlib> <cstring> <limits> <string>
    <vector>)
endif()

# tn_reuse_lib_pch(target...): these host targets use tn_lib_pch's header (nothing on the target presets).
function(tn_reuse_lib_pch)
  if(NOT TARGET tn_lib_pch)
    return()
  endif()
  foreach(t ${ARGN})
    target_precompile_headers(${t} REUSE_FROM tn_lib_pch)
  endforeach()
endfunction()

# tn_include_root(target folder): publish <source>/<folder> to target and to whatever links it, under its
# usual spelling (#include "<folder>/x.hpp"), and nothing else of the tree. The root is a directory of the build
# tree, build/<preset>/include/<target>/, holding one symlink <folder> -> <source>/<folder>; a target sees only
# its own root and its dependencies' roots, so math/ cannot reach firmware/ by accident (docs/architecture.md
# "Dependencies"; toolchain/check_layering.py checks the finer rules on the include graph).
function(tn_include_root target folder)
  set(root ${CMAKE_BINARY_DIR}/include/${target})
  get_filename_component(parent ${root}/${folder} DIRECTORY)
  file(MAKE_DIRECTORY ${parent})
  if(NOT IS_SYMLINK ${root}/${folder})
    file(CREATE_LINK ${CMAKE_SOURCE_DIR}/${folder} ${root}/${folder} SYMBOLIC)
  endif()
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "INTERFACE_LIBRARY")
    target_include_directories(${target} INTERFACE ${root})
  elseif(type STREQUAL "EXECUTABLE")
    target_include_directories(${target} PRIVATE ${root})
  else()
    target_include_directories(${target} PUBLIC ${root})
  endif()
endfunction()

# tn_add_pure_library(name dir [SOURCES file...] [DEPS lib...]): a library of the listed sources (relative to
# dir), whose include root publishes dir. Without SOURCES (math/ins/, still in flux) every *.cpp in dir and one
# level below is taken.
function(tn_add_pure_library name dir)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  if(ARG_SOURCES)
    list(TRANSFORM ARG_SOURCES PREPEND ${dir}/ OUTPUT_VARIABLE srcs)
  else()
    file(GLOB srcs CONFIGURE_DEPENDS ${dir}/*.cpp ${dir}/*/*.cpp)
  endif()
  if(srcs)
    add_library(${name} STATIC ${srcs})
    target_link_libraries(${name} PUBLIC tn_common ${ARG_DEPS} PRIVATE tn_warnings)
  else()
    add_library(${name} INTERFACE)
    target_link_libraries(${name} INTERFACE tn_common ${ARG_DEPS})
  endif()
  file(RELATIVE_PATH folder ${CMAKE_SOURCE_DIR} ${dir})
  tn_include_root(${name} ${folder})
endfunction()

# tn_size_optimized(target file...): on the target presets, compile these sources of `target` (relative to the
# calling CMakeLists.txt, or absolute) with -Os instead of the preset's -O2; the host keeps -O2. For code off the 200 Hz path
# only (console, commands, settings, telemetry sentences, the slower sensors' drivers and models): the board's
# flash is the limit there, not the instruction count (docs/performance.md, "Flash and RAM by module"). Out-of-line
# template instances are emitted once per object and the linker keeps one, so a header template that the 200 Hz
# path calls must not be instantiated first in one of these files (the size table's symbol check).
function(tn_size_optimized target)
  if(NOT TETRANAV_IS_TARGET)
    return()
  endif()
  set(files "")
  foreach(f ${ARGN})
    get_filename_component(abs ${f} ABSOLUTE BASE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
    list(APPEND files ${abs})
  endforeach()
  set_source_files_properties(${files} TARGET_DIRECTORY ${target} PROPERTIES COMPILE_OPTIONS -Os)
endfunction()
