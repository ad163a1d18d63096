# `import vibroheap` (docs/python.md): the C++ core as the extension _vibroheap, next to the pure-Python
# package, both in build/python/vibroheap, so that PYTHONPATH=build/python is the whole set-up.
set(PYBIND11_FINDPYTHON ON)
set(Python_EXECUTABLE ${VIBROHEAP_PYTHON})
find_package(pybind11 2.10 CONFIG REQUIRED)
# NO_EXTRAS: no link-time optimisation (its serial LTRANS warning would fail a -Werror build).
pybind11_add_module(_vibroheap NO_EXTRAS module.cpp)
target_link_libraries(_vibroheap PRIVATE vibroheap_plugins)
# A sweep's points run as `vibroheap` processes: this build's CLI unless $VIBROHEAP_BINARY says otherwise.
target_compile_definitions(_vibroheap PRIVATE VIBROHEAP_CLI_PATH="$<TARGET_FILE:vibroheap>")
add_dependencies(_vibroheap vibroheap)
set(vibroheap_python_dir ${CMAKE_BINARY_DIR}/python/vibroheap)
set_target_properties(_vibroheap PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${vibroheap_python_dir})

file(GLOB python_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/vibroheap/*.py)
set(python_copies)
foreach(source ${python_sources})
  get_filename_component(name ${source} NAME)
  add_custom_command(OUTPUT ${vibroheap_python_dir}/${name} COMMAND ${CMAKE_COMMAND} -E copy ${source} ${vibroheap_python_dir}/${name}
                     DEPENDS ${source} COMMENT "python package: ${name}")
  list(APPEND python_copies ${vibroheap_python_dir}/${name})
endforeach()
add_custom_target(vibroheap_python ALL DEPENDS ${python_copies} _vibroheap)
