# Every plugin library behind one registry, and the `vibroheap` executable.
add_library(vibroheap_plugins plugins.cpp)
target_link_libraries(vibroheap_plugins PUBLIC
  vibroheap_framework vibroheap_contact_laws vibroheap_excitations vibroheap_initial_profiles vibroheap_transport_laws vibroheap_analyses vibroheap_measurements
  vibroheap_fitting vibroheap_studies)

add_library(vibroheap_cli cli.cpp)
target_link_libraries(vibroheap_cli PUBLIC vibroheap_plugins PRIVATE CLI11::CLI11)

add_executable(vibroheap main.cpp)
target_link_libraries(vibroheap PRIVATE vibroheap_cli)
set_target_properties(vibroheap PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
