# lazo_module(<name> [DEPS <module>...]): one module of the freestanding core, core/<name>/.
#
#   core/<name>/include/lazo/<name>/*.hpp   its public headers (#include "lazo/<name>/x.hpp")
#   core/<name>/src/*.cpp                   its sources
#
# Each module is an OBJECT library lazo_core_<name> whose sources and headers see only their own
# include folder and those of the modules named in DEPS (and, through them, their DEPS): an
# include that goes up the data flow does not compile. The table of the modules and their DEPS
# is docs/architecture.md; the test core.layering checks that table against these declarations
# and against every #include of the core. lazo_core (lazo::core) is the one archive of all the
# modules' objects: what the CLI, the board and the firmware link.
function(lazo_module name)
  cmake_parse_arguments(M "" "" "DEPS" ${ARGN})
  set(dir ${CMAKE_CURRENT_SOURCE_DIR}/${name})
  file(GLOB srcs CONFIGURE_DEPENDS ${dir}/src/*.cpp)
  set(t lazo_core_${name})
  add_library(${t} OBJECT ${srcs})
  target_include_directories(${t} PUBLIC $<BUILD_INTERFACE:${dir}/include>)
  foreach(d IN LISTS M_DEPS)
    if(NOT TARGET lazo_core_${d})
      message(FATAL_ERROR "lazo_module(${name}): DEPS ${d} is not declared before it")
    endif()
    target_link_libraries(${t} PUBLIC lazo_core_${d})
  endforeach()
  lazo_core_options(${t})
  set_property(GLOBAL APPEND PROPERTY LAZO_CORE_MODULES ${name})
  set_property(GLOBAL PROPERTY LAZO_CORE_DEPS_${name} "${M_DEPS}")
endfunction()

# The rules of the core and of everything that links into the firmware: freestanding C++20 with
# no exceptions, no RTTI and no thread-safe statics (no guard calls on the M3); double math that
# is reproducible (never fast-math, never contraction).
function(lazo_core_options t)
  set_target_properties(${t} PROPERTIES CXX_STANDARD 20 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
  target_compile_options(${t} PRIVATE -fno-exceptions -fno-rtti -fno-threadsafe-statics
    $<$<CXX_COMPILER_ID:GNU>:-ffreestanding>)
  target_compile_options(${t} PUBLIC -ffp-contract=off -fno-fast-math)
  target_link_libraries(${t} PRIVATE $<BUILD_INTERFACE:lazo_warnings>)
endfunction()
