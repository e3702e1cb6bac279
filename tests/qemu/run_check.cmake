# One host-vs-QEMU check (ctest runs it with cmake -P):
#   -DMODE=sgp4|azel|exec -DINPUT=file -DHOST=lazo_numerics -DQEMU=qemu-system-arm
#   -DIMAGE=lazo_numerics_m3.elf -DCOMPARE=lazo_qemu_compare -DWORK=dir
# Runs the host build and the Cortex-M3 build under QEMU on the same input, then compares.
# Every exit status is checked: a QEMU run that faults, hangs (ctest timeout) or returns
# non-zero fails the test. MODE=exit checks that the image's return value (0, 3) is QEMU's.
set(qemu_cmd "${QEMU}" -M mps2-an385 -cpu cortex-m3 -nographic -monitor none -serial null)
# The images come from the cortex-m3 preset's build (tests/qemu/CMakeLists.txt).
if(NOT EXISTS "${IMAGE}")
  message(FATAL_ERROR "no Cortex-M3 image ${IMAGE}: build the cortex-m3 preset first "
                      "(make cross, or cmake --preset cortex-m3 && cmake --build --preset cortex-m3)")
endif()
if(MODE STREQUAL "exit")
  foreach(code 3 0)
    execute_process(
      COMMAND ${qemu_cmd} -semihosting-config enable=on,target=native,arg=lazo_numerics,arg=exit,arg=${code}
              -kernel "${IMAGE}"
      RESULT_VARIABLE rc)
    if(NOT rc STREQUAL "${code}")
      message(FATAL_ERROR "image returned ${code}, QEMU exited with ${rc}")
    endif()
  endforeach()
  return()
endif()
# MODE=count: instructions per SGP4 propagation. Under -icount shift=0 QEMU's virtual
# clock advances 1 ns per instruction and the mps2-an385 SysTick counts it at 25 MHz: the
# image calibrates against a loop of known length, which must give 40 instructions per tick
# (else the counter does not count instructions and the numbers would be meaningless).
if(MODE STREQUAL "count")
  file(MAKE_DIRECTORY "${WORK}")
  set(out "${WORK}/count.qemu.txt")
  execute_process(
    COMMAND ${qemu_cmd} -icount shift=0
            -semihosting-config enable=on,target=native,arg=lazo_numerics,arg=count,arg=${INPUT},arg=${out}
            -kernel "${IMAGE}"
    RESULT_VARIABLE rc ERROR_VARIABLE log)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "QEMU lazo_numerics count exited with ${rc}:\n${log}")
  endif()
  file(READ "${out}" counts)
  message("${counts}")
  # 40 per tick within 0.1 %: the SysTick interrupts taken inside the calibration loop add a
  # few instructions each, and how many fall inside it depends on the counter's phase when the
  # loop starts (seen: 39999 once in CI). A counter of time, not of instructions,
  # would be off by far more.
  if(NOT counts MATCHES "instructions_per_tick_x1000 ([0-9]+)\n")
    message(FATAL_ERROR "the image printed no instructions_per_tick_x1000")
  endif()
  set(per_tick_x1000 ${CMAKE_MATCH_1})
  if(per_tick_x1000 LESS 39960 OR per_tick_x1000 GREATER 40040)
    message(FATAL_ERROR "the SysTick instruction counter is not calibrated as expected: "
                        "${per_tick_x1000} / 1000 instructions per tick, expected 40 within 0.1 %")
  endif()
  return()
