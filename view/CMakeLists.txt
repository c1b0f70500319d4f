# ffrig-view: a read-only process on the bus that serves a live page of the rig (HTTP with
# server-sent events, cpp-httplib). ffrig_view_node: its library (the page's model, the
# listener, the server), unit-tested on memq:// (tests/node_unit/view_*_test.cpp).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)  # the token
add_library(ffrig_view_node STATIC envelope.cpp view_model.cpp view_listener.cpp view_server.cpp
                            session_files.cpp)
target_include_directories(ffrig_view_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# httplib public: the unit tests are its clients.
target_link_libraries(ffrig_view_node PUBLIC ffrig_rig PkgConfig::HTTPLIB PRIVATE PkgConfig::SODIUM
                      ffrig_warnings)
add_executable(ffrig-view ffrig_view.cpp)
target_link_libraries(ffrig-view PRIVATE ffrig_view_node CLI11::CLI11 ffrig_warnings)
install(TARGETS ffrig-view RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)

# The page's files in build/share/ffrig/view/ (served from there; installed beside): ours, and
# uPlot's from view/web/node_modules (`npm ci` in scripts/setup.sh, pinned by package-lock.json).
set(view_data ${FFRIG_BUILD_DATADIR}/view)
set(uplot ${CMAKE_CURRENT_SOURCE_DIR}/web/node_modules/uplot/dist)
set(view_files ${CMAKE_CURRENT_SOURCE_DIR}/web/index.html ${CMAKE_CURRENT_SOURCE_DIR}/web/app.js
               ${CMAKE_CURRENT_SOURCE_DIR}/web/style.css)
if(EXISTS ${uplot}/uPlot.iife.min.js)
  list(APPEND view_files ${uplot}/uPlot.iife.min.js ${uplot}/uPlot.min.css)
else()
  message(WARNING "view/web/node_modules/uplot is missing (scripts/setup.sh runs `npm ci` in "
                  "view/web): ffrig-view will say so when it starts")
endif()
foreach(f ${view_files})
  get_filename_component(name ${f} NAME)
  configure_file(${f} ${view_data}/${name} COPYONLY)
  install(FILES ${f} DESTINATION ${FFRIG_INSTALL_DATADIR}/view COMPONENT runtime)
endforeach()
