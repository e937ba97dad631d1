# lib/report: unit tests (input detection, PLY reading, bad input, the written folder) and
# the browser test (labelled `browser`): a small eval + its fused clouds -> probgrasp
# report -> headless Chromium (Debian's chromium; it must be installed: the test fails
# otherwise, see tools/install-deps.sh).
file(GLOB REPORT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
probgrasp_add_test(NAME test_report SOURCES ${REPORT_TESTS}
  DEPS probgrasp::report probgrasp::grasp probgrasp::fusion probgrasp::core nlohmann_json::nlohmann_json)
if(TARGET probgrasp)
  add_test(NAME report_browser
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/browser_test.py
            --cli $<TARGET_FILE:probgrasp> --work ${PROJECT_BINARY_DIR}/test-tmp/report_browser)
  set_tests_properties(report_browser PROPERTIES LABELS browser TIMEOUT 900
    ENVIRONMENT "PROBGRASP_CACHE_DIR=${PROJECT_BINARY_DIR}/test-cache")
endif()
