# SPDX-License-Identifier: Apache-2.0
# Turns files into a C++ source that returns them as a map (cmake -P script,
# run at build time by shoal_embed_files() in agents/view/CMakeLists.txt).
#
#   cmake -DBASE=<dir> -DFILES=<a,b,...> -DOUTPUT=<file.cpp> -DHEADER=<name.hpp>
#         -DNAMESPACE=<ns> -DFUNCTION=<name> -P embed_files.cmake
#
# FILES are paths relative to BASE, separated by commas. Each becomes an entry
# "/<path>" (an index.html: "/" for its folder) -> {content type, bytes}; the
# content type comes from the file's extension, and an extension missing from
# the table below is an error naming the file. The bytes are written as a
# hexadecimal array, so any content (binary too) survives unchanged.
cmake_minimum_required(VERSION 3.20)

foreach(var BASE FILES OUTPUT HEADER NAMESPACE FUNCTION)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "embed_files.cmake: -D${var}=... is required")
  endif()
endforeach()

# Content type of `path` by its extension, into `out`.
function(content_type path out)
  get_filename_component(ext "${path}" LAST_EXT)
  string(TOLOWER "${ext}" ext)
  if(ext STREQUAL ".html")
    set(type "text/html; charset=utf-8")
  elseif(ext STREQUAL ".js" OR ext STREQUAL ".mjs")
    set(type "text/javascript; charset=utf-8")
  elseif(ext STREQUAL ".css")
    set(type "text/css; charset=utf-8")
  elseif(ext STREQUAL ".json")
    set(type "application/json")
  elseif(ext STREQUAL ".svg")
    set(type "image/svg+xml")
  elseif(ext STREQUAL ".png")
    set(type "image/png")
  elseif(ext STREQUAL ".ico")
    set(type "image/x-icon")
  else()
    message(FATAL_ERROR "embed_files.cmake: ${BASE}/${path}: no content type for extension "
                        "'${ext}' (add it to content_type() in embed_files.cmake)")
  endif()
  set(${out} "${type}" PARENT_SCOPE)
endfunction()

# The URL path of `path`: "/" + path, an index.html standing for its folder.
function(url_path path out)
  if(path MATCHES "(^|/)index\\.html$")
    string(REGEX REPLACE "index\\.html$" "" path "${path}")
  endif()
  set(${out} "/${path}" PARENT_SCOPE)
endfunction()

string(REPLACE "," ";" files "${FILES}")
string(REPEAT "0x..," 16 line_of_16)
set(arrays "")
set(entries "")
set(index 0)
foreach(path IN LISTS files)
  set(file "${BASE}/${path}")
  if(NOT EXISTS "${file}" OR IS_DIRECTORY "${file}")
    message(FATAL_ERROR "embed_files.cmake: ${file}: no such file")
  endif()
  content_type("${path}" type)
  url_path("${path}" url)
  file(SIZE "${file}" size)
  file(READ "${file}" hex HEX)
  # 16 bytes a line: "0x3c,0x21,..."
  string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," bytes "${hex}")
  string(REGEX REPLACE "(${line_of_16})" "\\1\n    " bytes "${bytes}")
  if(size EQUAL 0)
    set(bytes "0")  # a C++ array cannot be empty; the size below says 0
  endif()
  string(APPEND arrays "// ${path} (${size} bytes)\nconstexpr unsigned char kFile${index}[] = {\n    ${bytes}};\n\n")
  string(APPEND entries "      {\"${url}\", {\"${type}\", Body(kFile${index}, ${size})}},\n")
  math(EXPR index "${index} + 1")
endforeach()

set(content "// Generated from ${BASE} by embed_files.cmake: do not edit.
#include \"${HEADER}\"

#include <cstddef>

namespace ${NAMESPACE} {
namespace {

${arrays}std::string Body(const unsigned char* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

}  // namespace

std::map<std::string, std::pair<std::string, std::string>> ${FUNCTION}() {
  return {
${entries}  };
}

}  // namespace ${NAMESPACE}
")

file(WRITE "${OUTPUT}" "${content}")
