# The web console (docs/console.md) in a real headless Chromium against the
# real sightlined, with sightline-sim running a search it follows
# (console_test.py, its DevTools client cdp.py). Debian's chromium and
# python3-websocket come from scripts/install-deps. It starts servers, so it
# runs alone like the other server tests.
set(SIGHTLINE_PYTHON /usr/bin/python3 CACHE FILEPATH
    "Debian's python3, the one that sees python3-grpcio, python3-protobuf and python3-pytest")
add_test(NAME Console.Chromium
         COMMAND ${SIGHTLINE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/console_test.py
                 --sightlined $<TARGET_FILE:sightlined> --cli $<TARGET_FILE:sightline>
                 --sim $<TARGET_FILE:sightline-sim> --examples ${PROJECT_SOURCE_DIR}/examples)
set_tests_properties(Console.Chromium PROPERTIES
  LABELS integration RUN_SERIAL TRUE TIMEOUT 600 ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
