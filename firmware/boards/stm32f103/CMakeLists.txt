# The STM32F103C8 board (register level, no vendor HAL): a library implementing
# lazo::fw::Board (firmware/app/include/lazo/fw/board.hpp) and the images linked with it.
# Part of the cortex-m3 preset build (arm-none-eabi). Each image is an ELF, a .bin for
# st-flash / dfu-util and a map; the link fails when it does not fit 64 KiB flash / 20 KiB
# RAM with the stack reserve, and prints flash/RAM use and the per-module table.
set(CMAKE_CXX_STANDARD 20)  # the firmware, like the core, is C++20
set(LAZO_FW_APP_INCLUDE "${CMAKE_SOURCE_DIR}/firmware/app/include" CACHE PATH
    "Where lazo/fw/board.hpp (the Board concept) is")
if(NOT EXISTS "${LAZO_FW_APP_INCLUDE}/lazo/fw/board.hpp")
  message(WARNING "lazo: STM32F103 board OFF: no ${LAZO_FW_APP_INCLUDE}/lazo/fw/board.hpp")
  return()
endif()
set(LAZO_STM32_STACK_BYTES 4096 CACHE STRING "Stack reserve of the STM32F103 images (bytes)")

add_library(lazo_stm32f103 STATIC
  src/startup.cpp src/clock.cpp src/serial.cpp src/eeprom.cpp src/rtc.cpp src/steps.cpp
  src/board.cpp src/gps.cpp)
target_include_directories(lazo_stm32f103 PUBLIC include ${LAZO_FW_APP_INCLUDE})
target_compile_options(lazo_stm32f103 PUBLIC -fno-exceptions -fno-rtti -fno-threadsafe-statics
  -fno-use-cxa-atexit)
target_link_libraries(lazo_stm32f103 PUBLIC lazo::core PRIVATE lazo_warnings)

find_program(LAZO_ARM_SIZE arm-none-eabi-size REQUIRED)
# lazo_stm32_image(NAME [VARIANT c8|cb] [STACK bytes] SOURCES ... [LIBS ...]): ELF + .bin +
# map + size report. c8 (default): STM32F103C8, 64 KiB flash; cb: STM32F103CB, 128 KiB (same
# RAM). STACK: the stack reserve (default LAZO_STM32_STACK_BYTES).
function(lazo_stm32_image name)
  cmake_parse_arguments(arg "" "VARIANT;STACK" "SOURCES;LIBS" ${ARGN})
  if(NOT arg_VARIANT)
    set(arg_VARIANT c8)
  endif()
  if(NOT arg_STACK)
    set(arg_STACK ${LAZO_STM32_STACK_BYTES})
  endif()
  set(ld ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/stm32f103${arg_VARIANT}.ld)
  if(NOT EXISTS ${ld})
    message(FATAL_ERROR "lazo_stm32_image: unknown VARIANT ${arg_VARIANT}")
  endif()
  add_executable(${name} ${arg_SOURCES})
  target_link_libraries(${name} PRIVATE ${arg_LIBS} lazo_stm32f103 lazo::core lazo_warnings m)
  # The startup object must be linked whole: it holds the vector table (kept by the script).
  target_link_options(${name} PRIVATE -nostartfiles -L${CMAKE_CURRENT_FUNCTION_LIST_DIR} -T${ld}
    -Wl,--defsym=__stack_size=${arg_STACK} -Wl,--undefined=Reset_Handler
    -Wl,-Map=$<TARGET_FILE_DIR:${name}>/${name}.map -Wl,--print-memory-usage)
  set_target_properties(${name} PROPERTIES SUFFIX ".elf" LINK_DEPENDS "${ld};${CMAKE_CURRENT_FUNCTION_LIST_DIR}/stm32f103_sections.ld")
  add_custom_command(TARGET ${name} POST_BUILD
    COMMAND ${CMAKE_OBJCOPY} -O binary $<TARGET_FILE:${name}> $<TARGET_FILE_DIR:${name}>/${name}.bin
    COMMAND ${LAZO_ARM_SIZE} $<TARGET_FILE:${name}>
    COMMAND ${CMAKE_COMMAND} -DMAP=$<TARGET_FILE_DIR:${name}>/${name}.map
            -DSTACK=${arg_STACK}
            -P ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/size_report.cmake
    VERBATIM)
