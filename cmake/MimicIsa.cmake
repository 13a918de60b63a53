# MIMIC_ISA: the baseline vector ISA mimic's own targets are compiled for — an explicit configure
# option, never read from the build host, so one build gives the same binary (and the same results)
# wherever it is configured. Default x86-64-v3 (AVX2 + FMA: every x86 server since ~2015).
#   cmake -DMIMIC_ISA=x86-64-v3 | x86-64-v4 | x86-64-v2 | x86-64 | none
# The flags are PRIVATE to mimic's modules, tests, benchmarks and binaries (mimic_module,
# mimic_test, mimic_bench, the CLI): nothing is pushed onto a project that links the installed
# package. The GEMM picks its kernels at run time whatever the baseline: AVX-512 where the CPU has
# it, AVX2 otherwise (tensor-isa.cpp; MIMIC_KERNELS=generic|avx2|avx512 forces one). A higher
# baseline only lets the compiler use wider instructions in the rest of the code; x86-64-v4 binaries
# do not start on AVX2-only CPUs. Not -march=native: clang 19 rejects it on some Xeons under -Werror
# ("invalid feature combination: +avx10.1-256"), and it would tie the build to the host.
set(MIMIC_ISA "x86-64-v3" CACHE STRING "Baseline vector ISA of mimic's targets (x86-64-v3, x86-64-v4, x86-64-v2, x86-64, none)")
set_property(CACHE MIMIC_ISA PROPERTY STRINGS x86-64-v3 x86-64-v4 x86-64-v2 x86-64 none)
set(MIMIC_ISA_FLAGS "")
if(NOT CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  if(NOT MIMIC_ISA STREQUAL "none")
    message(STATUS "mimic: MIMIC_ISA=${MIMIC_ISA} ignored on ${CMAKE_SYSTEM_PROCESSOR}")
  endif()
elseif(MIMIC_ISA MATCHES "^x86-64(-v[234])?$")
  set(MIMIC_ISA_FLAGS -march=${MIMIC_ISA})
elseif(NOT MIMIC_ISA STREQUAL "none")
  message(FATAL_ERROR "mimic: MIMIC_ISA='${MIMIC_ISA}' is not one of x86-64-v3, x86-64-v4, x86-64-v2, x86-64, none")
endif()
message(STATUS "mimic: baseline vector ISA '${MIMIC_ISA}' (flags '${MIMIC_ISA_FLAGS}', private to mimic's targets)")
