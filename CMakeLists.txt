# Builds the simulation core (training/simulate_cpp) as the Python extension swimkit._sim.
# The real-time runtime (runtime_cpp/) is a separate CMake project with its own install/export.
cmake_minimum_required(VERSION 3.20)
project(swimkit_sim LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(Python COMPONENTS Interpreter Development.Module REQUIRED)
# Pinocchio, Eigen and Boost come from the PyPI "cmeel" wheels installed next to the interpreter.
execute_process(
  COMMAND "${Python_EXECUTABLE}" -c "import sysconfig; print(sysconfig.get_paths()['purelib'])"
  OUTPUT_VARIABLE SWIMKIT_SITE OUTPUT_STRIP_TRAILING_WHITESPACE)
set(CMEEL_PREFIX "${SWIMKIT_SITE}/cmeel.prefix")
list(APPEND CMAKE_PREFIX_PATH "${CMEEL_PREFIX}")
find_package(pybind11 CONFIG REQUIRED)
find_package(pinocchio REQUIRED)

add_subdirectory(training/simulate_cpp)

# The swimmer configs travel inside the package (swimkit/configs/swimmers), so an installed swimkit finds
# its swimmers outside a checkout; in a checkout (and the editable install) they are read from configs/.
install(DIRECTORY configs/swimmers/ DESTINATION swimkit/configs/swimmers FILES_MATCHING PATTERN "*.yaml")