endif()
cmake_policy(SET CMP0057 NEW)  # if(IN_LIST)
# MODE=stack (-DIMAGE=lazo_tracker_stack_m3.elf -DSU_DIR=dir -DLIMIT=bytes -DWORK=dir): the
# STM32F103CB tracker's stack. Measured: the main loop's high-water mark under QEMU (the image
# runs a whole elements-mode session, tracker_stack.cpp). Static: the worst interrupt nesting,
# one handler per priority level (docs/board-stm32f103.md: TIM2 and EXTI1 0, USART1 and USART2
# 1, SysTick 2, RTC alarm 3; equal priorities do not preempt each other). A handler's stack is
# its deepest call chain in the GCC call graph of the board sources (-fcallgraph-info=su, the
# .ci files under SU_DIR: every function's -fstack-usage frame and its calls), plus the
# Cortex-M3 exception frame (8 words = 32 B, + 4 B when the hardware realigns the stack to 8).
# A function on the way whose usage is not "static", that has no frame size (defined elsewhere)
# and is not in kLibgcc below, or a cycle, fails the test: the bound would not be one.
# The check: measured + ISR worst case <= LIMIT (the image's stack reserve).
# libgcc helpers the handlers may call (no .ci of their own): bytes from the disassembly of
# arm-none-eabi 12.2 thumb/v7-m/nofp libgcc.a. __aeabi_uldivmod and __aeabi_ldivmod: 16 B
# (strd ip, lr, [sp, #-16]!) + __udivmoddi4 32 B (stmdb sp!, {r4-r10, lr}; no further sp
# adjustment, no calls); __aeabi_ldiv0 is only reached by a tail branch on a zero divisor.
set(kLibgcc "__aeabi_uldivmod=48;__aeabi_ldivmod=48")
function(lazo_chain_bytes fn depth out)
  if(depth GREATER 32)
    message(FATAL_ERROR "call chain deeper than 32 at ${fn}: a cycle?")
  endif()
  get_property(known GLOBAL PROPERTY "lazo_su_${fn}" SET)
  if(NOT known)
    foreach(kv IN LISTS kLibgcc)
      string(REPLACE "=" ";" kv "${kv}")
      list(GET kv 0 k)
      list(GET kv 1 v)
      if(fn STREQUAL k)
        set(${out} ${v} PARENT_SCOPE)
        return()
      endif()
    endforeach()
    message(FATAL_ERROR "${fn}: no stack usage in the call graph (${SU_DIR}): the bound is unknown")
  endif()
  get_property(own GLOBAL PROPERTY "lazo_su_${fn}")
  get_property(callees GLOBAL PROPERTY "lazo_calls_${fn}")
  set(worst 0)
  math(EXPR d "${depth} + 1")
  foreach(c IN LISTS callees)
    lazo_chain_bytes("${c}" ${d} cb)
    if(cb GREATER worst)
      set(worst ${cb})
    endif()
  endforeach()
  math(EXPR total "${own} + ${worst}")
  set(${out} ${total} PARENT_SCOPE)
endfunction()

