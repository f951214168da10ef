# The service layer: JSON <-> solver types (contract/), the job store, workers and
# HTTP routes (service/), and the one executable `shearfoil` (main.cpp and its
# subcommands in cli/).
find_package(nlohmann_json 3.11 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(spdlog REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
pkg_check_modules(LIBPQ REQUIRED IMPORTED_TARGET libpq)  # the PostgreSQL job store engine

set(SHEARFOIL_VALIJSON_DIR "${PROJECT_SOURCE_DIR}/.deps/valijson/usr/include"
    CACHE PATH "Directory holding valijson/ headers (scripts/setup.sh extracts them)")
if(NOT EXISTS "${SHEARFOIL_VALIJSON_DIR}/valijson/validator.hpp")
  message(FATAL_ERROR "valijson headers not found in ${SHEARFOIL_VALIJSON_DIR}: run scripts/setup.sh")
endif()

# Files under web/ and schema/ are embedded in the executable at build time.
# These are data, not sources: the glob (re-checked at every build through
# CONFIGURE_DEPENDS) picks up a file the page or the schemas add.
file(GLOB_RECURSE SHEARFOIL_ASSET_FILES CONFIGURE_DEPENDS
     "${PROJECT_SOURCE_DIR}/web/*" "${PROJECT_SOURCE_DIR}/schema/*")
# The validator compiles copies of the two schemas without their descriptions
# (validation/*.schema.json among the assets; see contract/strip_schema.cpp).
add_executable(shearfoil_strip_schema contract/strip_schema.cpp)
target_link_libraries(shearfoil_strip_schema PRIVATE nlohmann_json::nlohmann_json)
set(SHEARFOIL_VALIDATION_DIR "${CMAKE_CURRENT_BINARY_DIR}/validation")
set(SHEARFOIL_VALIDATION_SCHEMAS "")
foreach(s case result)
  set(out "${SHEARFOIL_VALIDATION_DIR}/${s}.schema.json")
  add_custom_command(
    OUTPUT "${out}"
    COMMAND ${CMAKE_COMMAND} -E make_directory "${SHEARFOIL_VALIDATION_DIR}"
    COMMAND shearfoil_strip_schema "${PROJECT_SOURCE_DIR}/schema/${s}.schema.json" "${out}"
    DEPENDS shearfoil_strip_schema "${PROJECT_SOURCE_DIR}/schema/${s}.schema.json"
    COMMENT "Stripping the descriptions of schema/${s}.schema.json for the validator")
  list(APPEND SHEARFOIL_VALIDATION_SCHEMAS "${out}")
endforeach()
set(SHEARFOIL_ASSETS_CPP "${CMAKE_CURRENT_BINARY_DIR}/embedded_assets.cpp")
add_custom_command(
  OUTPUT "${SHEARFOIL_ASSETS_CPP}"
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -DOUT=${SHEARFOIL_ASSETS_CPP}
          -DGENERATED=${CMAKE_CURRENT_BINARY_DIR} -P "${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake"
  DEPENDS ${SHEARFOIL_ASSET_FILES} ${SHEARFOIL_VALIDATION_SCHEMAS} "${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake"
  COMMENT "Embedding web/ and schema/")

add_library(shearfoil_contract STATIC
  contract/case_json.cpp
  contract/cost_model.cpp
  contract/dat_file.cpp
  contract/shape_dat.cpp
  contract/result_json.cpp
  contract/run_case.cpp
  contract/schema_check.cpp
  contract/wind_field.cpp
  contract/viscous_json.cpp
  "${SHEARFOIL_ASSETS_CPP}")
target_include_directories(shearfoil_contract PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_include_directories(shearfoil_contract SYSTEM PRIVATE "${SHEARFOIL_VALIJSON_DIR}")
target_link_libraries(shearfoil_contract PUBLIC shearfoil_solver nlohmann_json::nlohmann_json)
target_compile_definitions(shearfoil_contract PRIVATE SHEARFOIL_VERSION="${PROJECT_VERSION}")

# The HTTP routes are one file per resource (api_*.cpp) around the route table
# of http_api.cpp.
find_package(Threads REQUIRED)
# Cp tables and CSV from a result document: plain JSON and text, shared by the
# service's routes and `shearfoil solve --cp-csv` (which must not pull in the
# HTTP stack).
add_library(shearfoil_cp_output STATIC service/cp_output.cpp)
target_include_directories(shearfoil_cp_output PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(shearfoil_cp_output PUBLIC nlohmann_json::nlohmann_json)

add_library(shearfoil_service STATIC
  service/api_jobs.cpp
  service/api_operations.cpp
  service/api_results.cpp
  service/api_support.cpp
  service/api_sweeps.cpp
  service/api_wind_fields.cpp
  service/api_plots.cpp
  service/browser_guard.cpp
  service/config.cpp
  service/connections.cpp
  service/http_api.cpp
  service/job_store.cpp
  service/job_store_postgres.cpp
  service/job_store_sqlite.cpp
  service/logging.cpp
  service/metrics.cpp
  service/pg.cpp
  service/problem.cpp
  service/service.cpp
  service/stored_wind_fields.cpp
  service/svg_plot.cpp
  service/workers.cpp)
target_include_directories(shearfoil_service PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(shearfoil_service PUBLIC shearfoil_contract shearfoil_cp_output SQLite::SQLite3
                      spdlog::spdlog PkgConfig::HTTPLIB PkgConfig::LIBPQ Threads::Threads)

# The executable: main.cpp dispatches to one file per subcommand (cli/). It
# links only the contract (solver, JSON, schemas): `shearfoil solve` maps
# neither cpp-httplib nor OpenSSL. `shearfoil serve` replaces its process image
# (execv, same pid, stdio and signals) with the sibling executable
# `shearfoil-serve`, which holds the HTTP service; building `shearfoil` builds
# both, and both must be installed in the same directory.
add_executable(shearfoil_serve service/serve_main.cpp)
set_target_properties(shearfoil_serve PROPERTIES OUTPUT_NAME shearfoil-serve)
target_link_libraries(shearfoil_serve PRIVATE shearfoil_service)

add_executable(shearfoil
  main.cpp
  cli/cli_io.cpp
  cli/schema_command.cpp
  cli/serve_command.cpp
  cli/solve_command.cpp
  cli/wind_field_command.cpp)
target_link_libraries(shearfoil PRIVATE shearfoil_contract shearfoil_cp_output)
add_dependencies(shearfoil shearfoil_serve)
# A static `shearfoil`: one `solve` is a whole process, and a dynamically linked
# one spends about as many instructions in the loader (mapping and relocating
# libstdc++, libm, libgcc_s, libc) as in its own start-up. It uses nothing that
# static glibc cannot do (no name service, no dlopen). Off with the sanitizers
# (their runtimes are shared libraries).
option(SHEARFOIL_STATIC_CLI "Link the shearfoil command line statically (no dynamic loader at start-up)" ON)
if(SHEARFOIL_STATIC_CLI AND NOT SHEARFOIL_SANITIZE)
  target_link_options(shearfoil PRIVATE -static)
endif()
target_compile_definitions(shearfoil PRIVATE SHEARFOIL_VERSION="${PROJECT_VERSION}")
