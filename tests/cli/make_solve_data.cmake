# ctest fixture: simulated dock and sea runs for the end-to-end pipeline tests.
#   cmake -DASTRODECK=... -DOUT=... -P make_solve_data.cmake   (from the source root)
file(REMOVE_RECURSE ${OUT}/dock ${OUT}/sea ${OUT}/sea-flexure ${OUT}/dock-real)
execute_process(COMMAND ${ASTRODECK} simulate config/scenarios/paper-dock.yaml --frames 30 --out ${OUT}/dock
                RESULT_VARIABLE dock_result)
execute_process(COMMAND ${ASTRODECK} simulate config/scenarios/at-sea.yaml --frames 80 --out ${OUT}/sea
                RESULT_VARIABLE sea_result)
# The same night after the hull has bent (A2 turned by ~1' in deck axes).
execute_process(COMMAND ${ASTRODECK} simulate config/scenarios/at-sea-flexure.yaml --frames 80 --out ${OUT}/sea-flexure
                RESULT_VARIABLE flexure_result)
# The paper's dock night at the paper's noise level, whole (16 s and 12 s).
execute_process(COMMAND ${ASTRODECK} simulate config/scenarios/paper-dock-real.yaml --out ${OUT}/dock-real
                RESULT_VARIABLE real_result)
if(NOT dock_result EQUAL 0 OR NOT sea_result EQUAL 0 OR NOT flexure_result EQUAL 0 OR NOT real_result EQUAL 0)
  message(FATAL_ERROR "astrodeck simulate failed: dock ${dock_result}, sea ${sea_result}, sea-flexure ${flexure_result}, dock-real ${real_result}")
endif()
