# Checks what `saki run --plans DIR` wrote: the plan of the first invocation (the lowest plan id
# with targets) comes with targets, a scene estimate and a start that `saki validate` accepts, and
# `saki plan` solves them again. SAKI: the binary; DIR: the folder.
file(GLOB targets "${DIR}/plan_*.targets.json")
if(NOT targets)
  message(FATAL_ERROR "${DIR}: no plan_*.targets.json")
endif()
set(first "")
set(lowest 1000000000)
foreach(t ${targets})
  string(REGEX MATCH "plan_([0-9]+)[.]targets[.]json$" _ "${t}")
  if(CMAKE_MATCH_1 LESS lowest)
    set(lowest ${CMAKE_MATCH_1})
    set(first "${DIR}/plan_${CMAKE_MATCH_1}")
  endif()
endforeach()
foreach(suffix plan.json targets.json scene.json robot-state.json)
  if(NOT EXISTS "${first}.${suffix}")
    message(FATAL_ERROR "${first}.${suffix} missing")
  endif()
endforeach()
if(NOT IS_DIRECTORY "${first}_plots")
  message(FATAL_ERROR "${first}_plots missing")
endif()
execute_process(COMMAND ${SAKI} validate ${first}.targets.json ${first}.scene.json
                        ${first}.robot-state.json
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "saki validate: exit ${rc}\n${out}${err}")
endif()
execute_process(COMMAND ${SAKI} plan --targets ${first}.targets.json --scene ${first}.scene.json
                        --robot-state ${first}.robot-state.json -o ${first}.replanned.plan.json
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT out MATCHES " ok ")
  message(FATAL_ERROR "saki plan: exit ${rc}\n${out}${err}")
endif()
message(STATUS "${first}: valid inputs, planned again\n${out}")
