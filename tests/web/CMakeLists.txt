# The web page in a real browser: ui.test.mjs (node's built-in test runner,
# playwright-core driving Debian's /usr/bin/chromium) against the real
# `shearfoil serve`. Skipped, with the reason printed, when chromium or the
# npm dependencies (`npm install` in this folder; scripts/setup.sh does it)
# are missing; node itself is required.
find_program(SHEARFOIL_NODE node REQUIRED)

add_test(NAME web_ui
  COMMAND sh -c "if [ ! -x /usr/bin/chromium ]; then echo 'SKIP: /usr/bin/chromium is missing (apt-get install chromium)'; exit 77; fi; \
if [ ! -d node_modules/playwright-core ]; then echo 'SKIP: tests/web/node_modules is missing (npm install in tests/web)'; exit 77; fi; \
exec \"$0\" --test ui.test.mjs" "${SHEARFOIL_NODE}"
  WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}")
set_tests_properties(web_ui PROPERTIES
  ENVIRONMENT "SHEARFOIL_BIN=$<TARGET_FILE:shearfoil>"
  SKIP_RETURN_CODE 77
  TIMEOUT 240
  LABELS "web")

# The page's pure modules (case builder, schema defaults, plot helpers) in
# node alone: no browser and no npm packages, so it runs wherever node does.
add_test(NAME web_unit
  COMMAND "${SHEARFOIL_NODE}" --test unit.test.mjs
  WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}")
set_tests_properties(web_unit PROPERTIES
  ENVIRONMENT "SHEARFOIL_BIN=$<TARGET_FILE:shearfoil>"
  TIMEOUT 60
  LABELS "web")