endfunction()

# Bring-up image: clocks, UART echo, EEPROM round trip, SGP4 cycle count, LED, limit switch.
lazo_stm32_image(lazo_stm32_selftest SOURCES src/selftest_main.cpp)

# The tracker firmware: firmware/app's Tracker in plan mode on the C8 (64 KiB flash,
# 20 KiB RAM with the stack reserve; memory configuration in src/tracker_main.cpp).
lazo_stm32_image(lazo_stm32_tracker SOURCES src/tracker_main.cpp LIBS lazo::fw_app)

# The tracker with both modes on the CB (128 KiB flash; 20 KiB RAM with an 8 KiB stack
# reserve for the on-board planner, measured under QEMU: docs/board-stm32f103.md). Plans are
# streamed from/to the EEPROM, so RAM does not depend on the pass.
set(LAZO_STM32_TRACKER_CB_STACK_BYTES 8192 CACHE STRING "Stack reserve of lazo_stm32_tracker_cb (bytes)")
lazo_stm32_image(lazo_stm32_tracker_cb VARIANT cb STACK ${LAZO_STM32_TRACKER_CB_STACK_BYTES}
  SOURCES src/tracker_main.cpp LIBS lazo::fw_app)
target_compile_definitions(lazo_stm32_tracker_cb PRIVATE LAZO_TRACKER_CB)
# The C8 tracker with the optional GPS (NMEA on USART2, PPS on PA1; docs/board-
# stm32f103.md "GPS"), plan mode only, same memory configuration as lazo_stm32_tracker.
option(LAZO_STM32_TRACKER_GPS "Also link the tracker with the GPS (C8)" ON)
if(LAZO_STM32_TRACKER_GPS)
  lazo_stm32_image(lazo_stm32_tracker_gps SOURCES src/tracker_main.cpp LIBS lazo::fw_app)
  target_compile_definitions(lazo_stm32_tracker_gps PRIVATE LAZO_STM32_GPS=1)
endif()

# Footprint probes (not for flashing): the board + every core entry point of plan mode
# linked for the 64 KiB C8 -- the build fails when that firmware could not fit --
# and, on request, of both modes for the 128 KiB CB.
lazo_stm32_image(lazo_stm32_footprint_plan SOURCES src/footprint_main.cpp)
option(LAZO_STM32_FOOTPRINT_BOTH "Also link the both-modes footprint probe (128 KiB CB)" OFF)
if(LAZO_STM32_FOOTPRINT_BOTH)
  lazo_stm32_image(lazo_stm32_footprint_both VARIANT cb SOURCES src/footprint_main.cpp)
  target_compile_definitions(lazo_stm32_footprint_both PRIVATE LAZO_FOOTPRINT_ELEMENTS)
endif()

# Plan mode + the on-board elements mode (core/onboard/include/lazo/onboard/onboard.hpp): 107 KiB,
# linked for the 128 KiB CB (it does not fit the C8: docs/board-stm32f103.md).
option(LAZO_STM32_FOOTPRINT_ONBOARD "Also link the plan + on-board elements probe" ON)
set(LAZO_STM32_FOOTPRINT_ONBOARD_VARIANT cb CACHE STRING "cb (128 KiB; the 64 KiB c8 overflows, docs/board-stm32f103.md)")
if(LAZO_STM32_FOOTPRINT_ONBOARD)
  lazo_stm32_image(lazo_stm32_footprint_onboard VARIANT ${LAZO_STM32_FOOTPRINT_ONBOARD_VARIANT}
    SOURCES src/footprint_main.cpp)
  target_compile_definitions(lazo_stm32_footprint_onboard PRIVATE LAZO_FOOTPRINT_ONBOARD)
endif()
