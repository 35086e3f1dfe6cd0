cmake_minimum_required(VERSION 3.18)
project(kartopt VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

option(KO_WERROR "Treat warnings as errors" OFF)
option(KO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(KO_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; ASan and UBSan)" OFF)

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# Debug (and the sanitizer build) optimises like Release so that GCC's
# flow-based warnings (maybe-uninitialized, format-truncation), which CI
# treats as errors, show in every build.
set(CMAKE_C_FLAGS_DEBUG "-g -O2 -fno-omit-frame-pointer")

# Same results across machines: no fused multiply-add contraction.
add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -ffp-contract=off)
if(KO_WERROR)
  add_compile_options(-Werror)
endif()
if(KO_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(KO_FUZZ)
  # The library is instrumented for coverage (fuzzer-no-link) and checked by
  # ASan and UBSan; the targets add libFuzzer's main (tests/fuzz).
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "KO_FUZZ needs clang (CC=clang): libFuzzer is part of clang")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined
                      -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
add_compile_definitions(_XOPEN_SOURCE=700)

# --- dependencies, the Debian way -------------------------------------------
find_package(NLopt REQUIRED CONFIG)
find_package(CHOLMOD REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OPENBLAS REQUIRED IMPORTED_TARGET openblas)
pkg_check_modules(LAPACKE REQUIRED IMPORTED_TARGET lapacke)
pkg_check_modules(ARPACK REQUIRED IMPORTED_TARGET arpack)
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)
pkg_check_modules(FYAML REQUIRED IMPORTED_TARGET libfyaml)
pkg_check_modules(JANSSON REQUIRED IMPORTED_TARGET jansson)
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)
pkg_check_modules(GSL REQUIRED IMPORTED_TARGET gsl)
find_package(Threads REQUIRED)

