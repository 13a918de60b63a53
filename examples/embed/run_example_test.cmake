# ctest embed_example (cmake -P): install the mimic build into a scratch prefix, configure and build
# examples/embed against it as a separate project, train a tiny policy with the installed `mimic`
# binary, then run the example on the checkpoint, on a tiny diffusion checkpoint (its run's DDIM
# sampler, per-episode resets) and on a missing one (exit 2 naming the path).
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
if(NOT last_out MATCHES "obs_dim 11, act_dim 2" OR NOT last_out MATCHES "act\\(\\) x 200 steps x 4 rows"
   OR NOT last_out MATCHES "episodes: 4 per row, 50 steps each, stateless policy")
  message(FATAL_ERROR "unexpected embed output:\n${last_out}")
endif()
message(STATUS "embed output:\n${last_out}")

# A tiny diffusion policy (4 demonstrations, 40 steps of a 16,32-channel U-Net, DDIM with 4 steps,
# chunks of 8 actions): the example must take the run's sampler from the checkpoint, produce finite
# actions, and start every episode (reacher-v4: 50 steps) with a fresh history and chunk, so each
# episode re-plans from its first step and the two rows plan together.
set(steps 130)
set(rows 2)
set(len 50)
set(ta 8)
set(ddim 4)
run("${prefix}/bin/mimic" train --env reacher-v4 --algo diffusion --policy diffusion --recipe maniskill
    --expert-episodes 4 --set total_iters=40 --set batch_size=16 --set down_dims=16,32 --set embed_dim=16
    --set action_horizon=${ta} --set eval_every=0 --set eval_episodes=2 --sampler ddim --sampling-steps ${ddim}
    --out "${SCRATCH}/diffusion")
run("${SCRATCH}/build/embed" "${SCRATCH}/diffusion/final.ckpt" ${steps} ${rows})
math(EXPR episodes "(${steps} + ${len} - 1) / ${len}")
math(EXPR per_row "${steps} / ${len} * ((${len} + ${ta} - 1) / ${ta}) + (${steps} % ${len} + ${ta} - 1) / ${ta}")
math(EXPR chunks "${per_row} * ${rows}")
math(EXPR calls "${per_row} * ${ddim}")
set(number "-?[0-9]+(\\.[0-9]+)?(e[-+]?[0-9]+)?")
if(NOT last_out MATCHES "obs_dim 11, act_dim 2"
   OR NOT last_out MATCHES "diffusion unet[^\n]* Ta${ta} [^\n]*, sampler ddim ${ddim} steps\n"
   OR NOT last_out MATCHES "diffusion: ${chunks} chunks sampled in ${calls} batched network calls\n"
   OR NOT last_out MATCHES "act\\(\\) x ${steps} steps x ${rows} rows: mean \\|action\\| ${number}\n"
   OR NOT last_out MATCHES "episodes: ${episodes} per row, ${len} steps each, policy state reset at each start"
   OR NOT last_out MATCHES "deterministic action at obs = 0: ${number} ${number}\n")
  message(FATAL_ERROR "unexpected embed output on the diffusion checkpoint (expected ${chunks} chunks, ${calls} calls):\n${last_out}")
endif()
message(STATUS "embed output (diffusion):\n${last_out}")

execute_process(COMMAND "${SCRATCH}/build/embed" "${SCRATCH}/missing.ckpt"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 2 OR NOT err MATCHES "missing.ckpt")
  message(FATAL_ERROR "a missing checkpoint should exit 2 naming its path; got ${rc}: ${err}")
endif()
file(REMOVE_RECURSE "${SCRATCH}")
