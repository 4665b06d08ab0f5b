# Benchmarks are programs, not tests: built with the C++ package, run by benchmarks/*.py.
add_executable(estimator_step_bench estimator_step_bench.cpp)
target_link_libraries(estimator_step_bench PRIVATE tyrefric::core tyrefric_warnings)
add_executable(candump_read_bench candump_read_bench.cpp)
target_link_libraries(candump_read_bench PRIVATE tyrefric::core tyrefric_warnings)
