# One folder per study (studies/<name>/<name>.cpp) and register.cpp: all compiled.
file(GLOB study_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/*.cpp)
add_library(vibroheap_studies ${study_sources} register.cpp)
target_link_libraries(vibroheap_studies PUBLIC vibroheap_framework vibroheap_transport_laws vibroheap_excitations vibroheap_initial_profiles vibroheap_contact_laws vibroheap_measurements)
target_link_libraries(vibroheap_studies PRIVATE Boost::headers)
