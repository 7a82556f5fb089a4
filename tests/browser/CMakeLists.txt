# Browser tests of the interactive report (label "browser"): Debian's chromium, headless, driven by
# puppeteer-core from the report's npm install (report/package.json), on
#   - the hand-made fixture run (tests/browser/fixture/run), always; fast;
#   - a real `nbv explore` run, once the CLI has the explore command (a ctest fixture runs it first).
if(NOT TARGET nbv_report)
  nbv_test_unavailable("browser tests" "the report module is not built")
  return()
endif()
find_program(NBV_CHROMIUM NAMES chromium chromium-browser PATHS /usr/bin)
if(NOT NBV_CHROMIUM)
  nbv_test_unavailable("browser tests" "chromium not found")
  return()
endif()
if(NOT NBV_NODE)
  nbv_test_unavailable("browser tests" "node not found")
  return()
endif()

set(_out ${CMAKE_CURRENT_BINARY_DIR})
set(_test ${CMAKE_CURRENT_SOURCE_DIR}/report_browser_test.mjs)
set(_fixture ${CMAKE_CURRENT_SOURCE_DIR}/fixture/run)

# The fixture's report is written by a small tool on the library (independent of the CLI, which
# links every module); the real run's report is written by `nbv explore` itself.
add_executable(nbv_write_report write_report.cpp)
target_link_libraries(nbv_write_report PRIVATE nbv::report)
nbv_set_warnings(nbv_write_report)
add_test(NAME browser_fixture_setup
  COMMAND ${CMAKE_COMMAND} -E env NBV_DATA_DIR=${NBV_SOURCE_DATA_DIR}
          sh -c "rm -rf '${_out}/fixture_run' && cp -r '${_fixture}' '${_out}/fixture_run' && '$<TARGET_FILE:nbv_write_report>' '${_out}/fixture_run'")
set_tests_properties(browser_fixture_setup PROPERTIES FIXTURES_SETUP nbv_browser_fixture LABELS browser)
add_test(NAME browser_report_fixture
  COMMAND ${NBV_NODE} ${_test} ${NBV_REPORT_NPM_DIR} ${_out}/fixture_run ${_out}/report_fixture.png ${NBV_CHROMIUM})
set_tests_properties(browser_report_fixture PROPERTIES FIXTURES_REQUIRED nbv_browser_fixture LABELS browser TIMEOUT 240)

if(NOT TARGET nbv)
  nbv_test_unavailable("browser test of a real run" "the nbv CLI is not built (NBV_BUILD_APPS=OFF)")
else()
  # A real exploration run, when the CLI has `explore`.
  if(EXISTS ${PROJECT_SOURCE_DIR}/apps/nbv/cmd_explore.cpp)
    # The integration test's small scene and fast config when they exist, else the default scene.
    if(EXISTS ${PROJECT_SOURCE_DIR}/tests/data/scene_small.yaml AND EXISTS ${PROJECT_SOURCE_DIR}/tests/data/config_fast.yaml)
      set(_args --scene ${PROJECT_SOURCE_DIR}/tests/data/scene_small.yaml --config ${PROJECT_SOURCE_DIR}/tests/data/config_fast.yaml)
    else()
      set(_args --scene shelf_cabinet --seed 1)
    endif()
    list(APPEND _args --quiet)
    # -DNBV_BROWSER_EXPLORE_ARGS="..." (a ;-list) replaces them.
    if(NBV_BROWSER_EXPLORE_ARGS)
      set(_args ${NBV_BROWSER_EXPLORE_ARGS})
    endif()
    add_test(NAME browser_explore_setup
      COMMAND ${CMAKE_COMMAND} -E env NBV_DATA_DIR=${NBV_SOURCE_DATA_DIR} NBV_CACHE_DIR=${_out}/oracle_cache
              sh -c "rm -rf '${_out}/browser_run' && exec \"$0\" \"$@\""
              $<TARGET_FILE:nbv> explore ${_args} --out ${_out}/browser_run)
    set_tests_properties(browser_explore_setup PROPERTIES FIXTURES_SETUP nbv_browser_explore LABELS browser TIMEOUT 900)
    add_test(NAME browser_report_explore
      COMMAND ${NBV_NODE} ${_test} ${NBV_REPORT_NPM_DIR} ${_out}/browser_run ${_out}/report_explore.png ${NBV_CHROMIUM})
    set_tests_properties(browser_report_explore PROPERTIES FIXTURES_REQUIRED nbv_browser_explore LABELS browser TIMEOUT 300)
  endif()
  # The comparison page of a real `nbv compare`: a tiny grid (small scene, fast config, 2
  # strategies x 2 seeds, so each curve has a band).
  add_test(NAME browser_compare_setup
    COMMAND ${CMAKE_COMMAND} -E env NBV_DATA_DIR=${NBV_SOURCE_DATA_DIR}
            sh -c "rm -rf '${_out}/compare_grid' && exec \"$0\" \"$@\""
            $<TARGET_FILE:nbv> compare --scenes ${PROJECT_SOURCE_DIR}/tests/data/scene_small.yaml
            --strategies default,per_pixel --seeds 1-2 --config ${PROJECT_SOURCE_DIR}/tests/data/config_fast.yaml
            --out ${_out}/compare_grid)
  set_tests_properties(browser_compare_setup PROPERTIES FIXTURES_SETUP nbv_browser_compare LABELS browser TIMEOUT 900)
  add_test(NAME browser_compare_page
    COMMAND ${NBV_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/compare_browser_test.mjs ${NBV_REPORT_NPM_DIR} ${_out}/compare_grid
            ${_out}/compare_page.png ${NBV_CHROMIUM})
  set_tests_properties(browser_compare_page PROPERTIES FIXTURES_REQUIRED nbv_browser_compare LABELS browser TIMEOUT 300)
endif()

# `nbv human` driven by a scripted person (docs/HUMAN.md): places a view by dragging the gizmo (one
# far placement refused with its reason), then picks by a rule in the assisted and the
# blind condition; the run equals `nbv explore`'s; a refused choice; a closed tab resumes.
if(TARGET nbv)
  add_test(NAME browser_human
    COMMAND ${CMAKE_COMMAND} -E env NBV_DATA_DIR=${NBV_SOURCE_DATA_DIR}
            ${NBV_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/human_browser_test.mjs ${NBV_REPORT_NPM_DIR} $<TARGET_FILE:nbv>
            ${PROJECT_SOURCE_DIR}/tests/data/scene_small.yaml ${PROJECT_SOURCE_DIR}/tests/data/config_fast.yaml
            ${_out}/human ${NBV_CHROMIUM} ${_out}/human_page.png)
  set_tests_properties(browser_human PROPERTIES LABELS browser TIMEOUT 600 RUN_SERIAL TRUE)
endif()
