# Bounded deterministic fuzzing (fuzz_driver.hpp): every target is one ctest test (label
# fuzz) that runs its seeds, the committed corpus and a fixed number of mutated inputs. In the
# sanitizer build (tools/setup.sh, ASTRODECK_SANITIZE=ON) the same tests run under ASan+UBSan.
add_library(astrodeck_fuzz_driver STATIC fuzz_driver.cpp)
target_link_libraries(astrodeck_fuzz_driver PRIVATE astrodeck::warnings)

add_executable(astrodeck_fuzz_inputs fuzz_inputs.cpp)
target_link_libraries(astrodeck_fuzz_inputs PRIVATE astrodeck_fuzz_driver astrodeck::io astrodeck::warnings)
target_compile_definitions(astrodeck_fuzz_inputs PRIVATE ASTRODECK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(astrodeck_fuzz_wire fuzz_wire.cpp)
target_link_libraries(astrodeck_fuzz_wire PRIVATE astrodeck_fuzz_driver astrodeck::dds astrodeck::mcap
  astrodeck::warnings)
target_compile_definitions(astrodeck_fuzz_wire PRIVATE ASTRODECK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_custom_target(astrodeck_fuzz DEPENDS astrodeck_fuzz_inputs astrodeck_fuzz_wire)

set(_corpus "${CMAKE_CURRENT_SOURCE_DIR}/corpus")
set(_config "${PROJECT_SOURCE_DIR}/config")
# astrodeck_add_fuzz(EXE TARGET ITERATIONS SEED...): ctest Fuzz.TARGET.
function(astrodeck_add_fuzz exe target iterations)
  add_test(NAME Fuzz.${target}
    COMMAND ${exe} ${target} --iterations ${iterations} --seed 1
            --save "${CMAKE_BINARY_DIR}/fuzz-failures" "${_corpus}/${target}" ${ARGN})
  set_tests_properties(Fuzz.${target} PROPERTIES LABELS fuzz TIMEOUT 600)
endfunction()

astrodeck_add_fuzz(astrodeck_fuzz_inputs sensor_yaml 3000 "${_config}/sensors")
astrodeck_add_fuzz(astrodeck_fuzz_inputs environment_yaml 3000 "${_config}/site.yaml" "${_config}/site-at-sea.yaml")
astrodeck_add_fuzz(astrodeck_fuzz_inputs fusion_yaml 3000 "${_config}/fusion.yaml")
astrodeck_add_fuzz(astrodeck_fuzz_inputs scenario_yaml 1500 "${_config}/scenarios")
astrodeck_add_fuzz(astrodeck_fuzz_inputs calibration_yaml 3000)
astrodeck_add_fuzz(astrodeck_fuzz_inputs session_yaml 2000)
astrodeck_add_fuzz(astrodeck_fuzz_inputs frames_csv 2000)
astrodeck_add_fuzz(astrodeck_fuzz_inputs rates_csv 2000)
astrodeck_add_fuzz(astrodeck_fuzz_inputs frame_png 2000)
astrodeck_add_fuzz(astrodeck_fuzz_wire cdr 5000)
astrodeck_add_fuzz(astrodeck_fuzz_wire mcap 300
  "${PROJECT_SOURCE_DIR}/tests/data/recordings/dock.mcap" "${PROJECT_SOURCE_DIR}/tests/data/recordings/fault.mcap")
