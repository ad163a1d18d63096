include(GoogleTest)

# One executable per test folder; each file's first comment names the requirement it protects.
function(vibroheap_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    VIBROHEAP_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    VIBROHEAP_BINARY="$<TARGET_FILE:vibroheap>"
    VIBROHEAP_TEST_PYTHON="${VIBROHEAP_PYTHON}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

vibroheap_test(unit_tests
  SOURCES unit/registry_contract_test.cpp unit/study_file_test.cpp unit/output_file_test.cpp unit/sweep_test.cpp unit/thread_team_test.cpp
  LIBS vibroheap_plugins)
vibroheap_test(excitation_tests
  SOURCES excitation/excitation_test.cpp
  LIBS vibroheap_plugins vibroheap_excitations)
vibroheap_test(cli_tests
  SOURCES cli/cli_test.cpp cli/dem_heap_test.cpp cli/reliability_test.cpp cli/ensemble_test.cpp cli/lammps_engine_test.cpp
          cli/security_test.cpp
  LIBS vibroheap_framework)
add_dependencies(cli_tests vibroheap)
add_dependencies(unit_tests vibroheap)
vibroheap_test(continuum_tests
  SOURCES continuum/analytic_test.cpp continuum/steady_and_singular_test.cpp continuum/jacobian_test.cpp
  LIBS vibroheap_framework vibroheap_transport_laws vibroheap_excitations)
vibroheap_test(terrain_tests
  SOURCES terrain/terrain_solver_test.cpp terrain/raster_test.cpp
  LIBS vibroheap_framework vibroheap_transport_laws vibroheap_excitations Boost::headers)
vibroheap_test(analysis_tests
  SOURCES analysis/estimators_test.cpp analysis/csv_test.cpp analysis/shear_band_test.cpp
  LIBS vibroheap_plugins vibroheap_transport_laws vibroheap_excitations)
vibroheap_test(fitting_tests
  SOURCES fitting/fitting_test.cpp fitting/dynamic_models_test.cpp fitting/generic_fit_test.cpp
  LIBS vibroheap_plugins vibroheap_transport_laws vibroheap_excitations)
vibroheap_test(lammps_tests
  SOURCES lammps/lammps_test.cpp
  LIBS vibroheap_plugins)
vibroheap_test(physics_tests
  SOURCES physics/dem_contact_test.cpp physics/dem_engine_test.cpp physics/dem_measurement_test.cpp
          ${CMAKE_SOURCE_DIR}/docs/examples/centre_of_mass.cpp
  LIBS vibroheap_plugins vibroheap_contact_loop)

# Issue 13: seeded mutations of every input, fed to validate, analyze, fit, plot and resume inside
# one process (tests/fuzz/fuzz.py, fuzz_runner.cpp); the longer run is bench/fuzz.sh N.
add_executable(fuzz_runner fuzz/fuzz_runner.cpp)
target_link_libraries(fuzz_runner PRIVATE vibroheap_cli)
add_dependencies(fuzz_runner vibroheap)
add_test(NAME Fuzz.SeededMutationsOfEveryInputExitWithADocumentedCode
         COMMAND ${VIBROHEAP_PYTHON} ${CMAKE_SOURCE_DIR}/tests/fuzz/fuzz.py --binary $<TARGET_FILE:vibroheap>
                 --runner $<TARGET_FILE:fuzz_runner> --cases 2500 --seed 1 --timeout 60)
set_tests_properties(Fuzz.SeededMutationsOfEveryInputExitWithADocumentedCode PROPERTIES TIMEOUT 300)

# Issue 17: every number a continuum-side study README quotes is its run's /summary at the printed
# precision (tests/readme/check_readme_numbers.py runs the README's own commands).
foreach(study continuum_relaxation roering_vs_ndt random_walk itokawa_crater fit_lab_data excitation_trace continuum_sweep
              terrain_crater_on_slope)
  add_test(NAME ReadmeNumbers.${study}
           COMMAND ${VIBROHEAP_PYTHON} ${CMAKE_SOURCE_DIR}/tests/readme/check_readme_numbers.py $<TARGET_FILE:vibroheap>
                   ${CMAKE_SOURCE_DIR}/studies/${study}/README.md)
  set_tests_properties(ReadmeNumbers.${study} PROPERTIES TIMEOUT 300)
endforeach()

# Issue 39: `import vibroheap` (python/) against the CLI's numbers, with pytest on Debian's python3.
add_test(NAME Python.Api COMMAND ${VIBROHEAP_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_SOURCE_DIR}/tests/python)
set_tests_properties(Python.Api PROPERTIES TIMEOUT 300
                     ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;VIBROHEAP_SOURCE_DIR=${CMAKE_SOURCE_DIR};VIBROHEAP_BINARY=$<TARGET_FILE:vibroheap>")
# The notebook tutorial, executed from top to bottom (Debian's nbclient and ipykernel); it is kept stripped.
add_test(NAME Python.Tutorial COMMAND ${VIBROHEAP_PYTHON} ${CMAKE_SOURCE_DIR}/tests/python/run_notebook.py
                                      ${CMAKE_SOURCE_DIR}/docs/examples/tutorial.ipynb)
set_tests_properties(Python.Tutorial PROPERTIES TIMEOUT 600
                     ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;VIBROHEAP_SOURCE_DIR=${CMAKE_SOURCE_DIR};VIBROHEAP_BINARY=$<TARGET_FILE:vibroheap>")
