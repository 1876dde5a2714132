# tests/browser/: web/ in Debian's chromium (playwright-core from npm, never a
# downloaded browser) against the real server binary on a free port; and
# proto/openapi.yaml through a real OpenAPI validator, the server's answers
# checked against it (openapi.test.mjs: @apidevtools/swagger-parser, ajv).
find_program(POND_NODE node)
find_program(POND_NPM npm)
if(NOT POND_NODE OR NOT POND_NPM OR NOT EXISTS /usr/bin/chromium)
  message(STATUS "browser tests: skipped (need node, npm and /usr/bin/chromium)")
  return()
endif()

set(_dir ${CMAKE_CURRENT_SOURCE_DIR})
set(_server_bin "")
if(TARGET pond-server)
  set(_server_bin "$<TARGET_FILE:pond-server>")
endif()

add_test(NAME browser
  COMMAND sh -c "cd '${_dir}' && { [ -d node_modules/playwright-core ] && [ -d node_modules/@apidevtools/swagger-parser ] && [ -d node_modules/ajv ] || '${POND_NPM}' ci --no-audit --no-fund; } && exec '${POND_NODE}' --test --test-concurrency=1"
  WORKING_DIRECTORY ${_dir})
set_tests_properties(browser PROPERTIES
  TIMEOUT 300
  RUN_SERIAL TRUE
  ENVIRONMENT "POND_BIN=$<TARGET_FILE:pond>;POND_SERVER_BIN=${_server_bin};POND_WEB=${PROJECT_SOURCE_DIR}/web;POND_ARTIFACTS=${CMAKE_BINARY_DIR}/browser;PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1")
