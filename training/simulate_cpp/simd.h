// Hot loops get an AVX2 clone that the loader picks on CPUs that have it (GCC/Clang target_clones);
// the module itself stays baseline x86-64 because Pinocchio's prebuilt ABI rules out -march flags
// (see CMakeLists.txt). CMakeLists also turns off FMA contraction so every clone rounds like the
// baseline build: results do not depend on which clone runs.
#pragma once

// target_clones dispatches through an ELF ifunc, so it is limited to Linux on x86-64.
#if defined(__x86_64__) && defined(__linux__) && (defined(__GNUC__) || defined(__clang__))
#define SWIMKIT_SIMD_CLONES __attribute__((target_clones("avx2", "default")))
#define SWIMKIT_X86_DISPATCH 1  // hand-written AVX2 kernels chosen at run time (__builtin_cpu_supports)
#else
#define SWIMKIT_SIMD_CLONES
#endif
