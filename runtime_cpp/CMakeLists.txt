# swimkit runtime: a C++17 shared library behind one C header (include/swimkit/swimkit.h).
# Built by mk/runtime.mk into build/runtime (Release) and build/runtime-asan (ASan/UBSan).
cmake_minimum_required(VERSION 3.20)
project(swimkit_runtime VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_VISIBILITY_PRESET hidden)
set(CMAKE_VISIBILITY_INLINES_HIDDEN ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(SWK_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SWK_BUILD_TESTS "Build the C tests" ON)
option(SWK_BUILD_TOOLS "Build the benchmark and soak tools" ON)
option(SWK_BUILD_FUZZ "Build libFuzzer targets (needs clang)" OFF)

# One ONNX Runtime root in the release layout (include/ + lib/). The default is the one that
# tools/assemble_onnxruntime.sh prepares from the registry packages.
set(ONNXRUNTIME_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../third_party/onnxruntime" CACHE PATH "ONNX Runtime root")
find_path(ONNXRUNTIME_INCLUDE_DIR onnxruntime_c_api.h PATHS "${ONNXRUNTIME_ROOT}/include" NO_DEFAULT_PATH REQUIRED)
find_library(ONNXRUNTIME_LIBRARY NAMES onnxruntime PATHS "${ONNXRUNTIME_ROOT}/lib" NO_DEFAULT_PATH REQUIRED)
add_library(swk_onnxruntime SHARED IMPORTED)
set_target_properties(swk_onnxruntime PROPERTIES IMPORTED_LOCATION "${ONNXRUNTIME_LIBRARY}"
                      INTERFACE_INCLUDE_DIRECTORIES "${ONNXRUNTIME_INCLUDE_DIR}")
if(WIN32)  # a Windows DLL links through its import library (mk/unity.mk's mingw-w64 cross-build)
  set_target_properties(swk_onnxruntime PROPERTIES IMPORTED_IMPLIB "${ONNXRUNTIME_LIBRARY}")
endif()

if(SWK_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

add_library(swimkit_runtime SHARED
  src/api.cpp src/controller.cpp src/domain.cpp src/error.cpp src/metadata.cpp src/steering.cpp src/world.cpp src/lod.cpp)
add_library(swimkit::runtime ALIAS swimkit_runtime)
set_target_properties(swimkit_runtime PROPERTIES OUTPUT_NAME swimkit EXPORT_NAME runtime
                      VERSION ${PROJECT_VERSION} SOVERSION 0)
target_compile_definitions(swimkit_runtime PRIVATE SWK_BUILDING)
target_compile_options(swimkit_runtime PRIVATE -Wall -Wextra -Wno-unused-parameter)
# The runtime never reads errno: without it a square root is one instruction, not a call behind a branch
# (the same results; the steering and contact loops take a square root per pair and per capsule).
target_compile_options(swimkit_runtime PRIVATE -fno-math-errno)
target_include_directories(swimkit_runtime PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(swimkit_runtime PRIVATE swk_onnxruntime)
# Installed, ONNX Runtime sits next to libswimkit ($ORIGIN); in the build tree it stays in its root.
set_target_properties(swimkit_runtime PROPERTIES BUILD_RPATH "${ONNXRUNTIME_ROOT}/lib" INSTALL_RPATH "$ORIGIN")

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS swimkit_runtime EXPORT swimkit_runtimeTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} INCLUDES DESTINATION include)
install(DIRECTORY include/ DESTINATION include)
file(GLOB SWK_ORT_LIBS "${ONNXRUNTIME_ROOT}/lib/libonnxruntime.so*")
install(FILES ${SWK_ORT_LIBS} DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT swimkit_runtimeTargets NAMESPACE swimkit:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/swimkit_runtime)
configure_package_config_file(cmake/swimkit_runtimeConfig.cmake.in
  "${CMAKE_CURRENT_BINARY_DIR}/swimkit_runtimeConfig.cmake"
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/swimkit_runtime)
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/swimkit_runtimeConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/swimkit_runtimeConfig.cmake"
              "${CMAKE_CURRENT_BINARY_DIR}/swimkit_runtimeConfigVersion.cmake"
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/swimkit_runtime)

set(SWK_MODELS_DIR "${CMAKE_BINARY_DIR}/models" CACHE PATH "Reference controllers written by mk/runtime.mk")

if(SWK_BUILD_TESTS)
  enable_testing()
  add_executable(test_runtime tests/test_runtime.c)
  target_link_libraries(test_runtime PRIVATE swimkit_runtime m)
  add_test(NAME runtime_api COMMAND test_runtime "${SWK_MODELS_DIR}")
  foreach(t test_abi test_game_loop test_limits test_steering test_lod)
    add_executable(${t} tests/${t}.c)
    target_link_libraries(${t} PRIVATE swimkit_runtime m)
    add_test(NAME runtime_${t} COMMAND ${t} "${SWK_MODELS_DIR}")
  endforeach()
  add_executable(test_internals tests/test_internals.cpp src/domain.cpp src/error.cpp src/steering.cpp
                 src/metadata.cpp src/lod.cpp)
  target_include_directories(test_internals PRIVATE src include)
  # error.cpp asks for swk_status_string, which lives with the ABI; the test gives its own.
  target_compile_definitions(test_internals PRIVATE SWK_TEST_STATUS_STRING)
  add_test(NAME runtime_internals COMMAND test_internals)
  if(NOT SWK_SANITIZE)
    add_test(NAME runtime_find_package COMMAND ${CMAKE_COMMAND}
      -DSRC=${CMAKE_CURRENT_SOURCE_DIR} -DBIN=${CMAKE_BINARY_DIR} -DMODELS=${SWK_MODELS_DIR}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/consumer_test.cmake)
  endif()
endif()

if(SWK_BUILD_TOOLS)
  add_executable(swk_bench bench/bench_runtime.cpp)
  target_link_libraries(swk_bench PRIVATE swimkit_runtime)
  add_executable(swk_soak bench/soak_runtime.cpp)
  target_link_libraries(swk_soak PRIVATE swimkit_runtime)
endif()

if(SWK_BUILD_FUZZ)
  foreach(f fuzz_loader fuzz_api)
    add_executable(${f} fuzz/${f}.cpp)
    target_compile_options(${f} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(${f} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(${f} PRIVATE swimkit_runtime)
  endforeach()
  add_executable(fuzz_contract fuzz/fuzz_contract.cpp src/metadata.cpp src/domain.cpp src/error.cpp)
  target_include_directories(fuzz_contract PRIVATE src include)
  target_compile_options(fuzz_contract PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_contract PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_contract PRIVATE swimkit_runtime)  # for swk_status_string
  target_compile_options(swimkit_runtime PRIVATE -fsanitize=fuzzer-no-link)
endif()
