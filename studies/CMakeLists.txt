add_library(vibroheap_studies
  excitation_trace/excitation_trace.cpp
  register.cpp)
target_link_libraries(vibroheap_studies PUBLIC vibroheap_framework)
