# Tests of the case/result contract (server/contract) and of the `shearfoil`
# command line. The CLI tests run the real built executable as a subprocess.
shearfoil_add_test(contract_test
  SOURCES parse_case_test.cpp dat_test.cpp result_json_test.cpp property_test.cpp
          wind_case_test.cpp wind_field_test.cpp run_case_test.cpp viscous_test.cpp
  LIBS shearfoil_contract)

shearfoil_add_test(contract_cli_test
  SOURCES cli_test.cpp
  LIBS shearfoil_contract)
add_dependencies(contract_cli_test shearfoil)
target_compile_definitions(contract_cli_test PRIVATE SHEARFOIL_EXE="$<TARGET_FILE:shearfoil>"
                                                   SHEARFOIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
