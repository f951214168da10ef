# The service layer: JSON <-> solver types (contract/), the job store, workers and
# HTTP routes (service/), and the one executable `shearfoil` (main.cpp).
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
file(GLOB_RECURSE SHEARFOIL_ASSET_FILES CONFIGURE_DEPENDS
     "${PROJECT_SOURCE_DIR}/web/*" "${PROJECT_SOURCE_DIR}/schema/*")
set(SHEARFOIL_ASSETS_CPP "${CMAKE_CURRENT_BINARY_DIR}/embedded_assets.cpp")
add_custom_command(
  OUTPUT "${SHEARFOIL_ASSETS_CPP}"
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -DOUT=${SHEARFOIL_ASSETS_CPP}
          -P "${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake"
  DEPENDS ${SHEARFOIL_ASSET_FILES} "${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake"
  COMMENT "Embedding web/ and schema/")

file(GLOB SHEARFOIL_CONTRACT_SOURCES CONFIGURE_DEPENDS contract/*.cpp)
add_library(shearfoil_contract STATIC ${SHEARFOIL_CONTRACT_SOURCES} "${SHEARFOIL_ASSETS_CPP}")
target_include_directories(shearfoil_contract PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_include_directories(shearfoil_contract SYSTEM PRIVATE "${SHEARFOIL_VALIJSON_DIR}")
target_link_libraries(shearfoil_contract PUBLIC shearfoil_solver nlohmann_json::nlohmann_json)
target_compile_definitions(shearfoil_contract PRIVATE SHEARFOIL_VERSION="${PROJECT_VERSION}")

file(GLOB SHEARFOIL_SERVICE_SOURCES CONFIGURE_DEPENDS service/*.cpp)
if(SHEARFOIL_SERVICE_SOURCES)
  add_library(shearfoil_service STATIC ${SHEARFOIL_SERVICE_SOURCES})
  target_include_directories(shearfoil_service PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
  target_link_libraries(shearfoil_service PUBLIC shearfoil_contract SQLite::SQLite3
                        spdlog::spdlog PkgConfig::HTTPLIB PkgConfig::LIBPQ)
  set(SHEARFOIL_SERVICE_LIB shearfoil_service)
  find_package(Threads REQUIRED)
  target_link_libraries(shearfoil_service PUBLIC Threads::Threads)
endif()

add_executable(shearfoil main.cpp)
target_link_libraries(shearfoil PRIVATE shearfoil_contract ${SHEARFOIL_SERVICE_LIB})
if(SHEARFOIL_SERVICE_LIB)
  target_compile_definitions(shearfoil PRIVATE SHEARFOIL_HAVE_SERVICE=1)
endif()
target_compile_definitions(shearfoil PRIVATE SHEARFOIL_VERSION="${PROJECT_VERSION}")
