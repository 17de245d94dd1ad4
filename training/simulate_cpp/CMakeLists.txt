# The simulation core: Pinocchio bodies, MAC-grid fluid, two-way coupling, simplified hydrodynamics.
pybind11_add_module(_sim NO_EXTRAS
  swimmer_body.cpp
  fluid_grid.cpp
  pressure_solver.cpp
  coupling.cpp
  simplified_hydro.cpp
  simulation.cpp
  cavity.cpp
  worker_pool.cpp
  bindings.cpp)
target_link_libraries(_sim PRIVATE pinocchio::pinocchio)
# No -march=native: AVX changes Eigen's alignment (EIGEN_MAX_ALIGN_BYTES) and the prebuilt Pinocchio
# library was compiled without it; mixing the two crashes at the first Pinocchio call.
# Hot loops carry AVX2 clones chosen at load time (simd.h); no FMA contraction, so every clone
# rounds like the baseline build and runs stay bit-reproducible across CPUs.
target_compile_options(_sim PRIVATE -O3 -g -Wall -Wno-unused-parameter -ffp-contract=off)
find_package(Threads REQUIRED)
target_link_libraries(_sim PRIVATE Threads::Threads)
# Pinocchio's shared libraries live in site-packages/cmeel.prefix/lib; the module is installed in
# site-packages/swimkit, so a relative RPATH finds them without LD_LIBRARY_PATH.
set_target_properties(_sim PROPERTIES
  INSTALL_RPATH "$ORIGIN/../cmeel.prefix/lib;${CMEEL_PREFIX}/lib"
  BUILD_WITH_INSTALL_RPATH ON)
install(TARGETS _sim DESTINATION swimkit)