# --- the library: every module but the CLI ----------------------------------
# Sources are globbed per module so that a new file in a module needs no edit here.
set(KO_MODULES core fem vehicle optim io kart)
set(KO_LIB_SOURCES "")
foreach(m IN LISTS KO_MODULES)
  file(GLOB m_src CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/${m}/*.c")
  list(APPEND KO_LIB_SOURCES ${m_src})
endforeach()
# src/*/*_module.c are shared modules opened on first use (core.h,
# ko_module_symbol), not part of the library: see below.
list(FILTER KO_LIB_SOURCES EXCLUDE REGEX "_module\\.c$")
add_library(kartopt_lib STATIC ${KO_LIB_SOURCES})
target_include_directories(kartopt_lib PUBLIC
  "${CMAKE_CURRENT_SOURCE_DIR}/src" "${CMAKE_CURRENT_BINARY_DIR}/generated")
set(KO_LIB_DEPS NLopt::nlopt CHOLMOD::CHOLMOD PkgConfig::LAPACKE PkgConfig::OPENBLAS
  PkgConfig::ARPACK PkgConfig::SQLITE3 PkgConfig::FYAML PkgConfig::JANSSON
  PkgConfig::GSL)

# --- libraries from their static archives: a shorter start-up --------------
# Each shared library costs every process its mapping and its symbol
# relocations before main (docs/architecture.md, "Start-up").  The archives
# that Debian's -dev packages ship (CHOLMOD and its orderings, LAPACKE,
# ARPACK, SQLite, GSL, libfyaml, Jansson) are linked instead: the same code,
# and their BLAS and LAPACK calls go to OpenBLAS as before (OpenBLAS preceded
# the reference liblapack/libblas in the search order).  The program also
# takes OpenBLAS from its archive (below).  NLopt (no archive), METIS,
# gfortran and libgomp stay shared.  Off, or in the sanitizer and fuzzing
# builds, every library is shared.
option(KO_STATIC_LIBS "Link the leaf libraries from their static archives (start-up)" ON)
if(KO_STATIC_LIBS AND NOT KO_SANITIZE AND NOT KO_FUZZ)
  set(ko_archives "")
  set(ko_archives_found TRUE)
  foreach(n cholmod amd camd colamd ccolamd suitesparseconfig lapacke arpack sqlite3 gsl
            fyaml jansson)
    find_library(KO_ARCHIVE_${n} NAMES lib${n}.a)
    mark_as_advanced(KO_ARCHIVE_${n})
    if(NOT KO_ARCHIVE_${n})
      set(ko_archives_found FALSE)
      message(STATUS "kartopt: no lib${n}.a, every library linked shared")
      break()
    endif()
    list(APPEND ko_archives "${KO_ARCHIVE_${n}}")
  endforeach()
  find_library(KO_METIS_LIBRARY NAMES metis libmetis.so.5)
  mark_as_advanced(KO_METIS_LIBRARY)
  if(ko_archives_found AND NOT KO_METIS_LIBRARY)
    message(STATUS "kartopt: no METIS library found, every library linked shared")
  elseif(ko_archives_found)
    # The program (target property KO_STATIC_OPENBLAS) takes OpenBLAS from
    # its archive too, when there is one: 16 065 symbol relocations fewer at
    # start-up, at 30 MB of program (its DYNAMIC_ARCH tables keep every
    # kernel); the tests and benchmarks keep the shared libopenblas.so.0, the
    # same objects (OpenBLAS links its .so from its .a).  The archives come
    # first, then what resolves what they leave: BLAS, LAPACK and CBLAS
    # (OpenBLAS), METIS, the Fortran run time, OpenMP.
    find_library(KO_ARCHIVE_openblas NAMES libopenblas.a
      HINTS ${OPENBLAS_LIBRARY_DIRS} NO_DEFAULT_PATH)
    mark_as_advanced(KO_ARCHIVE_openblas)
    set(ko_openblas PkgConfig::OPENBLAS)
    if(KO_ARCHIVE_openblas)
      set(ko_openblas "$<IF:$<BOOL:$<TARGET_PROPERTY:KO_STATIC_OPENBLAS>>,${KO_ARCHIVE_openblas},PkgConfig::OPENBLAS>")
    endif()
    set(KO_LIB_DEPS NLopt::nlopt ${ko_archives} ${ko_openblas} "${KO_METIS_LIBRARY}"
      gfortran gomp)
    foreach(t PkgConfig::LAPACKE PkgConfig::ARPACK PkgConfig::SQLITE3 PkgConfig::FYAML
              PkgConfig::JANSSON PkgConfig::GSL CHOLMOD::CHOLMOD)
      target_include_directories(kartopt_lib PUBLIC
        $<TARGET_PROPERTY:${t},INTERFACE_INCLUDE_DIRECTORIES>)
    endforeach()
    set(ko_msg "CHOLMOD, LAPACKE, ARPACK, SQLite, GSL, libfyaml, Jansson")
    if(KO_ARCHIVE_openblas)
      string(APPEND ko_msg " (and, in the program, OpenBLAS)")
    endif()
    message(STATUS "kartopt: ${ko_msg} from static archives")
  endif()
endif()
target_link_libraries(kartopt_lib PUBLIC ${KO_LIB_DEPS} Threads::Threads m ${CMAKE_DL_LIBS})
target_compile_definitions(kartopt_lib PUBLIC
  KO_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_definitions(kartopt_lib PRIVATE
  KO_MODULE_BUILD_DIR="${CMAKE_BINARY_DIR}")

# --- modules loaded on first use: PLplot and MPI stay out of start-up -------
# kartopt_<name>.so beside the program (build/), position-independent, with
# its own copy of core (the error context) and hidden symbols but its entry
# points; the library depends on them so that every program that links it
# (kartopt, tests, benchmarks) finds them built.
file(GLOB KO_CORE_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/core/*.c")
list(FILTER KO_CORE_SOURCES EXCLUDE REGEX "module\\.c$")
add_library(kartopt_core_pic OBJECT ${KO_CORE_SOURCES})
set_target_properties(kartopt_core_pic PROPERTIES POSITION_INDEPENDENT_CODE ON
  C_VISIBILITY_PRESET hidden)
target_include_directories(kartopt_core_pic PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/src")
function(ko_add_module name src)
  add_library(kartopt_${name} MODULE "${src}" $<TARGET_OBJECTS:kartopt_core_pic>)
  set_target_properties(kartopt_${name} PROPERTIES PREFIX "" C_VISIBILITY_PRESET hidden
    LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}")
  target_include_directories(kartopt_${name} PRIVATE
    "${CMAKE_CURRENT_SOURCE_DIR}/src" "${CMAKE_CURRENT_BINARY_DIR}/generated"
    $<TARGET_PROPERTY:CHOLMOD::CHOLMOD,INTERFACE_INCLUDE_DIRECTORIES>
    $<TARGET_PROPERTY:NLopt::nlopt,INTERFACE_INCLUDE_DIRECTORIES>)
  target_link_libraries(kartopt_${name} PRIVATE ${ARGN} Threads::Threads m)
  add_dependencies(kartopt_lib kartopt_${name})
endfunction()
ko_add_module(plot src/io/plot_module.c PkgConfig::PLPLOT)

# --- optional: MPI (Open MPI, Debian libopenmpi-dev) for --mpi runs ---------
# Sub-problems spread over ranks (src/optim/mpi.c); without MPI the code
# builds and --mpi reports that it is not available.
option(KO_MPI "Use MPI for distributed sub-problems when it is found" ON)
if(KO_MPI)
  find_package(MPI COMPONENTS C)
  if(MPI_C_FOUND)
    ko_add_module(mpi src/optim/mpi_module.c MPI::MPI_C)
    target_compile_definitions(kartopt_lib PUBLIC KO_HAVE_MPI=1)
    message(STATUS "kartopt: MPI found, --mpi enabled (${MPIEXEC_EXECUTABLE})")
  endif()
endif()

# --- the program: a command table generated from src/cli/cmd_*.c -------------
file(GLOB KO_CLI_CMDS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/cli/cmd_*.c")
file(GLOB KO_CLI_OTHER CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/cli/*.c")
set(KO_CMD_NAMES "")
foreach(f IN LISTS KO_CLI_CMDS)
  get_filename_component(n "${f}" NAME_WE)
  string(REGEX REPLACE "^cmd_" "" n "${n}")
  list(APPEND KO_CMD_NAMES "${n}")
endforeach()
list(SORT KO_CMD_NAMES)
set(decls "")
set(rows "")
foreach(n IN LISTS KO_CMD_NAMES)
  string(APPEND decls "int ko_cmd_${n}(int argc, char **argv);\nextern const char ko_cmd_${n}_summary[];\n")
  string(REPLACE "_" "-" dash "${n}")
  string(APPEND rows "    {\"${dash}\", ko_cmd_${n}, ko_cmd_${n}_summary}, \\\n")
endforeach()
file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/generated/commands.h.in"
  "/* Generated by CMake from src/cli/cmd_*.c: do not edit. */\n${decls}\n#define KO_COMMAND_ROWS \\\n${rows}\n")
configure_file("${CMAKE_CURRENT_BINARY_DIR}/generated/commands.h.in"
  "${CMAKE_CURRENT_BINARY_DIR}/generated/commands.h" COPYONLY)
add_executable(kartopt ${KO_CLI_OTHER})
target_link_libraries(kartopt PRIVATE kartopt_lib)
set_target_properties(kartopt PROPERTIES KO_STATIC_OPENBLAS ON)

enable_testing()
add_subdirectory(tests)
add_subdirectory(bench)
if(KO_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
