# The multi-host test (ctest -R MultiHost): network namespaces, veth pairs and a bridge stand
# in for the A1, A2, fusion and consumer computers (test_multihost.sh). Needs root; skipped
# (exit 77) otherwise. Runs the real services; about 1.5 minutes per discovery mode.
add_executable(astrodeck_attitude_consumer attitude_consumer.cpp)
target_link_libraries(astrodeck_attitude_consumer PRIVATE astrodeck::dds astrodeck::warnings)

set(_script ${CMAKE_CURRENT_SOURCE_DIR}/test_multihost.sh)
add_test(NAME MultiHost.DockCalibration COMMAND bash ${_script} calibrate ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(MultiHost.DockCalibration PROPERTIES LABELS multihost TIMEOUT 300
  FIXTURES_SETUP multihost_calibration)
foreach(_mode IN ITEMS SimpleDiscovery DiscoveryServer)
  if(_mode STREQUAL "SimpleDiscovery")
    set(_arg simple)
  else()
    set(_arg ds)
  endif()
  add_test(NAME MultiHost.${_mode}.FusedSingleFusedAcrossALinkOutage
    COMMAND bash ${_script} ${_arg} ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
  # RESOURCE_LOCK: the two modes never run at once (each loads the two cores with the
  # simulator and three services; the checks are event-driven, but a 12 s outage is a 12 s outage).
  set_tests_properties(MultiHost.${_mode}.FusedSingleFusedAcrossALinkOutage PROPERTIES LABELS multihost
    TIMEOUT 400 SKIP_RETURN_CODE 77 FIXTURES_REQUIRED multihost_calibration RESOURCE_LOCK multihost)
endforeach()
