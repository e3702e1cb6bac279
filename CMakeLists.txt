cmake_minimum_required(VERSION 3.25)
project(lazo VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 23)          # the host (GCC 12: -std=c++2b); core and firmware set C++20
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(LAZO_CORE_ONLY "Build only the freestanding core (cross builds)" OFF)
option(LAZO_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(LAZO_BUILD_BENCH "Build Google Benchmark programs" ON)
option(LAZO_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; preset fuzz)" OFF)
set(LAZO_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "Extended-tier test data (optional)")

# ccache when installed (scripts/bootstrap installs it): paths below the checkout are hashed
# relative to it, so a clone at another path reuses the same objects. Off: -DLAZO_CCACHE=OFF.
option(LAZO_CCACHE "Compile through ccache when it is installed" ON)
find_program(LAZO_CCACHE_PROGRAM ccache)
if(LAZO_CCACHE AND LAZO_CCACHE_PROGRAM)
  foreach(lang C CXX)
    set(CMAKE_${lang}_COMPILER_LAUNCHER
        ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${CMAKE_SOURCE_DIR} CCACHE_NOHASHDIR=1
        ${LAZO_CCACHE_PROGRAM})
  endforeach()
endif()

add_library(lazo_warnings INTERFACE)
target_compile_options(lazo_warnings INTERFACE
  -Wall -Wextra -Wshadow -Wconversion -Wsign-conversion -Wdouble-promotion -Wpedantic
  -ffp-contract=off)

if(LAZO_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  # Position-dependent executables: an ASan binary of lazo carries ~1.7 M relative relocations,
  # and relocating them at every start was half of its 0.7 s start-up; the suite starts ~5,000
  # such processes (docs/reliability.md, "CI time").
  set(CMAKE_POSITION_INDEPENDENT_CODE OFF)
  add_link_options(-fsanitize=address,undefined -no-pie)
endif()
if(LAZO_FUZZ)
  # Coverage instrumentation + ASan + UBSan for everything; fuzz targets add -fsanitize=fuzzer.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(core)
add_subdirectory(firmware)

if(NOT LAZO_CORE_ONLY)
  enable_testing()  # before host/: it declares the host.layering tests
  add_subdirectory(host)
  add_subdirectory(tests)
  include(cmake/LazoPackage.cmake)  # cmake --install, lazoConfig.cmake, lazo.pc, package test
  if(LAZO_BUILD_BENCH)
    add_subdirectory(bench)
  endif()
endif()

# The STM32F103 firmware images (cortex-m3 preset: arm-none-eabi, core only otherwise).
# And the Cortex-M3 images of the QEMU checks (tests/qemu), on the same core and firmware app.
if(LAZO_CORE_ONLY AND CMAKE_SYSTEM_PROCESSOR STREQUAL "arm")
  add_subdirectory(firmware/boards/stm32f103)
  add_subdirectory(tests/qemu/target)
endif()
if(LAZO_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
