# ctest embed_example (cmake -P): install the mimic build into a scratch prefix, configure and build
# examples/embed against it as a separate project, train a tiny policy with the installed `mimic`
# binary, then run the example on the checkpoint (and on a missing one: exit 2 naming the path).
# Inputs: MIMIC_BUILD_DIR, MIMIC_SOURCE_DIR, CXX_COMPILER, SCRATCH.
foreach(v MIMIC_BUILD_DIR MIMIC_SOURCE_DIR CXX_COMPILER SCRATCH)
  if(NOT ${v})
    message(FATAL_ERROR "run_example_test.cmake: -D${v}=... is required")
  endif()
endforeach()

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    string(JOIN " " cmd ${ARGN})
    message(FATAL_ERROR "failed (${rc}): ${cmd}\n--- stdout\n${out}\n--- stderr\n${err}")
  endif()
  set(last_out "${out}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE "${SCRATCH}")
set(prefix "${SCRATCH}/prefix")
run(${CMAKE_COMMAND} --install "${MIMIC_BUILD_DIR}" --prefix "${prefix}")
foreach(f lib/cmake/mimic/mimicConfig.cmake lib/cmake/mimic/mimicTargets.cmake bin/mimic)
  if(NOT EXISTS "${prefix}/${f}")
    message(FATAL_ERROR "install did not produce ${prefix}/${f}")
  endif()
endforeach()

# The example is configured from a copy, so the test never writes into the source tree.
file(COPY "${MIMIC_SOURCE_DIR}/examples/embed/CMakeLists.txt" "${MIMIC_SOURCE_DIR}/examples/embed/embed.cpp"
     DESTINATION "${SCRATCH}/src")
run(${CMAKE_COMMAND} -S "${SCRATCH}/src" -B "${SCRATCH}/build" -G Ninja
    -DCMAKE_CXX_COMPILER=${CXX_COMPILER} -DCMAKE_BUILD_TYPE=Release "-DCMAKE_PREFIX_PATH=${prefix}")
run(${CMAKE_COMMAND} --build "${SCRATCH}/build")

# A tiny policy: Gaussian BC on 2 demonstrations, 3 epochs, 4 evaluation episodes.
run("${prefix}/bin/mimic" train --env reacher-v4 --algo bc --policy gaussian --expert-episodes 2
    --set num_epochs=3 --set eval_episodes=4 --out "${SCRATCH}/run")
set(ckpt "${SCRATCH}/run/final.ckpt")
run("${SCRATCH}/build/embed" "${ckpt}" 200 4)
if(NOT last_out MATCHES "obs_dim 11, act_dim 2" OR NOT last_out MATCHES "act\\(\\) x 200 steps x 4 rows")
  message(FATAL_ERROR "unexpected embed output:\n${last_out}")
endif()
message(STATUS "embed output:\n${last_out}")

execute_process(COMMAND "${SCRATCH}/build/embed" "${SCRATCH}/missing.ckpt"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 2 OR NOT err MATCHES "missing.ckpt")
  message(FATAL_ERROR "a missing checkpoint should exit 2 naming its path; got ${rc}: ${err}")
endif()
file(REMOVE_RECURSE "${SCRATCH}")
