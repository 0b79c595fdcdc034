# agents/view: shoal-view, the live viewer and replayer (Foxglove WebSocket
# protocol and a built-in page on one port).

# --- The built-in page: web/ embedded into shoal_view_page -----------------
#
# shoal_embed_files(<output.cpp> BASE <dir> FILES <relative paths...>
#                   HEADER <header> NAMESPACE <ns> FUNCTION <name>)
# generates <output.cpp> defining `<ns>::<name>()`, which returns every file
# as "/<path>" -> {content type, bytes} (see embed_files.cmake). It runs at
# build time and again whenever one of the files or the script changes.
function(shoal_embed_files output)
  cmake_parse_arguments(ARG "" "BASE;HEADER;NAMESPACE;FUNCTION" "FILES" ${ARGN})
  set(script ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/embed_files.cmake)
  list(TRANSFORM ARG_FILES PREPEND ${ARG_BASE}/ OUTPUT_VARIABLE inputs)
  list(JOIN ARG_FILES "," files)
  add_custom_command(
    OUTPUT ${output}
    COMMAND ${CMAKE_COMMAND} -DBASE=${ARG_BASE} -DFILES=${files} -DOUTPUT=${output}
            -DHEADER=${ARG_HEADER} -DNAMESPACE=${ARG_NAMESPACE} -DFUNCTION=${ARG_FUNCTION}
            -P ${script}
    DEPENDS ${inputs} ${script}
    COMMENT "Embedding ${files} into ${output}"
    VERBATIM)
endfunction()

# Every file of web/ (tests/view/page_files_test.cpp fails when one is missing here).
set(SHOAL_VIEW_PAGE_FILES index.html view.js view.css)
shoal_embed_files(${CMAKE_CURRENT_BINARY_DIR}/page_files.cpp
                  BASE ${CMAKE_CURRENT_SOURCE_DIR}/web
                  FILES ${SHOAL_VIEW_PAGE_FILES}
                  HEADER page_files.hpp
                  NAMESPACE shoal::view
                  FUNCTION PageFiles)
add_library(shoal_view_page STATIC ${CMAKE_CURRENT_BINARY_DIR}/page_files.cpp)
target_include_directories(shoal_view_page PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
shoal_target_defaults(shoal_view_page)
# --- end of the built-in page -------------------------------------------------
