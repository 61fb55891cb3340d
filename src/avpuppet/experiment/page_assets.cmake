# Compiles the experiment's page and the npm packages it runs on (jsPsych, its plugins, marked)
# into experiment_page.cpp, so the page needs no network at run time. Included by this
# folder's CMakeLists.txt; reads node_modules at configure time and re-runs when any file read
# changes (npm ci after a new package-lock.json).

set(AVP_NODE_MODULES ${PROJECT_SOURCE_DIR}/node_modules)
# name served at /assets/NAME | file under node_modules
set(AVP_EXPERIMENT_ASSETS
    "jspsych.js|jspsych/dist/index.browser.min.js"
    "jspsych.css|jspsych/css/jspsych.css"
    "plugin-browser-check.js|@jspsych/plugin-browser-check/dist/index.browser.min.js"
    "plugin-fullscreen.js|@jspsych/plugin-fullscreen/dist/index.browser.min.js"
    "plugin-html-button-response.js|@jspsych/plugin-html-button-response/dist/index.browser.min.js"
    "marked.js|marked/lib/marked.umd.js")

set(AVP_EXPERIMENT_ASSET_ENTRIES "")
foreach(asset IN LISTS AVP_EXPERIMENT_ASSETS)
  string(REPLACE "|" ";" parts "${asset}")
  list(GET parts 0 name)
  list(GET parts 1 file)
  set(path ${AVP_NODE_MODULES}/${file})
  if(NOT EXISTS ${path})
    message(FATAL_ERROR "The experiment page needs ${path}, which is missing: run scripts/setup "
                        "(it runs npm ci in ${PROJECT_SOURCE_DIR} from package-lock.json)")
  endif()
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${path})
  file(READ ${path} content)
  # The bundles name their source maps on unpkg.com; a browser with developer tools open would
  # fetch them. Nothing of the page goes to the network.
  string(REGEX REPLACE "\n?//# sourceMappingURL=[^\n]*" "" content "${content}")
  string(FIND "${content}" ")avp_asset\"" clash)
  if(NOT clash EQUAL -1)
    message(FATAL_ERROR "${path} contains the raw string's delimiter )avp_asset\"")
  endif()
  if(name MATCHES "\\.css$")
    set(type "text/css; charset=utf-8")
  else()
    set(type "text/javascript; charset=utf-8")
  endif()
  string(APPEND AVP_EXPERIMENT_ASSET_ENTRIES
         "    {\"${name}\", \"${type}\", R\"avp_asset(${content})avp_asset\"},\n")
endforeach()

set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${CMAKE_CURRENT_SOURCE_DIR}/experiment_page.html
             ${CMAKE_CURRENT_SOURCE_DIR}/experiment_page_words.json)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/experiment_page.html AVP_EXPERIMENT_PAGE)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/experiment_page_words.json AVP_EXPERIMENT_PAGE_WORDS)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/experiment_page.cpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/experiment_page.cpp @ONLY)
