add_library(vibroheap_studies
  continuum_relaxation/continuum_relaxation.cpp
  excitation_trace/excitation_trace.cpp
  register.cpp)
target_link_libraries(vibroheap_studies PUBLIC vibroheap_framework)
