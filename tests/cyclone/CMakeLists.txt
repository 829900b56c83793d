# Interop with another DDS implementation (ctest -R Cyclone): a subscriber built with Cyclone
# DDS (Debian's cyclonedds-dev 0.10 and its idlc) from astrodeck's own IDL files receives the
# Fast DDS fusion service's ShipAttitude and RadarMountAttitude (test_cyclone.sh).
find_package(CycloneDDS QUIET)
set(_script ${CMAKE_CURRENT_SOURCE_DIR}/test_cyclone.sh)
if(CycloneDDS_FOUND)
  # idlc's C types of ship.idl (and common.idl, which it includes).
  idlc_generate(TARGET astrodeck_cyclone_types FILES ${PROJECT_SOURCE_DIR}/idl/common.idl ${PROJECT_SOURCE_DIR}/idl/ship.idl
    INCLUDES ${PROJECT_SOURCE_DIR}/idl)
  add_executable(astrodeck_cyclone_subscriber cyclone_subscriber.c)
  target_link_libraries(astrodeck_cyclone_subscriber PRIVATE astrodeck_cyclone_types CycloneDDS::ddsc)
  add_test(NAME Cyclone.SubscriberReceivesTheFastDdsFusedAttitudeUnchanged
    COMMAND bash ${_script} ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR} $<TARGET_FILE:astrodeck_cyclone_subscriber>)
else()
  # Not silently skipped: the test fails and says what is missing.
  message(WARNING "Cyclone DDS not found (Debian: cyclonedds-dev cyclonedds-tools; tools/setup.sh deps installs them): "
                  "the Cyclone interop test will fail")
  add_test(NAME Cyclone.SubscriberReceivesTheFastDdsFusedAttitudeUnchanged
    COMMAND bash ${_script} ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR} missing)
endif()
set_tests_properties(Cyclone.SubscriberReceivesTheFastDdsFusedAttitudeUnchanged PROPERTIES LABELS cyclone TIMEOUT 300
  SKIP_RETURN_CODE 77)
