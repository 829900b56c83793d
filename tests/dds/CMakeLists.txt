# DDS tests: wire/core conversions, endpoint behaviour within one process, and a round trip
# of every message type between two real processes (test <-> astrodeck_dds_echo).
#
# Every participant here uses the shared-memory-only profile, so the tests send nothing on
# any network interface. Each test process picks its domain id from its pid.

set(_qos_file "${CMAKE_CURRENT_SOURCE_DIR}/../../config/qos/astrodeck_qos.xml")
get_filename_component(_qos_file "${_qos_file}" ABSOLUTE)
# test_support.hpp and the echo tool use the shared child-process helper (tests/support).
include_directories(${PROJECT_SOURCE_DIR}/tests/support/include)

# astrodeck_add_gtest (tests/support): one ctest test per TEST.
astrodeck_add_gtest(test_dds_convert
  SOURCES test_convert.cpp test_topics.cpp
  LIBS astrodeck::dds
  LABELS dds)

astrodeck_add_gtest(test_dds_endpoints
  SOURCES test_endpoints.cpp
  LIBS astrodeck::dds
  LABELS dds)
target_compile_definitions(test_dds_endpoints PRIVATE
  ASTRODECK_TEST_QOS_FILE="${_qos_file}")

# Subscribes to every topic and republishes each sample unchanged under "echo/<topic>".
add_executable(astrodeck_dds_echo dds_echo.cpp)
target_link_libraries(astrodeck_dds_echo PRIVATE astrodeck::dds astrodeck::warnings)

add_executable(test_dds_roundtrip test_roundtrip.cpp)
target_link_libraries(test_dds_roundtrip PRIVATE astrodeck::dds GTest::gtest_main
  astrodeck::warnings)
target_compile_definitions(test_dds_roundtrip PRIVATE
  ASTRODECK_TEST_QOS_FILE="${_qos_file}"
  ASTRODECK_DDS_ECHO_PATH="$<TARGET_FILE:astrodeck_dds_echo>")
add_dependencies(test_dds_roundtrip astrodeck_dds_echo)
# One ctest test: the gtest cases share the echo process.
add_test(NAME dds.RoundTrip.EveryTypeBetweenTwoProcesses COMMAND test_dds_roundtrip)
set_tests_properties(dds.RoundTrip.EveryTypeBetweenTwoProcesses PROPERTIES
  LABELS dds TIMEOUT 60)

# Live simulator: the real astrodeck executable publishing to a subscriber in the test.
astrodeck_add_gtest(test_dds_simulate_live
  SOURCES test_simulate_live.cpp
  LIBS astrodeck::dds
  LABELS dds)
target_compile_definitions(test_dds_simulate_live PRIVATE
  ASTRODECK_TEST_QOS_FILE="${_qos_file}" ASTRODECK_EXE="$<TARGET_FILE:astrodeck>")
add_dependencies(test_dds_simulate_live astrodeck)

# The per-sensor services: simulator, two astrodeck-sensor processes and this subscriber.
# The live-service tests run three to four busy processes each and count the frames they
# keep up with: never two of them at once (ctest -j2 on 2 cores).
astrodeck_add_gtest(test_dds_sensor_service
  SOURCES test_sensor_service.cpp
  LIBS astrodeck::dds astrodeck::io
  LABELS dds
  RESOURCE_LOCK live_services)
target_compile_definitions(test_dds_sensor_service PRIVATE
  ASTRODECK_TEST_QOS_FILE="${_qos_file}" ASTRODECK_EXE="$<TARGET_FILE:astrodeck>"
  ASTRODECK_SENSOR_EXE="$<TARGET_FILE:astrodeck-sensor>"
  ASTRODECK_TEST_CACHE_DIR="${CMAKE_BINARY_DIR}/test-data/cache")
add_dependencies(test_dds_sensor_service astrodeck astrodeck-sensor)

# The fusion service: simulator, two astrodeck-sensor processes, astrodeck-fusion and this
# subscriber; A2 killed and restarted.
astrodeck_add_gtest(test_dds_fusion_service
  SOURCES test_fusion_service.cpp
  LIBS astrodeck::dds astrodeck::io
  LABELS dds
  RESOURCE_LOCK live_services)
target_compile_definitions(test_dds_fusion_service PRIVATE
  ASTRODECK_TEST_QOS_FILE="${_qos_file}" ASTRODECK_EXE="$<TARGET_FILE:astrodeck>"
  ASTRODECK_SENSOR_EXE="$<TARGET_FILE:astrodeck-sensor>" ASTRODECK_FUSION_EXE="$<TARGET_FILE:astrodeck-fusion>"
  ASTRODECK_TEST_CACHE_DIR="${CMAKE_BINARY_DIR}/test-data/cache")
add_dependencies(test_dds_fusion_service astrodeck astrodeck-sensor astrodeck-fusion)

# astrodeck record / replay between real processes, and the file checked by the MCAP
# project's own reader (tools/mcap-check, Node).
astrodeck_add_gtest(test_dds_record_replay
  SOURCES test_record_replay.cpp
  LIBS astrodeck::dds astrodeck::mcap
  LABELS dds)
target_compile_definitions(test_dds_record_replay PRIVATE
  ASTRODECK_TEST_QOS_FILE="${_qos_file}" ASTRODECK_EXE="$<TARGET_FILE:astrodeck>"
  ASTRODECK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_dds_record_replay astrodeck)

# Recorded streams (tests/data/recordings, tools/make_recordings.sh) replayed by a real
# astrodeck replay into the real fusion and sensor services, their outputs recorded again.
astrodeck_add_gtest(test_dds_recorded_streams
  SOURCES test_recorded_streams.cpp
  LIBS astrodeck::dds astrodeck::io astrodeck::mcap
  LABELS dds
  RESOURCE_LOCK live_services)
target_compile_definitions(test_dds_recorded_streams PRIVATE
  ASTRODECK_TEST_QOS_FILE="${_qos_file}" ASTRODECK_EXE="$<TARGET_FILE:astrodeck>"
  ASTRODECK_SENSOR_EXE="$<TARGET_FILE:astrodeck-sensor>" ASTRODECK_FUSION_EXE="$<TARGET_FILE:astrodeck-fusion>"
  ASTRODECK_SOURCE_DIR="${PROJECT_SOURCE_DIR}" ASTRODECK_TEST_CACHE_DIR="${CMAKE_BINARY_DIR}/test-data/cache")
add_dependencies(test_dds_recorded_streams astrodeck astrodeck-sensor astrodeck-fusion)
