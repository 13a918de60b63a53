# Picks the vector ISA of the build host at configure time: x86-64-v4 where AVX-512 (F, BW, CD, DQ,
# VL) is present, x86-64-v3 where AVX2 + FMA is, nothing otherwise. Not -march=native: clang 19
# rejects it on these Xeons under -Werror ("invalid feature combination: +avx10.1-256").
set(MIMIC_ISA_FLAGS "")
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND EXISTS "/proc/cpuinfo")
  file(READ "/proc/cpuinfo" _mimic_cpuinfo LIMIT 65536)
  set(_v4 TRUE)
  foreach(flag avx512f avx512bw avx512cd avx512dq avx512vl)
    if(NOT _mimic_cpuinfo MATCHES " ${flag}( |\n)")
      set(_v4 FALSE)
    endif()
  endforeach()
  if(_v4)
    set(MIMIC_ISA_FLAGS -march=x86-64-v4)
  elseif(_mimic_cpuinfo MATCHES " avx2( |\n)" AND _mimic_cpuinfo MATCHES " fma( |\n)")
    set(MIMIC_ISA_FLAGS -march=x86-64-v3)
  endif()
endif()
message(STATUS "mimic: vector ISA flags '${MIMIC_ISA_FLAGS}'")
