add_executable(astrodeck_bench_core bench_core.cpp)
target_link_libraries(astrodeck_bench_core PRIVATE astrodeck::core benchmark::benchmark_main astrodeck::warnings)

add_executable(astrodeck_bench_sky bench_sky.cpp)
target_link_libraries(astrodeck_bench_sky PRIVATE astrodeck::core benchmark::benchmark_main astrodeck::warnings)

add_executable(astrodeck_bench_render bench_render.cpp)
target_link_libraries(astrodeck_bench_render PRIVATE astrodeck::core benchmark::benchmark_main astrodeck::warnings)

add_executable(astrodeck_bench_simulator bench_simulator.cpp)
target_link_libraries(astrodeck_bench_simulator PRIVATE astrodeck::core astrodeck::io benchmark::benchmark_main astrodeck::warnings)
target_compile_definitions(astrodeck_bench_simulator PRIVATE ASTRODECK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(astrodeck_bench_attitude bench_attitude.cpp)
target_link_libraries(astrodeck_bench_attitude PRIVATE astrodeck::core benchmark::benchmark_main astrodeck::warnings)

add_executable(astrodeck_bench_extraction bench_extraction.cpp)
target_link_libraries(astrodeck_bench_extraction PRIVATE astrodeck::core benchmark::benchmark_main astrodeck::warnings)

add_executable(astrodeck_bench_identification bench_identification.cpp)
target_link_libraries(astrodeck_bench_identification PRIVATE astrodeck::core astrodeck::io astrodeck::warnings)
target_compile_definitions(astrodeck_bench_identification PRIVATE ASTRODECK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(astrodeck_bench_pipeline bench_pipeline.cpp)
target_link_libraries(astrodeck_bench_pipeline PRIVATE astrodeck::core astrodeck::io astrodeck::warnings)
target_compile_definitions(astrodeck_bench_pipeline PRIVATE ASTRODECK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(astrodeck_bench_calibration bench_calibration.cpp)
target_link_libraries(astrodeck_bench_calibration PRIVATE astrodeck::core astrodeck::io astrodeck::warnings)
target_compile_definitions(astrodeck_bench_calibration PRIVATE ASTRODECK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(astrodeck_bench_calibration_mc bench_calibration_mc.cpp)
target_link_libraries(astrodeck_bench_calibration_mc PRIVATE astrodeck::core astrodeck::io astrodeck::warnings)
target_compile_definitions(astrodeck_bench_calibration_mc PRIVATE ASTRODECK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(astrodeck_bench_fusion bench_fusion.cpp)
target_link_libraries(astrodeck_bench_fusion PRIVATE astrodeck::core astrodeck::io astrodeck::warnings)
target_compile_definitions(astrodeck_bench_fusion PRIVATE ASTRODECK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Real processes over DDS: the executables it runs are its dependencies.
add_executable(astrodeck_bench_e2e_latency bench_e2e_latency.cpp)
target_link_libraries(astrodeck_bench_e2e_latency PRIVATE astrodeck::dds astrodeck::warnings)
target_include_directories(astrodeck_bench_e2e_latency PRIVATE ${PROJECT_SOURCE_DIR}/tests/support/include)
target_compile_definitions(astrodeck_bench_e2e_latency PRIVATE ASTRODECK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  ASTRODECK_EXE="$<TARGET_FILE:astrodeck>" ASTRODECK_SENSOR_EXE="$<TARGET_FILE:astrodeck-sensor>"
  ASTRODECK_FUSION_EXE="$<TARGET_FILE:astrodeck-fusion>")
add_dependencies(astrodeck_bench_e2e_latency astrodeck astrodeck-sensor astrodeck-fusion)

add_executable(astrodeck_bench_mcap bench_mcap.cpp)
target_link_libraries(astrodeck_bench_mcap PRIVATE astrodeck::core astrodeck::mcap benchmark::benchmark_main astrodeck::warnings)

# The demo's closing table: the paper beside the live system's recordings, against truth.
add_executable(astrodeck_demo_table demo_table.cpp)
target_link_libraries(astrodeck_demo_table PRIVATE astrodeck::core astrodeck::io astrodeck::dds astrodeck::mcap astrodeck::warnings)
target_compile_definitions(astrodeck_demo_table PRIVATE ASTRODECK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The fused attitude against the Cramer-Rao bound over random ships, nights and seas.
add_executable(astrodeck_bench_fusion_mc bench_fusion_mc.cpp)
target_link_libraries(astrodeck_bench_fusion_mc PRIVATE astrodeck::core astrodeck::io astrodeck::report astrodeck::warnings)
target_compile_definitions(astrodeck_bench_fusion_mc PRIVATE ASTRODECK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Speed and scaling: per stage, stars per frame, image size, heads.
add_executable(astrodeck_bench_scaling bench_scaling.cpp)
target_link_libraries(astrodeck_bench_scaling PRIVATE astrodeck::core astrodeck::io astrodeck::warnings)
target_compile_definitions(astrodeck_bench_scaling PRIVATE ASTRODECK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
