# Benchmarks: run by hand (see bench/README.md), never timed in the test suite.
add_executable(continuum_relaxation_bench continuum_relaxation_bench.cpp)
target_link_libraries(continuum_relaxation_bench PRIVATE vibroheap_framework vibroheap_transport_laws vibroheap_excitations)
add_executable(fit_bench fit_bench.cpp)
target_link_libraries(fit_bench PRIVATE vibroheap_plugins)
target_compile_definitions(fit_bench PRIVATE VIBROHEAP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_executable(dem_bench dem_bench.cpp)
target_link_libraries(dem_bench PRIVATE vibroheap_plugins)
