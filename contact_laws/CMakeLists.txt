file(GLOB contact_law_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(vibroheap_contact_laws ${contact_law_sources})
target_include_directories(vibroheap_contact_laws PUBLIC .)
target_link_libraries(vibroheap_contact_laws PUBLIC vibroheap_framework PRIVATE vibroheap_contact_loop)
