# deploy/install.sh into a staging root and the systemd units checked by systemd-analyze.
add_test(NAME Deploy.InstallIntoAStagingRootAndVerifyTheUnits
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_deploy.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(Deploy.InstallIntoAStagingRootAndVerifyTheUnits PROPERTIES LABELS deploy TIMEOUT 120)
