# Service tests: the job store on a real SQLite file, the units of the service
# (config, Cp output, logs, metrics), and the HTTP API against the real server
# on 127.0.0.1 (in-process on an ephemeral port, or `shearfoil serve` as a
# subprocess for the crash and shutdown tests).
set(_service_test_defs SHEARFOIL_EXE="$<TARGET_FILE:shearfoil>" SHEARFOIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

shearfoil_add_test(service_job_store_test
  SOURCES job_store_test.cpp
  LIBS shearfoil_service)

shearfoil_add_test(service_units_test
  SOURCES units_test.cpp
  LIBS shearfoil_service)

shearfoil_add_test(service_api_test
  SOURCES api_test.cpp
  LIBS shearfoil_service)

shearfoil_add_test(service_sweep_api_test
  SOURCES sweep_api_test.cpp
  LIBS shearfoil_service)

shearfoil_add_test(service_fuzz_test
  SOURCES fuzz_test.cpp
  LIBS shearfoil_service)

shearfoil_add_test(service_process_test
  SOURCES process_test.cpp
  LIBS shearfoil_service)

shearfoil_add_test(service_workers_test
  SOURCES workers_test.cpp
  LIBS shearfoil_service)

# Many serve and worker processes on one PostgreSQL (each test starts a
# cluster of its own: it kills and restarts things, PostgreSQL included).
shearfoil_add_test(service_scaleout_test
  SOURCES scaleout_test.cpp
  LIBS shearfoil_service)
add_dependencies(service_scaleout_test shearfoil)

foreach(t service_scaleout_test service_job_store_test service_units_test service_api_test service_sweep_api_test service_fuzz_test
          service_process_test service_workers_test)
  target_compile_definitions(${t} PRIVATE ${_service_test_defs})
endforeach()
# These run the real executable (`shearfoil solve` for comparison, `serve` as a subprocess).
add_dependencies(service_process_test shearfoil)
add_dependencies(service_api_test shearfoil)
# The same suites again on PostgreSQL: one throw-away cluster for the whole
# run (a CTest fixture around tests/support/pg_cluster.sh), a fresh database
# per test (test_database.hpp). Test names get the prefix "pg.".
set(_pg_state "${CMAKE_CURRENT_BINARY_DIR}/pg-test")
add_test(NAME pg_cluster_start COMMAND bash "${PROJECT_SOURCE_DIR}/tests/support/pg_cluster.sh" start "${_pg_state}")
add_test(NAME pg_cluster_stop COMMAND bash "${PROJECT_SOURCE_DIR}/tests/support/pg_cluster.sh" stop "${_pg_state}")
set_tests_properties(pg_cluster_start PROPERTIES FIXTURES_SETUP pg_cluster TIMEOUT 120)
set_tests_properties(pg_cluster_stop PROPERTIES FIXTURES_CLEANUP pg_cluster)
foreach(t service_job_store_test service_api_test service_sweep_api_test service_fuzz_test service_workers_test)
  gtest_discover_tests(${t} TEST_PREFIX "pg." DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT 600 FIXTURES_REQUIRED pg_cluster
               ENVIRONMENT "SHEARFOIL_TEST_ENGINE=postgresql"
               ENVIRONMENT_MODIFICATION "SHEARFOIL_TEST_PG_URI_FILE=set:${_pg_state}/uri")
endforeach()

# `ctest -L service` runs every test of this directory (test names are the
# GoogleTest suite.test names, which do not say "service").
set_property(DIRECTORY PROPERTY LABELS service)

# Hostile and heavy use: each attack against the real server on 127.0.0.1,
# bounded in connections and time.
foreach(t hostile_connections_test hostile_jobs_test hostile_requests_test)
  shearfoil_add_test(service_${t} SOURCES ${t}.cpp LIBS shearfoil_service)
  target_compile_definitions(service_${t} PRIVATE ${_service_test_defs})
  add_dependencies(service_${t} shearfoil)
endforeach()
# Storage under hostile use (wind-field delete and quota, large reads, a full
# or locked database, keys and cursors); the engine-independent ones on
# PostgreSQL too.
shearfoil_add_test(service_hostile_storage_test SOURCES hostile_storage_test.cpp LIBS shearfoil_service)
target_compile_definitions(service_hostile_storage_test PRIVATE ${_service_test_defs})
add_dependencies(service_hostile_storage_test shearfoil)
gtest_discover_tests(service_hostile_storage_test TEST_PREFIX "pg." DISCOVERY_TIMEOUT 60
  PROPERTIES TIMEOUT 600 FIXTURES_REQUIRED pg_cluster
             ENVIRONMENT "SHEARFOIL_TEST_ENGINE=postgresql"
             ENVIRONMENT_MODIFICATION "SHEARFOIL_TEST_PG_URI_FILE=set:${_pg_state}/uri")

# Every shell block of README.md, run against the built executable and a
# real server on a free 127.0.0.1 port (see the script for what it skips).
add_test(NAME readme_commands
         COMMAND python3 "${CMAKE_CURRENT_SOURCE_DIR}/readme_commands.py" "$<TARGET_FILE:shearfoil>" "${PROJECT_SOURCE_DIR}")
set_tests_properties(readme_commands PROPERTIES TIMEOUT 1800 LABELS service)
