# DDS Security (ctest -R Security): make_security.sh's PKI and signed documents, the services
# with their identities, and astrodeck_security_probe as the intruder (test_security.sh).
add_executable(astrodeck_security_probe security_probe.cpp)
target_link_libraries(astrodeck_security_probe PRIVATE astrodeck::dds astrodeck::warnings)

set(_script ${CMAKE_CURRENT_SOURCE_DIR}/test_security.sh)
foreach(_case IN ITEMS
    "AnUnauthenticatedParticipantReceivesNothingAndIsNotHeard unauthenticated"
    "AnIdentityWithoutPermissionCannotPublishShipAttitudeCommandsOrAnotherHeadsTopics unpermitted"
    "ATamperedOrExpiredPermissionsDocumentIsRefusedNamingTheReason documents")
  separate_arguments(_parts UNIX_COMMAND "${_case}")
  list(GET _parts 0 _name)
  list(GET _parts 1 _mode)
  add_test(NAME Security.${_name} COMMAND bash ${_script} ${_mode} ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
  set_tests_properties(Security.${_name} PROPERTIES LABELS security TIMEOUT 300)
endforeach()
