# ctest fixture: simulated dock and sea runs for the end-to-end pipeline tests.
#   cmake -DASTRODECK=... -DOUT=... -P make_solve_data.cmake   (from the source root)
file(REMOVE_RECURSE ${OUT}/dock ${OUT}/sea)
execute_process(COMMAND ${ASTRODECK} simulate config/scenarios/paper-dock.yaml --frames 30 --out ${OUT}/dock
                RESULT_VARIABLE dock_result)
execute_process(COMMAND ${ASTRODECK} simulate config/scenarios/at-sea.yaml --frames 80 --out ${OUT}/sea
                RESULT_VARIABLE sea_result)
if(NOT dock_result EQUAL 0 OR NOT sea_result EQUAL 0)
  message(FATAL_ERROR "astrodeck simulate failed: dock ${dock_result}, sea ${sea_result}")
endif()
