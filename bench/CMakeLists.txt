add_executable(astrodeck_bench_core bench_core.cpp)
target_link_libraries(astrodeck_bench_core PRIVATE astrodeck::core benchmark::benchmark_main astrodeck::warnings)
