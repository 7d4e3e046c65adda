# Host flight of the Crazyflie out-of-tree controller. Driven by
# firmware/crazyflie/check.sh (make test-crazyflie).
#
# Two precisions in one program: the app (firmware/crazyflie/src, its float
# core from src/core as the firmware builds it) and the simulator with its
# double core. Both define osa_*, so the app's objects are linked into one
# relocatable object (ld -r) in which objcopy keeps only the firmware API
# (controllerOutOfTree*) global; the test links that object next to the
# double simulator. The app compiles against the firmware's interface headers
# at CRAZYFLIE_BASE, with the firmware's -std=gnu11.
cmake_minimum_required(VERSION 3.24)
project(osampc_crazyflie_host LANGUAGES C)

set(CMAKE_C_STANDARD 99)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra -Werror)
if(NOT CRAZYFLIE_BASE)
  message(FATAL_ERROR "set CRAZYFLIE_BASE to a crazyflie-firmware checkout")
endif()

get_filename_component(root ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
set(OSA_SINGLE OFF)
add_subdirectory(${root}/core core)   # double: the simulator's
add_subdirectory(${root}/sim sim)

set(app ${root}/firmware/crazyflie/src)
set(firmware_includes ${app} ${CRAZYFLIE_BASE}/src/modules/interface
  ${CRAZYFLIE_BASE}/src/modules/interface/controller ${CRAZYFLIE_BASE}/src/hal/interface
  ${CRAZYFLIE_BASE}/src/utils/interface/lighthouse)
file(GLOB app_core CONFIGURE_DEPENDS ${app}/core/*.c)

foreach(mode FORCE FORCE_TORQUE FLIGHT)
  string(TOLOWER ${mode} name)
  if(mode STREQUAL FORCE_TORQUE)   # osa-flight (FLIGHT) commands motor forces, as FORCE
    set(force_mode 0)
  else()
    set(force_mode 1)
  endif()
  add_library(app_${name} OBJECT ${app}/controller_osa.c ${app}/osa_crazyflie.c ${app_core})
  set_target_properties(app_${name} PROPERTIES C_STANDARD 11 C_EXTENSIONS ON)
  target_compile_options(app_${name} PRIVATE -Wdouble-promotion)
  target_compile_definitions(app_${name} PRIVATE OSA_SINGLE CONFIG_CONTROLLER_OOT=1
    OSA_CF_OUTPUT=OSA_CF_${mode})
  target_include_directories(app_${name} PRIVATE ${firmware_includes} ${root}/core/include)

  set(linked ${CMAKE_CURRENT_BINARY_DIR}/app_${name}_all.o)
  set(hidden ${CMAKE_CURRENT_BINARY_DIR}/app_${name}.o)
  add_custom_command(OUTPUT ${hidden}
    COMMAND ${CMAKE_LINKER} -r $<TARGET_OBJECTS:app_${name}> -o ${linked}
    COMMAND ${CMAKE_OBJCOPY} --keep-global-symbol=controllerOutOfTreeInit
      --keep-global-symbol=controllerOutOfTreeTest --keep-global-symbol=controllerOutOfTree
      ${linked} ${hidden}
    DEPENDS app_${name} $<TARGET_OBJECTS:app_${name}> COMMAND_EXPAND_LISTS
    COMMENT "App (${name}) with its float core, only controllerOutOfTree* global")
  set_source_files_properties(${hidden} PROPERTIES EXTERNAL_OBJECT TRUE GENERATED TRUE)

  add_executable(test_crazyflie_${name} test_crazyflie_flight.c ${hidden})
  set_target_properties(test_crazyflie_${name} PROPERTIES C_STANDARD 11 C_EXTENSIONS ON)
  target_compile_definitions(test_crazyflie_${name} PRIVATE CONFIG_CONTROLLER_OOT=1
    FORCE_MODE=${force_mode} FLIGHT_LAW=$<STREQUAL:${mode},FLIGHT>)
  target_include_directories(test_crazyflie_${name} PRIVATE ${firmware_includes})
  target_link_libraries(test_crazyflie_${name} PRIVATE osampc_sim osampc_core m)
endforeach()
