# The Cortex-M3 half of the QEMU checks: the numerics program and the CB tracker's stack probe
# for qemu-system-arm -M mps2-an385 with semihosting, linked against the lazo::core and
# lazo::fw_app of the cortex-m3 preset (the top-level CMakeLists.txt adds this folder there):
# the core is compiled once for Cortex-M3, for the STM32 images and these. The host half and
# the tests are tests/qemu/CMakeLists.txt in the release build, which finds the images in
# build/cortex-m3 (LAZO_QEMU_IMAGE_DIR).
set(LAZO_ROOT ${PROJECT_SOURCE_DIR})
set(CMAKE_CXX_STANDARD 20)  # as the firmware and the STM32 board sources it mirrors

add_executable(lazo_numerics_m3
  ${LAZO_ROOT}/tests/qemu/numerics.cpp io_semihost.cpp startup_mps2.cpp)
target_include_directories(lazo_numerics_m3 PRIVATE ${LAZO_ROOT}/tests/qemu)
target_compile_options(lazo_numerics_m3 PRIVATE -fno-exceptions -fno-rtti -fno-threadsafe-statics)
target_link_libraries(lazo_numerics_m3 PRIVATE lazo::core lazo_warnings m)
target_link_options(lazo_numerics_m3 PRIVATE -nostartfiles
  -T${CMAKE_CURRENT_SOURCE_DIR}/mps2_an385.ld -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/lazo_numerics_m3.map)
set_target_properties(lazo_numerics_m3 PROPERTIES SUFFIX ".elf"
  LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mps2_an385.ld)

# The STM32F103CB tracker's main-loop stack: firmware/app's Tracker with the CB memory
# configuration on an in-memory board, a whole elements-mode session (tracker_stack.cpp).
add_executable(lazo_tracker_stack_m3
  ${LAZO_ROOT}/tests/qemu/tracker_stack.cpp io_semihost.cpp startup_mps2.cpp)
target_include_directories(lazo_tracker_stack_m3 PRIVATE ${LAZO_ROOT}/tests/qemu)
target_compile_options(lazo_tracker_stack_m3 PRIVATE -fno-exceptions -fno-rtti -fno-threadsafe-statics
  -fno-use-cxa-atexit -fstack-usage)  # .su: to compare its frames with the CB image's
target_link_libraries(lazo_tracker_stack_m3 PRIVATE lazo::fw_app lazo::core lazo_warnings m)
target_link_options(lazo_tracker_stack_m3 PRIVATE -nostartfiles
  -T${CMAKE_CURRENT_SOURCE_DIR}/mps2_an385.ld -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/lazo_tracker_stack_m3.map)
set_target_properties(lazo_tracker_stack_m3 PROPERTIES SUFFIX ".elf"
  LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mps2_an385.ld)

# The STM32F103 board sources (its interrupt handlers and Stm32Board's methods) compiled as in
# the cortex-m3 build (same toolchain file, build type and options as lazo_stm32f103), not linked:
# their call graphs with frame sizes (-fcallgraph-info=su: .ci files) are the static half of the
# CB stack check (run_check.cmake MODE=stack).
set(stm32 ${LAZO_ROOT}/firmware/boards/stm32f103)
add_library(lazo_stm32_isr_su OBJECT
  ${stm32}/src/board.cpp ${stm32}/src/clock.cpp ${stm32}/src/eeprom.cpp ${stm32}/src/serial.cpp ${stm32}/src/steps.cpp ${stm32}/src/rtc.cpp
  ${stm32}/src/gps.cpp)
target_include_directories(lazo_stm32_isr_su PRIVATE ${stm32}/include ${LAZO_ROOT}/firmware/app/include)
target_compile_options(lazo_stm32_isr_su PRIVATE -fno-exceptions -fno-rtti -fno-threadsafe-statics
  -fno-use-cxa-atexit -fstack-usage -fcallgraph-info=su)
target_link_libraries(lazo_stm32_isr_su PRIVATE lazo::core lazo_warnings)
# Not through ccache: a cache hit restores the object but not the .su/.ci files beside it, and
# the stack check reads those (a clone with a warm cache found no call graph).
set_target_properties(lazo_stm32_isr_su lazo_tracker_stack_m3 PROPERTIES
  C_COMPILER_LAUNCHER "" CXX_COMPILER_LAUNCHER "")
