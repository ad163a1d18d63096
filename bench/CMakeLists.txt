# Benchmarks: run by hand (see bench/README.md), never timed in the test suite.
add_executable(continuum_relaxation_bench continuum_relaxation_bench.cpp)
target_link_libraries(continuum_relaxation_bench PRIVATE vibroheap_framework vibroheap_transport_laws vibroheap_excitations)
