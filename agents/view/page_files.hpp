// SPDX-License-Identifier: Apache-2.0
#pragma once
// The built-in page of shoal-view (agents/view/web: index.html, view.js,
// view.css), embedded into the binary at build time so that the viewer needs
// no files beside it and the page works offline. The definition is generated
// by embed_files.cmake (see agents/view/CMakeLists.txt); editing a file of
// web/ rebuilds it.

#include <map>
#include <string>
#include <utility>

namespace shoal::view {

// HTTP path ("/" for index.html, "/view.js", ...) -> {content type, body},
// the form FoxgloveServer takes for its static page.
std::map<std::string, std::pair<std::string, std::string>> PageFiles();

}  // namespace shoal::view
