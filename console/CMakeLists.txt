# The web console (docs/console.md): these files and Debian's three.js are
# compiled into sightlined (server/console_assets.h), which serves them at /
# and /console/ beside the /v1 API they call.
find_file(SIGHTLINE_THREE_JS three.module.js
  PATHS /usr/share/javascript/three NO_DEFAULT_PATH
  DOC "three.js as an ES module, from Debian's libjs-three")
if(NOT SIGHTLINE_THREE_JS OR NOT EXISTS "${SIGHTLINE_THREE_JS}")
  message(FATAL_ERROR "The web console needs three.js: install Debian's libjs-three "
                      "(scripts/install-deps), or set SIGHTLINE_THREE_JS to a three.module.js")
endif()
# The package's build/ entries are symlinks; embed (and depend on) the file.
get_filename_component(three_js "${SIGHTLINE_THREE_JS}" REALPATH)

set(console_files
  index.html
  console.css
  app.js
  api.js
  dom.js
  view3d.js
  pages/models.js
  pages/demonstrations.js
  pages/recognize.js
  pages/search.js)
set(assets "/index.html=${CMAKE_CURRENT_SOURCE_DIR}/index.html")
set(asset_files ${CMAKE_CURRENT_SOURCE_DIR}/index.html)
foreach(file IN LISTS console_files)
  if(NOT file STREQUAL "index.html")
    list(APPEND assets "/console/${file}=${CMAKE_CURRENT_SOURCE_DIR}/${file}")
    list(APPEND asset_files ${CMAKE_CURRENT_SOURCE_DIR}/${file})
  endif()
endforeach()
list(APPEND assets "/console/three.module.js=${three_js}")
list(APPEND asset_files ${three_js})

set(generated ${CMAKE_CURRENT_BINARY_DIR}/console_assets.cc)
add_custom_command(
  OUTPUT ${generated}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${generated} "-DASSETS=${assets}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  DEPENDS ${asset_files} ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  COMMENT "Embedding the web console"
  VERBATIM)
# Generated code: without the project's warnings (a literal this long is
# beyond what -Wpedantic says compilers must support).
add_library(sightline_console_assets STATIC ${generated})
target_include_directories(sightline_console_assets PUBLIC ${PROJECT_SOURCE_DIR})