if(MODE STREQUAL "stack")
  file(MAKE_DIRECTORY "${WORK}")
  set(out "${WORK}/cb_tracker_stack.qemu.txt")
  file(REMOVE "${out}")
  execute_process(
    COMMAND ${qemu_cmd} -semihosting-config enable=on,target=native,arg=lazo_tracker_stack,arg=${out}
            -kernel "${IMAGE}"
    RESULT_VARIABLE rc OUTPUT_VARIABLE log ERROR_VARIABLE log)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "QEMU lazo_tracker_stack exited with ${rc}:\n${log}")
  endif()
  file(READ "${out}" measured)
  message("${measured}")
  if(NOT measured MATCHES "stack_high_water_bytes ([0-9]+)\n")
    message(FATAL_ERROR "no stack_high_water_bytes in ${out}")
  endif()
  set(main_loop ${CMAKE_MATCH_1})
  # startup_mps2.cpp paints the lowest 64 KiB of the stack: a mark near that is no measurement.
  if(main_loop GREATER 61440)
    message(FATAL_ERROR "stack_high_water_bytes ${main_loop}: beyond the painted 64 KiB")
  endif()
  file(GLOB_RECURSE ci_files "${SU_DIR}/*.ci")
  if(NOT ci_files)
    message(FATAL_ERROR "no -fcallgraph-info output under ${SU_DIR}")
  endif()
  foreach(f IN LISTS ci_files)
    file(STRINGS "${f}" lines REGEX "^(node|edge): ")
    foreach(l IN LISTS lines)
      if(l MATCHES "^node: { title: \"([^\"]+)\" label: \".*\\\\n([0-9]+) bytes \\(([a-z,]+)\\)\"")
        if(NOT CMAKE_MATCH_3 STREQUAL "static")
          message(FATAL_ERROR "${CMAKE_MATCH_1}: stack usage '${CMAKE_MATCH_3}', not static")
        endif()
        set_property(GLOBAL PROPERTY "lazo_su_${CMAKE_MATCH_1}" ${CMAKE_MATCH_2})
        set(title "${CMAKE_MATCH_1}")
        if(l MATCHES "lazo::fw::stm32::Stm32Board::([a-z_]+)\\(")
          list(APPEND board_methods "${CMAKE_MATCH_1}=${title}")
        endif()
      elseif(l MATCHES "^edge: { sourcename: \"([^\"]+)\" targetname: \"([^\"]+)\"")
        set(src "${CMAKE_MATCH_1}")
        set(dst "${CMAKE_MATCH_2}")
        get_property(cs GLOBAL PROPERTY "lazo_calls_${src}")
        if(NOT dst IN_LIST cs)
          set_property(GLOBAL APPEND PROPERTY "lazo_calls_${src}" "${dst}")
        endif()
      endif()
    endforeach()
  endforeach()
  set(frame_bytes 36)  # 32 B exception frame + 4 B alignment padding
  set(isr_total 0)
  set(isr_text "")
  foreach(level "0:TIM2_IRQHandler,EXTI1_IRQHandler" "1:USART1_IRQHandler,USART2_IRQHandler"
                "2:SysTick_Handler" "3:RTCAlarm_IRQHandler")
    string(REPLACE ":" ";" lv "${level}")
    list(GET lv 0 prio)
    list(GET lv 1 names)
    string(REPLACE "," ";" names "${names}")
    set(worst 0)
    foreach(h IN LISTS names)
      get_property(have GLOBAL PROPERTY "lazo_su_${h}" SET)
      if(NOT have)
        message(FATAL_ERROR "${h}: not in the call graph (${SU_DIR})")
      endif()
      get_property(own GLOBAL PROPERTY "lazo_su_${h}")
      lazo_chain_bytes("${h}" 0 bytes)
      string(APPEND isr_text "  priority ${prio}: ${h} ${bytes} B (own frame ${own} B)\n")
      if(bytes GREATER worst)
        set(worst ${bytes})
      endif()
    endforeach()
    math(EXPR isr_total "${isr_total} + ${worst} + ${frame_bytes}")
  endforeach()
  # The STM32 board's own methods (the Board concept; Stm32Board, its .cpp files): QemuBoard's
  # are in the measurement, the real board's are not (other code, not inlined into the tracker).
  # Added whole on top of the measured deepest point (which is in the planner, where no board
  # method runs): an upper bound.
  set(board_api serial_read serial_write serial_tx_idle eeprom_read eeprom_write eeprom_write_busy
      rtc_valid rtc_now rtc_set rtc_set_alarm rtc_clear_alarm rtc_alarm_fired micros drivers_on
      step_push step_queue_free step_queue_empty step_clear home_switch primary_home_switch
      board_id idle)
  set(board_worst 0)
  set(board_worst_name "")
  set(board_seen "")
  foreach(m IN LISTS board_methods)
    string(REPLACE "=" ";" m "${m}")
    list(GET m 0 name)
    list(GET m 1 title)
    if(name IN_LIST board_api)
      list(APPEND board_seen ${name})
      lazo_chain_bytes("${title}" 0 bytes)
      if(bytes GREATER board_worst)
        set(board_worst ${bytes})
        set(board_worst_name ${name})
      endif()
    endif()
  endforeach()
  if(NOT board_seen)
    message(FATAL_ERROR "no Stm32Board method in the call graph (${SU_DIR})")
  endif()
  math(EXPR sum "${main_loop} + ${board_worst} + ${isr_total}")
  math(EXPR spare "${LIMIT} - ${sum}")
  message("interrupt handlers (deepest call chain, -fstack-usage / -fcallgraph-info):\n${isr_text}"
          "isr_worst_nesting_bytes ${isr_total} (4 priority levels, each its deepest handler + ${frame_bytes} B exception frame)\n"
          "main_loop_measured_bytes ${main_loop}\n"
          "stm32_board_method_worst_bytes ${board_worst} (Stm32Board::${board_worst_name}, deepest call chain)\n"
          "cb_stack_worst_case_bytes ${sum} = measured main-loop stack + deepest STM32 board method + worst ISR nesting (static)\n"
          "cb_stack_reserve_bytes ${LIMIT} spare ${spare}")
  if(sum GREATER LIMIT)
    message(FATAL_ERROR "the CB tracker needs ${sum} B of stack (${main_loop} measured + ${board_worst} board + ${isr_total} interrupts), "
                        "more than its ${LIMIT} B reserve")
  endif()
  return()
endif()
foreach(v MODE INPUT HOST QEMU IMAGE COMPARE WORK)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "run_check.cmake: -D${v}=... missing")
  endif()
endforeach()
file(MAKE_DIRECTORY "${WORK}")
set(host_out "${WORK}/${MODE}.host.txt")
set(qemu_out "${WORK}/${MODE}.qemu.txt")
file(REMOVE "${host_out}" "${qemu_out}")

execute_process(COMMAND "${HOST}" ${MODE} "${INPUT}" "${host_out}" RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "host lazo_numerics ${MODE} failed: ${rc}")
endif()

execute_process(
  COMMAND ${qemu_cmd} -semihosting-config enable=on,target=native,arg=lazo_numerics,arg=${MODE},arg=${INPUT},arg=${qemu_out}
          -kernel "${IMAGE}"
  RESULT_VARIABLE rc ERROR_VARIABLE qemu_log)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "QEMU lazo_numerics ${MODE} exited with ${rc}:\n${qemu_log}")
endif()

execute_process(COMMAND "${COMPARE}" "${host_out}" "${qemu_out}" RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "host and QEMU outputs of ${MODE} differ (${host_out} vs ${qemu_out})")
endif()
