# Every .cpp of the folder: a new law is its own file plus one line in register.cpp.
file(GLOB transport_law_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(vibroheap_transport_laws ${transport_law_sources})
target_include_directories(vibroheap_transport_laws PUBLIC .)
target_link_libraries(vibroheap_transport_laws PUBLIC vibroheap_framework)
