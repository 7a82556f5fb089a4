# The interactive report (issue 6). Its HTML/JS/CSS live in report/; three.js, OrbitControls and
# esbuild come from npm (report/package-lock.json), installed into the build tree by `npm ci` and
# bundled into one script that is compiled into the library (report_assets.cpp).
nbv_dependency(simulation ZLIB)
find_program(NBV_NPM npm)
find_program(NBV_NODE node)
if(NOT NBV_NPM OR NOT NBV_NODE)
  message(FATAL_ERROR "the report module needs Node.js and npm (scripts/setup.sh installs them)")
endif()

set(_src ${PROJECT_SOURCE_DIR}/report)
set(NBV_REPORT_NPM_DIR ${CMAKE_BINARY_DIR}/report-npm CACHE INTERNAL "npm install of report/package.json")
set(_npm ${NBV_REPORT_NPM_DIR})
set(_gen ${CMAKE_CURRENT_BINARY_DIR}/generated)
file(MAKE_DIRECTORY ${_gen} ${_npm})

# npm ci into the build tree (the source tree stays clean; every build dir has its own copy).
add_custom_command(
  OUTPUT ${_npm}/node_modules/three/build/three.module.js ${_npm}/node_modules/.bin/esbuild
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_npm}
  COMMAND ${CMAKE_COMMAND} -E copy ${_src}/package.json ${_src}/package-lock.json ${_npm}/
  COMMAND ${NBV_NPM} ci --no-audit --no-fund --loglevel=error
  COMMAND ${CMAKE_COMMAND} -E touch ${_npm}/node_modules/three/build/three.module.js
  WORKING_DIRECTORY ${_npm}
  DEPENDS ${_src}/package.json ${_src}/package-lock.json
  COMMENT "npm ci for the report (three.js, esbuild, puppeteer-core)"
  VERBATIM)
add_custom_target(nbv_report_npm DEPENDS ${_npm}/node_modules/three/build/three.module.js)

# One page: esbuild bundles ENTRY (and what it imports: the JS files after FUNCTION) into
# NAME.bundle.js; embed.mjs inlines it and the stylesheets CSS (a list) into TEMPLATE as
# NAME_assets.cpp, whose FUNCTION() returns the page.
function(nbv_report_page NAME ENTRY TEMPLATE CSS FUNCTION)
  add_custom_command(
    OUTPUT ${_gen}/${NAME}.bundle.js
    COMMAND ${CMAKE_COMMAND} -E env NODE_PATH=${_npm}/node_modules
            ${_npm}/node_modules/.bin/esbuild ${ENTRY} --bundle --format=iife --minify
            --target=es2020 --legal-comments=eof --log-level=warning --outfile=${_gen}/${NAME}.bundle.js
    DEPENDS ${ARGN} ${_npm}/node_modules/three/build/three.module.js
    COMMENT "Bundling the ${NAME} page's script (esbuild)"
    VERBATIM)
  string(REPLACE ";" "," _css_arg "${CSS}")
  add_custom_command(
    OUTPUT ${_gen}/${NAME}_assets.cpp
    COMMAND ${NBV_NODE} ${_src}/tools/embed.mjs ${TEMPLATE} ${_css_arg} ${_gen}/${NAME}.bundle.js
            ${_gen}/${NAME}_assets.cpp ${FUNCTION}
    DEPENDS ${_src}/tools/embed.mjs ${TEMPLATE} ${CSS} ${_gen}/${NAME}.bundle.js
    COMMENT "Inlining the ${NAME} page's template into ${NAME}_assets.cpp"
    VERBATIM)
endfunction()

# The report (three.js included).
nbv_report_page(report ${_src}/src/main.js ${_src}/src/template.html "${_src}/src/style.css" reportTemplate
                ${_src}/src/main.js ${_src}/src/data.js ${_src}/src/plots.js ${_src}/src/human.js)
# The comparison page of `nbv compare`: its own entry over the same plots.js and data.js, the
# report's stylesheet plus compare.css.
nbv_report_page(compare ${_src}/src/compare.js ${_src}/src/compare_template.html
                "${_src}/src/style.css;${_src}/src/compare.css" compareTemplate
                ${_src}/src/compare.js ${_src}/src/data.js ${_src}/src/plots.js)

nbv_add_module(report
  SOURCES src/report.cpp src/compare_page.cpp src/encode.cpp ${_gen}/report_assets.cpp ${_gen}/compare_assets.cpp
  PUBLIC_DEPS nbv::core
  PRIVATE_DEPS nbv::scene nbv::io nlohmann_json::nlohmann_json ZLIB::ZLIB
  EXPORT_SET simulation)
target_include_directories(nbv_report PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
