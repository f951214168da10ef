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

foreach(t service_job_store_test service_units_test service_api_test service_sweep_api_test service_fuzz_test
          service_process_test service_workers_test)
  target_compile_definitions(${t} PRIVATE ${_service_test_defs})
endforeach()
# These run the real executable (`shearfoil solve` for comparison, `serve` as a subprocess).
add_dependencies(service_process_test shearfoil)
add_dependencies(service_api_test shearfoil)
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
